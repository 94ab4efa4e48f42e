// The core-model training loop: metrics, learning on a tiny task, exact resume, bad run folders.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/interrupt.h"
#include "train/collate.h"
#include "train/core_trainer.h"

namespace nerp {
namespace {

namespace fs = std::filesystem;

// A learnable toy version of the task: move the object farthest from its target onto it.
std::vector<train::CoreSample> toy_samples(int count, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<train::CoreSample> out;
  for (int p = 0; p < count; ++p) {
    train::CoreSample s;
    const int n = 2 + static_cast<int>(rng.below(3));
    s.nodes.resize(n, 6);
    for (Index i = 0; i < s.nodes.size(); ++i) s.nodes.data()[i] = rng.uniformf() - 0.5f;
    Index far = 0;
    (s.nodes.leftCols(3) - s.nodes.rightCols(3)).rowwise().norm().maxCoeff(&far);
    s.selected = static_cast<std::int32_t>(far);
    s.delta = (s.nodes.block(far, 3, 1, 3) - s.nodes.block(far, 0, 1, 3)).transpose();
    s.goal = rng.bernoulli(0.5) ? 1.0f : 0.0f;
    if (s.goal == 0) s.delta *= 0.3f;  // "storage" moves are shorter: learnable from δ̄
    s.problem = p;
    out.push_back(std::move(s));
  }
  return out;
}

train::CoreTrainConfig toy_config() {
  train::CoreTrainConfig c;
  c.model.hidden = 16;
  c.model.selector_hidden = {16, 8};
  c.model.delta_hidden = {16, 16, 8, 8};
  c.model.goal_hidden = {16, 8};
  c.model.delta_dropout = 0.1;
  c.optim.lr = 0.02;
  c.batch = 16;
  c.epochs = 3;
  c.threads = 1;
  c.log_every = 5;
  c.val_every = 10;
  c.checkpoint_every = 7;
  c.keep_checkpoints = 2;
  return c;
}

class TrainerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = fs::temp_directory_path() /
            ("nerp_train_" +
             std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(base_);
    set_interrupted(false);
  }
  void TearDown() override {
    fs::remove_all(base_);
    set_interrupted(false);
  }
  std::string dir(const std::string& name) const { return (base_ / name).string(); }
  fs::path base_;
};

// metrics.csv without the timing column (wall-clock throughput differs run to run).
std::string losses_only(const std::string& path) {
  std::ifstream in(path);
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

TEST(RocAuc, MatchesPairCountingWithTies) {
  Rng rng(1);
  std::vector<double> s;
  std::vector<int> y;
  for (int i = 0; i < 200; ++i) {
    s.push_back(std::round(rng.uniform() * 20) / 20);  // many ties
    y.push_back(rng.bernoulli(0.4));
  }
  double wins = 0, pairs = 0;
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 200; ++j)
      if (y[i] && !y[j]) {
        pairs += 1;
        wins += s[i] > s[j] ? 1.0 : (s[i] == s[j] ? 0.5 : 0.0);
      }
  EXPECT_NEAR(train::roc_auc(s, y), wins / pairs, 1e-12);
  EXPECT_EQ(train::roc_auc({0.1, 0.2}, {1, 1}), 0.5);
}

TEST(Collate, StacksGraphsAndRejectsBadSamples) {
  auto samples = toy_samples(3, 2);
  std::vector<const train::CoreSample*> ptrs{&samples[0], &samples[1], &samples[2]};
  const auto b = train::collate(ptrs);
  EXPECT_EQ(b.graphs.num_graphs(), 3);
  EXPECT_EQ(b.x.rows(),
            samples[0].nodes.rows() + samples[1].nodes.rows() + samples[2].nodes.rows());
  EXPECT_TRUE(b.x.middleRows(b.graphs.node_offset[1], samples[1].nodes.rows()) == samples[1].nodes);
  samples[1].selected = 7;
  EXPECT_THROW(train::collate(ptrs), Error);
}

TEST_F(TrainerTest, LossDecreasesOnATinyDataset) {
  auto cfg = toy_config();
  cfg.epochs = 25;
  const auto tr = toy_samples(160, 3), va = toy_samples(48, 4);
  Rng init = Rng(cfg.seed).split("init");
  nn::NerpModel<float> fresh(cfg.model, init);
  const auto before = train::evaluate(fresh, va, 16);
  const auto r = train::train_core(cfg, "{}\n", tr, va, dir("run"), false, false);
  EXPECT_EQ(r.steps, 25 * 10);
  EXPECT_LT(r.val.loss, 0.75 * before.loss) << "before " << before.loss;
  std::printf("toy: loss %.3f -> %.3f, top1 %.3f, auc %.3f\n", before.loss, r.val.loss,
              r.val.selector_top1, r.val.goal_auc);
  EXPECT_GT(r.val.selector_top1, 0.5);  // chance is about 1/3
  EXPECT_GT(r.val.goal_auc, 0.7) << "selector top-1 " << r.val.selector_top1;
  for (const char* f :
       {"config.yaml", "metrics.csv", "model.safetensors", "best.safetensors", "run.json"})
    EXPECT_TRUE(fs::exists(fs::path(dir("run")) / f)) << f;
}

TEST_F(TrainerTest, InterruptedAndResumedRunEqualsStraightRun) {
  const auto cfg = toy_config();
  const auto tr = toy_samples(70, 5), va = toy_samples(20, 6);
  train::train_core(cfg, "{}\n", tr, va, dir("straight"), false, false);

  set_interrupted(true);  // "Ctrl-C" during the first step: it checkpoints and stops
  const auto stopped = train::train_core(cfg, "{}\n", tr, va, dir("resumed"), false, false);
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_EQ(stopped.steps, 1);
  set_interrupted(false);
  const auto finished = train::train_core(cfg, "{}\n", tr, va, dir("resumed"), true, false);
  EXPECT_FALSE(finished.interrupted);
  EXPECT_EQ(finished.steps, 3 * 5);

  EXPECT_EQ(read_file(dir("straight") + "/model.safetensors"),
            read_file(dir("resumed") + "/model.safetensors"));
  EXPECT_EQ(losses_only(dir("straight") + "/metrics.csv"),
            losses_only(dir("resumed") + "/metrics.csv"));
  // keep_checkpoints = 2: only the newest two step checkpoints remain.
  int kept = 0;
  for (const auto& e : fs::directory_iterator(dir("resumed") + "/checkpoints"))
    kept += !!e.is_regular_file();
  EXPECT_EQ(kept, 2);
}

TEST_F(TrainerTest, RefusesToOverwriteOrToResumeNothing) {
  const auto cfg = toy_config();
  const auto tr = toy_samples(20, 7);
  fs::create_directories(dir("empty"));
  EXPECT_THROW(train::train_core(cfg, "{}\n", tr, {}, dir("empty"), true, false), Error);
  auto small = cfg;
  small.epochs = 1;
  train::train_core(small, "{}\n", tr, {}, dir("once"), false, false);
  try {
    train::train_core(small, "{}\n", tr, {}, dir("once"), false, false);
    FAIL() << "a second run into the same folder must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos) << e.what();
  }
}

TEST_F(TrainerTest, ResumeIntoAnotherArchitectureFailsNamingTheTensor) {
  auto cfg = toy_config();
  cfg.epochs = 1;
  const auto tr = toy_samples(20, 8);
  train::train_core(cfg, "{}\n", tr, {}, dir("run"), false, false);
  auto wider = cfg;
  wider.model.hidden = 24;
  try {
    train::train_core(wider, "{}\n", tr, {}, dir("run"), true, false);
    FAIL() << "expected an architecture mismatch error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("encoder."), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace nerp

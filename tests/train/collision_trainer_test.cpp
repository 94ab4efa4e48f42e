// The collision-net training loop on a synthetic task (two spheres of points collide when their
// centres are closer than the sum of radii): it learns, its metrics are right, a resumed run
// equals a straight one, and bad run folders are refused naming the problem.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "autograd/variable.h"
#include "core/atomic_file.h"
#include "core/interrupt.h"
#include "train/collision_batch.h"
#include "train/collision_metrics.h"
#include "train/collision_trainer.h"

namespace nerp {
namespace {

namespace fs = std::filesystem;

constexpr int kPoints = 24;
constexpr double kRadius = 0.05;

// `count` pairs of sphere clouds; the moved one is shifted by a random planar translation with
// |t| in [0, 4 r], so about half collide (|t| < 2 r).
train::PairSet sphere_pairs(int count, std::uint64_t seed) {
  Rng rng(seed);
  train::PairSet set;
  set.points = kPoints;
  MatT<float> sphere(kPoints, 3);
  for (int i = 0; i < kPoints; ++i) {
    const double z = 2 * (i + 0.5) / kPoints - 1, a = 2.39996 * i;  // Fibonacci sphere
    const double r = std::sqrt(1 - z * z);
    sphere.row(i) << static_cast<float>(kRadius * r * std::cos(a)),
        static_cast<float>(kRadius * r * std::sin(a)), static_cast<float>(kRadius * z);
  }
  for (int k = 0; k < count; ++k) {
    const std::int32_t moved = set.add_cloud({k, 0, 1}, sphere);
    const std::int32_t other = set.add_cloud({k, 0, 2}, sphere);
    const double m = 4 * kRadius * rng.uniform(), a = rng.uniform(0, 6.2831853);
    train::CollisionPair p;
    p.moved = moved;
    p.other = other;
    p.translation = Eigen::Vector3f(static_cast<float>(m * std::cos(a)),
                                    static_cast<float>(m * std::sin(a)), 0);
    p.distance = static_cast<float>(m - 2 * kRadius);
    p.collides = m < 2 * kRadius;
    set.pairs.push_back(p);
  }
  return set;
}

train::CollisionData sphere_data(int train_pairs, int val_pairs) {
  train::CollisionData d;
  d.train = sphere_pairs(train_pairs, 1);
  d.val = sphere_pairs(val_pairs, 2);
  d.stats.pairs = train_pairs + val_pairs;
  d.params = train::describe({}, 0, 0.1);
  return d;
}

train::CollisionTrainConfig tiny_config() {
  train::CollisionTrainConfig c;
  c.model.sa1_hidden = {8, 8, 16};
  c.model.sa2_hidden = {16, 16};
  c.model.global_hidden = {32, 32};
  c.model.head_hidden = {16, 8};
  c.model.max_neighbours = 16;
  c.num_points = 32;
  c.optim.lr = 0.02;
  c.batch = 16;
  c.epochs = 3;
  c.threads = 1;
  c.log_every = 3;
  c.val_every = 4;
  c.checkpoint_every = 3;
  c.keep_checkpoints = 2;
  return c;
}

class CollisionTrainerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = fs::temp_directory_path() /
            ("nerp_collision_" +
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

// metrics.csv without the timing column.
std::string losses_only(const std::string& path) {
  std::ifstream in(path);
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

TEST(CollisionMetrics, CountsAndBinsByDistance) {
  train::PairSet set;
  set.points = 1;
  // distances: near (< 5 mm), mid, far, far; labels: 1, 0, 1, 0
  for (auto [d, y] : {std::pair{-0.001f, true}, {0.01f, false}, {-0.03f, true}, {0.05f, false}}) {
    train::CollisionPair p;
    p.distance = d;
    p.collides = y;
    set.pairs.push_back(p);
  }
  // predictions at 0.5: 1, 1, 0, 0 -> right: yes, no, no, yes
  const auto m = train::collision_metrics({2.0, 0.5, -1.0, -3.0}, set, 0.5);
  EXPECT_EQ(m.pairs, 4);
  EXPECT_DOUBLE_EQ(m.accuracy, 0.5);
  EXPECT_DOUBLE_EQ(m.precision, 0.5);
  EXPECT_DOUBLE_EQ(m.recall, 0.5);
  EXPECT_EQ(m.near, 1);
  EXPECT_EQ(m.mid, 1);
  EXPECT_EQ(m.far, 2);
  EXPECT_DOUBLE_EQ(m.acc_near, 1.0);
  EXPECT_DOUBLE_EQ(m.acc_mid, 0.0);
  EXPECT_DOUBLE_EQ(m.acc_far, 0.5);
  const double bce = (std::log1p(std::exp(-2.0)) + 0.5 + std::log1p(std::exp(-0.5)) + 1.0 +
                      std::log1p(std::exp(-1.0)) + std::log1p(std::exp(-3.0))) /
                     4;
  EXPECT_NEAR(m.loss, bce, 1e-12);
  EXPECT_DOUBLE_EQ(m.auc, 0.75);  // positives {2, -1} vs negatives {0.5, -3}: 3 of 4 pairs
  // A higher threshold turns the 0.5 logit (p = 0.62) into "free".
  EXPECT_DOUBLE_EQ(train::collision_metrics({2.0, 0.5, -1.0, -3.0}, set, 0.7).acc_mid, 1.0);
}

TEST(CollisionMetrics, GapReferenceCutsTheObservedGapAtItsBestAccuracy) {
  // Two one-point clouds: moved at the origin, other at x = 0.1. A pair's observed gap is
  // 0.1 - translation.x; labels: gaps 1, 2, 4 mm collide, 3, 10, 30 mm do not. The best cut
  // lies between 2 and 3 mm (5 of 6 right; between 4 and 10 mm also gives 5 of 6, but the
  // first best is kept).
  train::PairSet set;
  set.points = 1;
  set.add_cloud({0, 0, 0}, MatT<float>::Zero(1, 3));
  set.add_cloud({0, 0, 1}, (MatT<float>(1, 3) << 0.1f, 0, 0).finished());
  for (auto [gap, y] : {std::pair{0.004f, true},
                        {0.001f, true},
                        {0.03f, false},
                        {0.002f, true},
                        {0.003f, false},
                        {0.01f, false}}) {
    train::CollisionPair p;
    p.moved = 0;
    p.other = 1;
    p.translation = Eigen::Vector3f(0.1f - gap, 0, 0);
    p.distance = y ? -gap : gap;
    p.collides = y;
    set.pairs.push_back(p);
  }
  const auto ref = train::observed_gap_reference(set, set.size());
  EXPECT_NEAR(ref.cut, 0.0025, 1e-6);
  EXPECT_NEAR(ref.metrics.accuracy, 5.0 / 6.0, 1e-12);
  EXPECT_NEAR(ref.metrics.recall, 2.0 / 3.0, 1e-12);
  // AUC ranks by -gap: colliding gaps {1, 2, 4} vs free {3, 10, 30} mm: 8 of 9 orderings right.
  EXPECT_NEAR(ref.metrics.auc, 8.0 / 9.0, 1e-12);
  EXPECT_EQ(train::observed_gap_reference(set, 0).metrics.pairs, 0);
  EXPECT_THROW(train::observed_gap_reference(set, 7), Error);
}

TEST(CollisionMetrics, NoGradForwardRecordsNoGraph) {
  const auto set = sphere_pairs(4, 3);
  const auto cfg = tiny_config();
  Rng init(0);
  nn::CollisionNet<float> net(cfg.model, init);
  const auto x = train::collision_batch(set, {0, 1, 2, 3}, {0, 1, 2, 3}, 32, Rng(1), false, false);
  ag::Var<float> recorded = net.forward(x);
  EXPECT_FALSE(recorded.node()->inputs.empty());  // with gradients on, a graph is built
  ag::NoGradGuard no_grad;
  const ag::Var<float> out = net.forward(x);
  EXPECT_TRUE(out.node()->inputs.empty());
  EXPECT_FALSE(static_cast<bool>(out.node()->backward_fn));
  EXPECT_FALSE(out.requires_grad());
  EXPECT_TRUE(out.value().isApprox(recorded.value()));
}

TEST_F(CollisionTrainerTest, LossDecreasesOnSyntheticPairs) {
  auto cfg = tiny_config();
  cfg.epochs = 8;
  const auto data = sphere_data(320, 96);
  Rng init = Rng(cfg.seed).split("init");
  nn::CollisionNet<float> fresh(cfg.model, init);
  const Rng val_input = Rng(cfg.seed).split("val_input");
  const auto before = train::collision_metrics(
      train::collision_logits(fresh, data.val, data.val.size(), cfg.num_points, 32, val_input),
      data.val, 0.5);
  const auto r = train::train_collision(cfg, "task: collision\n", data, dir("run"), false, false);
  EXPECT_EQ(r.steps, 8 * 20);
  std::printf("spheres: loss %.3f -> %.3f, accuracy %.3f -> %.3f, auc %.3f\n", before.loss,
              r.val.loss, before.accuracy, r.val.accuracy, r.val.auc);
  EXPECT_LT(r.val.loss, 0.8 * before.loss);
  EXPECT_GT(r.val.accuracy, 0.75);
  EXPECT_GT(r.val.auc, 0.85);
  for (const char* f : {"config.yaml", "metrics.csv", "curves.png", "model.safetensors",
                        "best.safetensors", "run.json", "pairs.safetensors"})
    EXPECT_TRUE(fs::exists(fs::path(dir("run")) / f)) << f;
  const std::string run = read_file(dir("run") + "/run.json");
  for (const char* key : {"\"nerp_version\"", "\"seed\"", "\"acc_far_2cm\"", "\"model_bytes\""})
    EXPECT_NE(run.find(key), std::string::npos) << key;
}

TEST_F(CollisionTrainerTest, ResumedRunEqualsStraightRun) {
  const auto cfg = tiny_config();  // 3 epochs of 5 steps
  const auto data = sphere_data(70, 20);
  train::train_collision(cfg, "{}\n", data, dir("straight"), false, false);

  // K steps (one epoch), then resume for the rest.
  auto first = cfg;
  first.epochs = 1;
  EXPECT_EQ(train::train_collision(first, "{}\n", data, dir("resumed"), false, false).steps, 5);
  // Ctrl-C during the next step: it checkpoints and stops.
  set_interrupted(true);
  const auto stopped = train::train_collision(cfg, "{}\n", data, dir("resumed"), true, false);
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_EQ(stopped.steps, 6);
  set_interrupted(false);
  const auto finished = train::train_collision(cfg, "{}\n", data, dir("resumed"), true, false);
  EXPECT_FALSE(finished.interrupted);
  EXPECT_EQ(finished.steps, 15);
  EXPECT_EQ(read_file(dir("straight") + "/model.safetensors"),
            read_file(dir("resumed") + "/model.safetensors"));
  EXPECT_EQ(losses_only(dir("straight") + "/metrics.csv"),
            losses_only(dir("resumed") + "/metrics.csv"));
  int kept = 0;
  for (const auto& e : fs::directory_iterator(dir("resumed") + "/checkpoints"))
    kept += !!e.is_regular_file();
  EXPECT_EQ(kept, 2);
}

TEST_F(CollisionTrainerTest, RefusesOverwritesAndOtherArchitectures) {
  auto cfg = tiny_config();
  cfg.epochs = 1;
  const auto data = sphere_data(20, 0);
  fs::create_directories(dir("empty"));
  EXPECT_THROW(train::train_collision(cfg, "{}\n", data, dir("empty"), true, false), Error);
  train::train_collision(cfg, "{}\n", data, dir("run"), false, false);
  try {
    train::train_collision(cfg, "{}\n", data, dir("run"), false, false);
    FAIL() << "a second run into the same folder must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos) << e.what();
  }
  auto wider = cfg;
  wider.epochs = 2;
  wider.model.sa1_hidden = {8, 8, 24};
  try {
    train::train_collision(wider, "{}\n", data, dir("run"), true, false);
    FAIL() << "expected an architecture mismatch error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sa1."), std::string::npos) << e.what();
  }
  auto more_points = cfg;
  more_points.epochs = 2;
  more_points.num_points = 48;
  try {
    train::train_collision(more_points, "{}\n", data, dir("run"), true, false);
    FAIL() << "expected a num_points mismatch error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("model.num_points"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace nerp

// Checkpoints: round trip, resume equivalence, and every bad-file case.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "core/atomic_file.h"
#include "nn/checkpoint.h"
#include "nn/state_dict.h"
#include "nn_test_util.h"

namespace nerp {
namespace {

namespace fs = std::filesystem;
using Model = nn::NerpModel<float>;

struct TinyProblem {
  nn::GraphBatch batch = nn::GraphBatch::build({5, 3, 2, 1});
  Mat x;
  nn::NerpTargets<float> targets;
  TinyProblem() {
    Rng rng(11);
    x.resize(batch.num_nodes(), 6);
    for (Index i = 0; i < x.size(); ++i) x.data()[i] = rng.uniformf() - 0.5f;
    targets.selected = {4, 0, 1, 0};
    targets.delta = Mat::Constant(4, 3, 0.1f);
    targets.goal = (Mat(4, 1) << 1, 0, 1, 0).finished();
  }
  void step(Model& m, nn::Adagrad<float>& opt, Rng& drop) const {
    opt.zero_grad();
    m.loss(batch, ag::Var<float>(x), targets, drop).total.backward();
    opt.step();
  }
};

class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("nerp_ckpt_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

bool same_params(const Model& a, const Model& b) {
  const auto pa = a.named_parameters(), pb = b.named_parameters();
  for (std::size_t i = 0; i < pa.size(); ++i)
    if (pa[i].var->value() != pb[i].var->value()) return false;
  return true;
}

TEST_F(CheckpointTest, ResumedRunIsIdenticalToUninterruptedRun) {
  const TinyProblem p;
  const int n = 6, k = 3;
  // Straight through.
  Rng init_a(1);
  Model a(test::small_config(), init_a);
  nn::Adagrad<float> opt_a(a.named_parameters());
  Rng drop_a(5);
  for (int s = 0; s < n; ++s) p.step(a, opt_a, drop_a);

  // K steps, checkpoint, then a fresh process (other init, other RNG) resumes.
  Rng init_b(1);
  Model b(test::small_config(), init_b);
  nn::Adagrad<float> opt_b(b.named_parameters());
  Rng drop_b(5);
  for (int s = 0; s < k; ++s) p.step(b, opt_b, drop_b);
  nn::CheckpointMeta meta;
  meta.step = k;
  meta.values["rng.dropout"] = drop_b.state();
  nn::save_checkpoint(path("ckpt.safetensors"), b, opt_b, meta);

  Rng init_c(999);
  Model c(test::small_config(), init_c);
  nn::Adagrad<float> opt_c(c.named_parameters());
  const auto loaded = nn::load_checkpoint(path("ckpt.safetensors"), c, opt_c);
  EXPECT_EQ(loaded.step, k);
  Rng drop_c(0);
  drop_c.set_state(loaded.values.at("rng.dropout"));
  for (int s = k; s < n; ++s) p.step(c, opt_c, drop_c);
  EXPECT_TRUE(same_params(a, c)) << "resume must be bit-identical";
  EXPECT_EQ(opt_c.step_count("encoder.readout.weight"), n);
}

TEST_F(CheckpointTest, WeightsRoundTripInHalfPrecision) {
  Rng init(2);
  Model a(test::small_config(), init);
  nn::save_weights(a, path("w.safetensors"), safetensors::DType::F16);
  Rng other(3);
  Model b(test::small_config(), other);
  nn::load_weights(b, path("w.safetensors"));
  const auto pa = a.named_parameters(), pb = b.named_parameters();
  for (std::size_t i = 0; i < pa.size(); ++i)
    EXPECT_TRUE(pa[i].var->value().isApprox(pb[i].var->value(), 1e-3)) << pa[i].name;
}

TEST_F(CheckpointTest, AdagradSkipsParametersWithoutGradient) {
  Rng init(4);
  Model m(test::small_config(), init);
  nn::Adagrad<float> opt(m.named_parameters());
  auto params = m.named_parameters();
  const Mat before = params[0].var->value();
  params[1].var->mutable_grad() = Mat::Ones(params[1].var->rows(), params[1].var->cols());
  opt.step();
  EXPECT_TRUE(params[0].var->value() == before);
  EXPECT_EQ(opt.step_count(params[0].name), 0);
  EXPECT_EQ(opt.step_count(params[1].name), 1);
}

// Expects `fn` to throw a nerp::Error whose message contains every word in `words`.
template <typename F>
void expect_error(F fn, const std::vector<std::string>& words) {
  try {
    fn();
    ADD_FAILURE() << "expected a nerp::Error";
  } catch (const Error& e) {
    for (const auto& w : words)
      EXPECT_NE(std::string(e.what()).find(w), std::string::npos)
          << "message '" << e.what() << "' lacks '" << w << "'";
  }
}

TEST_F(CheckpointTest, BadFilesFailWithClearErrorsAndChangeNothing) {
  Rng init(5);
  Model m(test::small_config(), init);
  nn::Adagrad<float> opt(m.named_parameters());
  nn::save_checkpoint(path("good.safetensors"), m, opt, {});
  const std::string bytes = read_file(path("good.safetensors"));

  Rng init2(6);
  Model target(test::small_config(), init2);
  nn::Adagrad<float> topt(target.named_parameters());
  Rng init3(6);
  Model reference(test::small_config(), init3);

  expect_error([&] { nn::load_checkpoint(path("missing.safetensors"), target, topt); },
               {"missing.safetensors"});
  atomic_write(path("truncated.safetensors"), bytes.substr(0, bytes.size() / 2));
  expect_error([&] { nn::load_checkpoint(path("truncated.safetensors"), target, topt); },
               {"truncated.safetensors"});
  std::string corrupt = bytes;
  corrupt[10] = '\x01';  // inside the JSON header
  atomic_write(path("corrupt.safetensors"), corrupt);
  expect_error([&] { nn::load_checkpoint(path("corrupt.safetensors"), target, topt); },
               {"corrupt.safetensors"});
  nn::save_weights(m, path("weights.safetensors"));
  expect_error([&] { nn::load_checkpoint(path("weights.safetensors"), target, topt); },
               {"weights.safetensors", "not a nerp checkpoint"});

  // Another architecture: a wider selector.
  auto cfg = test::small_config();
  cfg.selector_hidden = {9, 6};
  Rng init4(7);
  Model wide(cfg, init4);
  nn::Adagrad<float> wopt(wide.named_parameters());
  nn::save_checkpoint(path("wide.safetensors"), wide, wopt, {});
  expect_error([&] { nn::load_checkpoint(path("wide.safetensors"), target, topt); },
               {"wide.safetensors", "selector.layers.0"});
  EXPECT_TRUE(same_params(target, reference)) << "a failed load must not change the model";
  EXPECT_EQ(topt.step_count("selector.layers.0.weight"), 0);
}

// Weights a planner must never run with: NaN or inf values (a diverged run) and integer tensors
// are refused by name, and the model keeps its weights.
TEST_F(CheckpointTest, NonFiniteOrIntegerWeightsAreRefused) {
  Rng init(8);
  Model m(test::small_config(), init);
  safetensors::File f;
  nn::save_parameters(m, f);
  Rng init2(9);
  Model target(test::small_config(), init2);
  Rng init3(9);
  Model reference(test::small_config(), init3);
  const std::string name = "selector.layers.0.weight";
  ASSERT_TRUE(f.tensors.count(name));
  for (const float bad :
       {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    safetensors::File g = f;
    safetensors::Tensor& t = g.tensors.at(name);
    std::memcpy(t.data.data() + 4 * 3, &bad, 4);
    expect_error([&] { nn::load_parameters(target, g, "nan.safetensors"); },
                 {"nan.safetensors", name, "NaN or inf"});
  }
  safetensors::File g = f;
  safetensors::Tensor& t = g.tensors.at(name);
  t.dtype = safetensors::DType::I32;  // same byte size as F32
  expect_error([&] { nn::load_parameters(target, g, "int.safetensors"); },
               {"int.safetensors", name, "I32", "floating point"});
  EXPECT_TRUE(same_params(target, reference)) << "a refused load must not change the model";
  EXPECT_NO_THROW(nn::load_parameters(target, f, "good.safetensors"));
}

}  // namespace
}  // namespace nerp

// Parity with PyTorch: fixtures from tools/make_fixtures.py (an independent PyTorch
// implementation, float64). Our float64 build must match to ~1e-10, our float32 build to ~1e-5.
#include <gtest/gtest.h>

#include "nn/adagrad.h"
#include "nn/mlp.h"
#include "nn/state_dict.h"
#include "nn_test_util.h"

namespace nerp {
namespace {

using ag::Var;

const std::string kDir = NERP_TEST_DATA;

template <typename T>
double rtol() {
  return sizeof(T) == 8 ? 1e-10 : 1e-5;
}

// Gradients and updated parameters of `module` against the fixture's "grad."/"after5." tensors.
template <typename T>
void expect_params_match(const nn::Module<T>& module, const safetensors::File& f,
                         const std::string& prefix, bool use_grad) {
  for (const auto& p : module.named_parameters()) {
    const MatT<double> want = test::fixture_matrix<double>(f, prefix + p.name);
    if (use_grad) {
      ASSERT_TRUE(p.var->has_grad()) << p.name;
      test::expect_close(p.var->grad(),
                         want.reshaped<Eigen::RowMajor>(p.var->rows(), p.var->cols()), rtol<T>(),
                         rtol<T>(), prefix + p.name);
    } else {
      test::expect_close(p.var->value(),
                         want.reshaped<Eigen::RowMajor>(p.var->rows(), p.var->cols()), rtol<T>(),
                         rtol<T>(), prefix + p.name);
    }
  }
}

template <typename T>
class Parity : public ::testing::Test {};
using Scalars = ::testing::Types<double, float>;
TYPED_TEST_SUITE(Parity, Scalars);

TYPED_TEST(Parity, MlpForwardBackwardAndAdagrad) {
  using T = TypeParam;
  const auto f = safetensors::read(kDir + "/mlp.safetensors");
  Rng rng(0);
  nn::Mlp<T> mlp(nn::MlpSpec{{5, 7, 6, 3}, {}, 0.0}, rng);
  nn::load_parameters(mlp, f, "mlp.safetensors", "param.");
  Var<T> x(test::fixture_matrix<T>(f, "x"), true);
  const MatT<T> w = test::fixture_matrix<T>(f, "weights");
  Var<T> y = mlp.forward(x);
  test::expect_close(y.value(), test::fixture_matrix<double>(f, "y"), rtol<T>(), rtol<T>(), "y");
  ag::sum(ag::mul(y, Var<T>(w))).backward();
  test::expect_close(x.grad(), test::fixture_matrix<double>(f, "grad_x"), rtol<T>(), rtol<T>(),
                     "grad_x");
  expect_params_match(mlp, f, "grad.", true);

  // Non-default options exercise every term of the update rule.
  nn::AdagradOptions o;
  o.lr = 0.05;
  o.lr_decay = 0.1;
  o.weight_decay = 0.01;
  o.initial_accumulator_value = 0.2;
  nn::load_parameters(mlp, f, "mlp.safetensors", "param.");
  nn::Adagrad<T> opt(mlp.named_parameters(), o);
  const Var<T> x_const(test::fixture_matrix<T>(f, "x"));
  for (int s = 0; s < 5; ++s) {
    opt.zero_grad();
    ag::sum(ag::mul(mlp.forward(x_const), Var<T>(w))).backward();
    opt.step();
  }
  expect_params_match(mlp, f, "after5.", false);
}

TYPED_TEST(Parity, KGnnEncoderOnMixedSizeBatch) {
  using T = TypeParam;
  const auto f = safetensors::read(kDir + "/kgnn.safetensors");
  Rng rng(0);
  nn::KGnnEncoder<T> enc(6, 8, rng);
  nn::load_parameters(enc, f, "kgnn.safetensors", "param.");
  const MatT<double> counts_m = test::fixture_matrix<double>(f, "node_counts");
  std::vector<int> counts;
  for (Index i = 0; i < counts_m.size(); ++i) counts.push_back(static_cast<int>(counts_m(0, i)));
  const auto batch = nn::GraphBatch::build(counts);
  Var<T> x(test::fixture_matrix<T>(f, "x"), true);
  Var<T> z = enc.forward(batch, x);
  test::expect_close(z.value(), test::fixture_matrix<double>(f, "z"), rtol<T>(), rtol<T>(), "z");
  ag::sum(ag::mul(z, Var<T>(test::fixture_matrix<T>(f, "weights")))).backward();
  test::expect_close(x.grad(), test::fixture_matrix<double>(f, "grad_x"), rtol<T>(), rtol<T>(),
                     "grad_x");
  expect_params_match(enc, f, "grad.", true);
}

TYPED_TEST(Parity, JointLossGradientsAndFiveAdagradSteps) {
  using T = TypeParam;
  const auto f = safetensors::read(kDir + "/joint.safetensors");
  Rng rng(0);
  nn::NerpModel<T> model(test::small_config(), rng);
  model.eval();  // the fixture runs with dropout off
  nn::load_parameters(model, f, "joint.safetensors", "param.");
  const MatT<double> counts_m = test::fixture_matrix<double>(f, "node_counts");
  const MatT<double> sel_m = test::fixture_matrix<double>(f, "selected");
  std::vector<int> counts;
  nn::NerpTargets<T> t;
  for (Index i = 0; i < counts_m.size(); ++i) {
    counts.push_back(static_cast<int>(counts_m(0, i)));
    t.selected.push_back(static_cast<std::int32_t>(sel_m(0, i)));
  }
  t.delta = test::fixture_matrix<T>(f, "delta_bar");
  t.goal = test::fixture_matrix<T>(f, "goal_y");
  const auto batch = nn::GraphBatch::build(counts);
  const Var<T> x(test::fixture_matrix<T>(f, "x"));
  const MatT<double> want = test::fixture_matrix<double>(f, "loss");  // total, sel, delta, goal
  auto loss = model.loss(batch, x, t, rng);
  const double got[4] = {loss.total.item(), loss.selector.item(), loss.delta.item(),
                         loss.goal.item()};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(got[k], want(0, k), rtol<T>() * std::abs(want(0, k)));
  loss.total.backward();
  expect_params_match(model, f, "grad.", true);

  nn::load_parameters(model, f, "joint.safetensors", "param.");
  nn::Adagrad<T> opt(model.named_parameters());
  for (int s = 0; s < 5; ++s) {
    opt.zero_grad();
    model.loss(batch, x, t, rng).total.backward();
    opt.step();
  }
  expect_params_match(model, f, "after5.", false);
}

}  // namespace
}  // namespace nerp

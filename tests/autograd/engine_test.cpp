// Engine semantics: accumulation, untouched gradients, graph freeing, no-grad, shape errors.
#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"

namespace nerp {
namespace {

using ag::Var;

TEST(Engine, GradientsAccumulateAcrossBackwardCalls) {
  Rng r(1);
  Var<double> w(test::random_mat(r, 3, 2), true);
  Var<double> x(test::random_mat(r, 4, 2));
  ag::sum(ag::linear(x, w)).backward();
  const MatD once = w.grad();
  ag::sum(ag::linear(x, w)).backward();
  EXPECT_TRUE(w.grad().isApprox(2 * once, 1e-12));
  w.zero_grad();
  EXPECT_FALSE(w.has_grad());
}

TEST(Engine, UntouchedGradientsStayUntouched) {
  Rng r(2);
  Var<double> used(test::random_mat(r, 2, 2), true);
  Var<double> unused(test::random_mat(r, 2, 2), true);
  Var<double> constant(test::random_mat(r, 2, 2), false);
  unused.mutable_grad() = MatD::Constant(2, 2, 7.0);
  ag::sum(ag::mul(used, constant)).backward();
  EXPECT_TRUE(used.has_grad());
  EXPECT_TRUE(unused.grad().isApprox(MatD::Constant(2, 2, 7.0)));
  EXPECT_FALSE(constant.has_grad());
}

TEST(Engine, GraphIsFreedAfterBackwardAndCannotRunTwice) {
  Rng r(3);
  Var<double> w(test::random_mat(r, 2, 2), true);
  Var<double> h = ag::relu(w);
  std::weak_ptr<ag::Node<double>> hidden = h.node_ptr();
  Var<double> loss = ag::sum(h);
  h = Var<double>();  // only the graph now holds the relu node
  EXPECT_FALSE(hidden.expired());
  loss.backward();
  EXPECT_TRUE(hidden.expired()) << "backward() must release intermediate nodes";
  EXPECT_THROW(loss.backward(), Error);
}

TEST(Engine, NoGradRecordsNothing) {
  Var<double> w(MatD::Ones(2, 2), true);
  ag::NoGradGuard guard;
  Var<double> y = ag::sigmoid(ag::matmul(w, w));
  EXPECT_FALSE(y.requires_grad());
  EXPECT_TRUE(y.node()->inputs.empty());
}

TEST(Engine, ShapeErrorsNameBothShapes) {
  Var<float> a(Mat::Zero(2, 3)), b(Mat::Zero(4, 5));
  try {
    ag::matmul(a, b);
    FAIL() << "expected a ShapeError";
  } catch (const ShapeError& e) {
    EXPECT_NE(std::string(e.what()).find("(2, 3)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(4, 5)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ag::add(a, b), ShapeError);
  EXPECT_THROW(ag::linear(a, b), ShapeError);
  EXPECT_THROW(ag::concat_rows<float>({a, b}), ShapeError);
  EXPECT_THROW(ag::gather_rows(a, {0, 2}), ShapeError);
  EXPECT_THROW(Var<float>(Mat::Zero(2, 2), true).backward(), ShapeError);
}

TEST(Engine, SegmentMaxTiesGoToFirstListItem) {
  MatD x(3, 1);
  x << 5, 5, 1;
  Var<double> v(x, true);
  ag::IndexLists lists;
  lists.add_list({1, 0, 2});
  Var<double> m = ag::segment_max(v, lists);
  EXPECT_EQ(m.value()(0, 0), 5);
  ag::sum(m).backward();
  EXPECT_EQ(v.grad()(1, 0), 1);  // item 1 is first in the list
  EXPECT_EQ(v.grad()(0, 0), 0);
}

TEST(Engine, SegmentAndNeighbourMaxGiveTheSameValuesWithoutRecording) {
  // Inference takes an argmax-free path (autograd/ops_segment.cpp): the same numbers.
  Rng rng(8);
  Mat x(40, 37);
  for (Index i = 0; i < x.size(); ++i) x.data()[i] = static_cast<float>(rng.uniform() - 0.5);
  x(3, 4) = x(5, 4);  // a tie
  ag::IndexLists lists;
  lists.add_list({3, 5, 7});
  lists.add_list({});
  lists.add_list({39, 0, 1, 2, 20});
  const std::vector<std::int32_t> table = {1, 2, 3, 4, 5, 6, 38, 39};
  Var<float> v(x, true);
  const Mat recorded = ag::segment_max(v, lists).value();
  const Mat recorded_nb = ag::neighbour_max(v, table, 2).value();
  ag::NoGradGuard no_grad;
  EXPECT_EQ(ag::segment_max(v, lists).value(), recorded);
  EXPECT_EQ(ag::neighbour_max(v, table, 2).value(), recorded_nb);
  EXPECT_TRUE((recorded.row(1).array() == 0).all());  // an empty list aggregates to 0
}

TEST(Engine, OutOfRangeIndexListThrows) {
  Var<double> v(MatD::Zero(2, 2));
  ag::IndexLists lists;
  lists.add_list({0, 2});
  EXPECT_THROW(ag::segment_max(v, lists), Error);
  EXPECT_THROW(ag::neighbour_max(v, {0, 5}, 2), Error);
}

TEST(Engine, DropoutKeepsExpectationAndIsReproducible) {
  Var<double> x(MatD::Ones(200, 100));
  Rng a(5), b(5);
  Var<double> ya = ag::dropout(x, 0.5, true, a);
  Var<double> yb = ag::dropout(x, 0.5, true, b);
  EXPECT_TRUE(ya.value() == yb.value());
  const double zeros = (ya.value().array() == 0).cast<double>().sum() / ya.value().size();
  EXPECT_NEAR(zeros, 0.5, 0.02);
  EXPECT_NEAR(ya.value().mean(), 1.0, 0.03);
  Rng c(5);
  EXPECT_TRUE(ag::dropout(x, 0.5, false, c).value() == x.value());  // eval: identity
}

TEST(Engine, DropoutWithoutRecordingDrawsTheSameMask) {
  // The recorded path (a mask kept for backward) and the inference path (none kept) must give
  // the same values and leave the stream at the same state; both must be "uniform() < p drops".
  MatD x = MatD::Random(37, 29);
  for (double p : {0.5, 0.3, 0.123456789}) {
    Var<double> leaf(x, /*requires_grad=*/true);
    Rng a(7), b(7), ref(7);
    const Var<double> recorded = ag::dropout(leaf, p, true, a);
    MatD inferred;
    {
      const ag::NoGradGuard no_grad;
      inferred = ag::dropout(leaf, p, true, b).value();
    }
    EXPECT_TRUE(recorded.value() == inferred) << p;
    EXPECT_EQ(a.next_u64(), b.next_u64()) << p;
    for (Index k = 0; k < x.size(); ++k) {
      const double want = ref.uniform() < p ? 0.0 : x.data()[k] * (1.0 / (1.0 - p));
      ASSERT_EQ(inferred.data()[k], want) << p << " at " << k;
    }
  }
}

TEST(Engine, BceValuesMatchClosedForm) {
  MatD logits(2, 1), y(2, 1);
  logits << 2.0, -300.0;  // -300 would overflow a naive exp
  y << 1.0, 1.0;
  const double expected = (std::log1p(std::exp(-2.0)) + 300.0) / 2;
  EXPECT_NEAR(ag::bce_with_logits(Var<double>(logits), y).item(), expected, 1e-12);
  MatD p(2, 1);
  p << 0.0, 0.25;  // log(0) is clamped at -100 as in PyTorch
  EXPECT_NEAR(ag::bce(Var<double>(p), y).item(), (100.0 - std::log(0.25)) / 2, 1e-12);
}

}  // namespace
}  // namespace nerp

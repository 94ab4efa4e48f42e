// Every op's gradient against central differences in float64.
#include <gtest/gtest.h>

#include "autograd/gradcheck.h"
#include "test_util.h"

namespace nerp {
namespace {

using ag::Var;
using V = std::vector<Var<double>>;
using test::random_mat;
using test::weighted_sum;

Var<double> leaf(const MatD& m) {
  return Var<double>(m, true);
}

void expect_grads_match(const std::function<Var<double>(V&)>& f, V inputs) {
  auto res = ag::gradcheck(f, std::move(inputs));
  EXPECT_TRUE(res.ok) << res.report;
}

TEST(Gradcheck, Matmul) {
  Rng r(1);
  expect_grads_match([](V& v) { return weighted_sum(ag::matmul(v[0], v[1])); },
                     {leaf(random_mat(r, 3, 4)), leaf(random_mat(r, 4, 5))});
}

TEST(Gradcheck, LinearWithAndWithoutBias) {
  Rng r(2);
  expect_grads_match(
      [](V& v) { return weighted_sum(ag::linear(v[0], v[1], v[2])); },
      {leaf(random_mat(r, 5, 3)), leaf(random_mat(r, 4, 3)), leaf(random_mat(r, 1, 4))});
  expect_grads_match([](V& v) { return weighted_sum(ag::linear(v[0], v[1])); },
                     {leaf(random_mat(r, 5, 3)), leaf(random_mat(r, 4, 3))});
}

TEST(Gradcheck, BroadcastingAddSubMul) {
  Rng r(3);
  const std::vector<std::pair<Index, Index>> shapes{{4, 3}, {1, 3}, {4, 1}, {1, 1}};
  for (auto [br, bc] : shapes) {
    for (int op = 0; op < 3; ++op) {
      auto f = [op](V& v) {
        if (op == 0) return weighted_sum(ag::add(v[0], v[1]));
        if (op == 1) return weighted_sum(ag::sub(v[0], v[1]));
        return weighted_sum(ag::mul(v[0], v[1]));
      };
      SCOPED_TRACE("op " + std::to_string(op) + " b " + shape_str(br, bc));
      expect_grads_match(f, {leaf(random_mat(r, 4, 3)), leaf(random_mat(r, br, bc))});
      // Broadcasting on the left operand too.
      expect_grads_match(f, {leaf(random_mat(r, br, bc)), leaf(random_mat(r, 4, 3))});
    }
  }
}

TEST(Gradcheck, ScaleReluSigmoid) {
  Rng r(4);
  expect_grads_match([](V& v) { return weighted_sum(ag::scale(v[0], -2.5)); },
                     {leaf(random_mat(r, 3, 3))});
  expect_grads_match([](V& v) { return weighted_sum(ag::relu(v[0])); },
                     {leaf(test::away_from_zero(r, 4, 5))});
  expect_grads_match([](V& v) { return weighted_sum(ag::sigmoid(v[0])); },
                     {leaf(random_mat(r, 4, 5, -6, 6))});
}

TEST(Gradcheck, RowNormSumMean) {
  Rng r(5);
  expect_grads_match([](V& v) { return weighted_sum(ag::row_l2_norm(v[0])); },
                     {leaf(random_mat(r, 4, 3))});
  expect_grads_match([](V& v) { return ag::sum(v[0]); }, {leaf(random_mat(r, 2, 3))});
  expect_grads_match([](V& v) { return ag::mean(v[0]); }, {leaf(random_mat(r, 2, 3))});
}

TEST(Gradcheck, ConcatAndGather) {
  Rng r(6);
  expect_grads_match(
      [](V& v) {
        return weighted_sum(ag::concat_rows<double>({v[0], v[1]}));
      },
      {leaf(random_mat(r, 2, 3)), leaf(random_mat(r, 4, 3))});
  expect_grads_match(
      [](V& v) {
        return weighted_sum(ag::concat_cols<double>({v[0], v[1], v[0]}));
      },
      {leaf(random_mat(r, 3, 2)), leaf(random_mat(r, 3, 1))});
  // Repeated indices: gradients of duplicates must add up.
  expect_grads_match(
      [](V& v) {
        return weighted_sum(ag::gather_rows(v[0], {2, 0, 2, 1}));
      },
      {leaf(random_mat(r, 3, 4))});
}

TEST(Gradcheck, SegmentMaxMeanAndNeighbourMax) {
  Rng r(7);
  ag::IndexLists lists;
  lists.add_list({0, 2, 4});
  lists.add_list({1});
  lists.add_list({});  // empty: output 0, no gradient
  lists.add_list({3, 4, 0, 1});
  expect_grads_match([&](V& v) { return weighted_sum(ag::segment_max(v[0], lists)); },
                     {leaf(random_mat(r, 5, 6))});
  expect_grads_match([&](V& v) { return weighted_sum(ag::segment_mean(v[0], lists)); },
                     {leaf(random_mat(r, 5, 6))});
  const std::vector<std::int32_t> table{1, 2, 0, 2, 0, 1, 3, 3};  // degree 2, 4 rows
  expect_grads_match([&](V& v) { return weighted_sum(ag::neighbour_max(v[0], table, 2)); },
                     {leaf(random_mat(r, 4, 6))});
}

TEST(Gradcheck, DropoutWithFixedMask) {
  Rng r(8);
  // The same stream state for every evaluation makes the mask a constant of f.
  expect_grads_match(
      [](V& v) {
        Rng mask_rng(123);
        return weighted_sum(ag::dropout(v[0], 0.3, true, mask_rng));
      },
      {leaf(random_mat(r, 6, 7))});
}

TEST(Gradcheck, BceLosses) {
  Rng r(9);
  const MatD y = (random_mat(r, 6, 1, 0, 1).array() > 0.5).cast<double>().matrix();
  const MatD w = random_mat(r, 6, 1, 0.1, 1.0);
  expect_grads_match([&](V& v) { return ag::bce_with_logits(v[0], y); },
                     {leaf(random_mat(r, 6, 1, -8, 8))});
  expect_grads_match([&](V& v) { return ag::bce_with_logits(v[0], y, &w); },
                     {leaf(random_mat(r, 6, 1, -3, 3))});
  expect_grads_match([&](V& v) { return ag::bce(v[0], y); },
                     {leaf(random_mat(r, 6, 1, 0.05, 0.95))});
}

TEST(Gradcheck, DeepCompositionWithSharedSubexpression) {
  Rng r(10);
  // x feeds two branches that meet again: the engine must sum both paths, once each.
  expect_grads_match(
      [](V& v) {
        Var<double> h = ag::relu(ag::linear(v[0], v[1], v[2]));
        Var<double> a = ag::sigmoid(h);
        Var<double> b = ag::mul(h, h);
        return ag::mean(ag::row_l2_norm(ag::add(a, b)));
      },
      {leaf(test::away_from_zero(r, 4, 3)), leaf(random_mat(r, 5, 3)), leaf(random_mat(r, 1, 5))});
}

}  // namespace
}  // namespace nerp

namespace nerp {
namespace {

TEST(Gradcheck, PooledLinear) {
  Rng r(11);
  ag::IndexLists sets;
  sets.add_list({0, 2});
  sets.add_list({1, 2, 3});
  sets.add_list({});
  sets.add_list({3, 0});
  expect_grads_match(
      [&](V& v) { return weighted_sum(ag::pooled_linear(v[0], v[1], v[2], sets)); },
      {leaf(random_mat(r, 4, 3)), leaf(random_mat(r, 5, 4)), leaf(random_mat(r, 1, 5))});
  expect_grads_match(
      [&](V& v) { return weighted_sum(ag::pooled_linear(v[0], v[1], Var<double>(), sets)); },
      {leaf(random_mat(r, 4, 3)), leaf(random_mat(r, 5, 4))});
}

TEST(PooledLinear, EqualsLinearOnMaterialisedPooledInput) {
  Rng r(12);
  ag::IndexLists sets;
  sets.add_list({0, 1});
  sets.add_list({1, 2, 3});
  const Var<double> h(random_mat(r, 4, 3)), w(random_mat(r, 5, 4)), b(random_mat(r, 1, 5));
  const Var<double> ones(MatD::Ones(2, 1));
  const MatD direct =
      ag::linear(ag::concat_cols<double>({ag::segment_mean(h, sets), ones}), w, b).value();
  EXPECT_TRUE(ag::pooled_linear(h, w, b, sets).value().isApprox(direct, 1e-12));
  EXPECT_THROW(ag::pooled_linear(h, Var<double>(random_mat(r, 5, 3)), b, sets), ShapeError);
}

}  // namespace
}  // namespace nerp

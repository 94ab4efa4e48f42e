#pragma once
// The differentiable ops. Shapes are (rows, cols); a "row" is one node, set, sample or point.
// Every op checks its shapes and throws nerp::ShapeError naming both shapes, in Release too.
// Gradient rules (d = upstream gradient of the output):
//   matmul      C = A B              dA = d Bᵀ, dB = Aᵀ d
//   linear      Y = X Wᵀ + b         dX = d W, dW = dᵀ X, db = Σ_rows d
//   add/sub/mul broadcast            reduce d over broadcast dims (mul: times the other operand)
//   relu        Y = max(X, 0)        dX = d [X > 0]           (gradient 0 at X = 0, as PyTorch)
//   sigmoid     Y = σ(X)             dX = d Y (1 - Y)
//   row_l2_norm y_r = ||x_r||        dX_r = d_r x_r / y_r     (0 where y_r = 0)
//   sum / mean                       d broadcast (/ numel)
//   concat                           d sliced back to the parts
//   gather_rows Y = X[idx]           dX[idx[k]] += d[k]
//   segment_max Y_s = max_{i∈L_s} X_i  dX[argmax] += d    (ties: first item in list order wins;
//                                                         empty list: 0, no gradient)
//   segment_mean Y_s = mean_{i∈L_s} X_i  dX_i += d_s / |L_s|   (empty list: 0)
//   dropout     Y = X m / (1-p)      dX = d m / (1-p)
//   pooled_linear Y_s = W [mean_{i∈s} h_i, 1] + b   dh_i = Σ_{s∋i} d_s W[:, :H] / |s|,
//                                    dW = [Σ_i dy_iᵀ h_i, Σ_s d_s], db = Σ_s d_s
//   bce_with_logits  l = max(x,0) - x y + log(1 + e^-|x|)    dx = σ(x) - y
//   bce (probabilities) l = -(y max(log p, -100) + (1-y) max(log(1-p), -100))
//                                    dp = (p - y) / max(p (1-p), 1e-12)   (PyTorch's rule)
#include <cstdint>
#include <vector>

#include "autograd/index_lists.h"
#include "autograd/variable.h"
#include "core/rng.h"

namespace nerp::ag {

// Floating-point operations done by matmul/linear (forward and backward) since the last reset:
// the benchmark divides by time to report achieved GFLOP/s. Relaxed atomic: cheap, thread-safe.
std::int64_t gemm_flops();
void reset_gemm_flops();
void count_gemm_flops(Index m, Index k, Index n);  // adds 2 m k n

// (N, K) x (K, M) -> (N, M)
template <typename T>
Var<T> matmul(const Var<T>& a, const Var<T>& b);
// x (N, in), w (out, in), b (1, out) or undefined -> (N, out). PyTorch's nn.Linear layout.
template <typename T>
Var<T> linear(const Var<T>& x, const Var<T>& w, const Var<T>& b = Var<T>());

// Element-wise with broadcasting: each dim of a and b must be equal or 1. -> (max rows, max cols)
template <typename T>
Var<T> add(const Var<T>& a, const Var<T>& b);
template <typename T>
Var<T> sub(const Var<T>& a, const Var<T>& b);
template <typename T>
Var<T> mul(const Var<T>& a, const Var<T>& b);
// x * c for a constant c.
template <typename T>
Var<T> scale(const Var<T>& x, T c);

template <typename T>
Var<T> relu(const Var<T>& x);
template <typename T>
Var<T> sigmoid(const Var<T>& x);

// (N, M) -> (N, 1)
template <typename T>
Var<T> row_l2_norm(const Var<T>& x);
// (N, M) -> (1, 1)
template <typename T>
Var<T> sum(const Var<T>& x);
template <typename T>
Var<T> mean(const Var<T>& x);

// Parts with equal cols -> (Σ rows, cols); parts with equal rows -> (rows, Σ cols).
template <typename T>
Var<T> concat_rows(const std::vector<Var<T>>& parts);
template <typename T>
Var<T> concat_cols(const std::vector<Var<T>>& parts);

// x (N, M), idx in [0, N) -> (idx.size(), M)
template <typename T>
Var<T> gather_rows(const Var<T>& x, const std::vector<std::int32_t>& idx);

// x (N, M), lists over rows of x -> (lists.num_lists(), M)
template <typename T>
Var<T> segment_max(const Var<T>& x, const IndexLists& lists);
template <typename T>
Var<T> segment_mean(const Var<T>& x, const IndexLists& lists);
// Fixed degree: table (S * degree) row-major, row s lists the `degree` neighbours of s.
// x (N, M) -> (S, M). Same semantics as segment_max with every list of length `degree`.
template <typename T>
Var<T> neighbour_max(const Var<T>& x, const std::vector<std::int32_t>& table, int degree);

// Linear on mean-pooled rows with a constant 1 appended, without building the pooled input:
// h (N, H), w (out, H + 1), b (1, out) or undefined, sets over rows of h -> (S, out) with
//   out_s = w · [mean_{i∈s} h_i, 1] + b.        (Empty set: w[:, H] + b.)
template <typename T>
Var<T> pooled_linear(const Var<T>& h, const Var<T>& w, const Var<T>& b, const IndexLists& sets);

// Where a batch's rows sit in a larger batch that was split among processes (data-parallel
// training, docs/design.md §16): `before` rows precede them and `after` rows follow. A random
// op draws the numbers of those rows too and drops them, so that every share of the larger
// batch gets the numbers the whole batch would have got, and `rng` ends where it would.
struct RowShare {
  Index before = 0, after = 0;
};

// Inverted dropout: in training zeroes each element with probability p and scales the rest by
// 1/(1-p), drawing the mask from `rng` (row by row: the rows of `share` around x's own are
// drawn and skipped); with training == false or p == 0 it returns x itself.
template <typename T>
Var<T> dropout(const Var<T>& x, double p, bool training, Rng& rng, RowShare share = {});

// Binary cross-entropy on logits (N, 1) against constant targets (N, 1) in [0, 1].
// With weights (N, 1): Σ_i w_i l_i; without: mean_i l_i (PyTorch BCEWithLogitsLoss). -> (1, 1)
template <typename T>
Var<T> bce_with_logits(const Var<T>& logits, const MatT<T>& targets,
                       const MatT<T>* weights = nullptr);
// Binary cross-entropy on probabilities (N, 1), PyTorch BCELoss (mean) with its log clamp. -> (1,
// 1)
template <typename T>
Var<T> bce(const Var<T>& probs, const MatT<T>& targets);

}  // namespace nerp::ag

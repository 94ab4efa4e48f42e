#include "graph/hungarian.h"

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace nerp::graph {
namespace {

// Kuhn-Munkres with row/column potentials for n <= m (rows are the smaller side), all costs
// finite. Rows and columns are 1-based inside; column 0 is the virtual start of each
// augmenting path. Returns the column of each row.
//   a: (n, m) finite costs, n <= m
std::vector<int> solve_rows_le_cols(const MatD& a) {
  const int n = static_cast<int>(a.rows()), m = static_cast<int>(a.cols());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0), v(m + 1, 0), minv(m + 1);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);  // p[j]: row matched to column j (0 = none)
  std::vector<char> used(m + 1);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::fill(minv.begin(), minv.end(), kInf);
    std::fill(used.begin(), used.end(), 0);
    // Dijkstra-like growth of the alternating tree on reduced costs until a free column is hit.
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = a(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    // Flip the augmenting path back to its start.
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> row_to_col(n, -1);
  for (int j = 1; j <= m; ++j)
    if (p[j] != 0) row_to_col[p[j] - 1] = j - 1;
  return row_to_col;
}

}  // namespace

int Assignment::num_assigned() const {
  int k = 0;
  for (int c : row_to_col) k += c >= 0;
  return k;
}

Assignment hungarian(const MatD& cost) {
  const Index rows = cost.rows(), cols = cost.cols();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  bool any_forbidden = false;
  for (Index r = 0; r < rows; ++r) {
    for (Index c = 0; c < cols; ++c) {
      const double x = cost(r, c);
      if (std::isnan(x) || x == -std::numeric_limits<double>::infinity()) {
        throw Error("hungarian: cost" + shape_str(rows, cols) + " entry (" + std::to_string(r) +
                    ", " + std::to_string(c) + "): expected a finite value or +inf, got " +
                    std::to_string(x));
      }
      if (std::isinf(x)) {
        any_forbidden = true;
      } else {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
    }
  }
  Assignment out;
  out.row_to_col.assign(rows, -1);
  out.col_to_row.assign(cols, -1);
  if (rows == 0 || cols == 0) return out;

  // Forbidden pairs become a finite penalty M larger than any difference in finite cost
  // between two assignments (k pairs, each in [0, span] after the shift), so the solver first
  // minimises the number of forbidden pairs used and then the finite cost; the forbidden pairs
  // it could not avoid are dropped afterwards. The shift by `lo` keeps every entry >= 0 and
  // leaves the optimum unchanged (every full assignment has exactly k pairs).
  const Index k = std::min(rows, cols);
  const double span = std::isfinite(lo) ? hi - lo : 0.0;
  const double penalty = static_cast<double>(k) * span + 1.0 + span;
  NERP_CHECK(std::isfinite(penalty),
             "hungarian: cost" + shape_str(rows, cols) +
                 ": finite entries span too wide a range to rank forbidden (+inf) pairs");
  const bool transpose = rows > cols;  // the solver wants rows <= cols
  MatD a = transpose ? MatD(cost.transpose()) : cost;
  for (Index r = 0; r < a.rows(); ++r)
    for (Index c = 0; c < a.cols(); ++c)
      a(r, c) = std::isinf(a(r, c)) ? penalty : a(r, c) - (std::isfinite(lo) ? lo : 0.0);

  const std::vector<int> match = solve_rows_le_cols(a);
  for (int i = 0; i < static_cast<int>(match.size()); ++i) {
    const int r = transpose ? match[i] : i, c = transpose ? i : match[i];
    if (any_forbidden && std::isinf(cost(r, c))) continue;
    out.row_to_col[r] = c;
    out.col_to_row[c] = r;
    out.cost += cost(r, c);
  }
  return out;
}

}  // namespace nerp::graph

#pragma once
// Minimum-cost assignment of a rectangular cost matrix (Kuhn-Munkres with potentials, O(n^2 m)).
//
// Object alignment (paper IV-A) pairs the objects of the current and the target observation by
// "minimizing the assignment cost using Hungarian method". Segmentation can miss or merge an
// object, so the two sides need not have the same size, and some pairs may be ruled out (cost
// +inf) because their descriptors are too different to be the same object.
#include <vector>

#include "core/tensor.h"

namespace nerp::graph {

struct Assignment {
  std::vector<int> row_to_col;  // (R) column assigned to each row, -1 when unassigned
  std::vector<int> col_to_row;  // (C) row assigned to each column, -1 when unassigned
  double cost = 0;              // sum of the costs of the assigned pairs (all finite)
  int num_assigned() const;
};

// Solves min sum cost(r, c) over one-to-one assignments.
//   cost: (R, C) finite costs, or +inf for a forbidden pair. R, C >= 0 (an empty side gives an
//         empty assignment). Costs may be negative.
//   requires: no NaN and no -inf entry; throws nerp::Error naming `cost` and the entry otherwise.
//   ensures:  - with no +inf entry, exactly min(R, C) pairs are assigned (the smaller side is
//               fully assigned) and their total cost is minimal;
//             - with +inf entries, the result is the minimum-cost one among the assignments that
//               use the *most* allowed pairs (forbidden pairs are never returned; their rows and
//               columns are left unassigned). Lexicographic on purpose: a forbidden pair means
//               "not the same object", and a match count must not be traded for a lower cost.
//             - row_to_col and col_to_row are inverse to each other.
Assignment hungarian(const MatD& cost);

}  // namespace nerp::graph

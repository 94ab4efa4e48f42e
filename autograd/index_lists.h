#pragma once
// Variable-length index lists in CSR form: list s holds items[offsets[s] .. offsets[s+1]).
// Used for k-set neighbourhoods, k-set membership and node -> k-set readouts.
#include <cstdint>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/tensor.h"

namespace nerp::ag {

struct IndexLists {
  std::vector<std::int32_t> offsets{0};  // size num_lists() + 1, non-decreasing
  std::vector<std::int32_t> items;       // row indices into the tensor the lists refer to

  std::int32_t num_lists() const { return static_cast<std::int32_t>(offsets.size()) - 1; }
  std::int32_t size(std::int32_t s) const { return offsets[s + 1] - offsets[s]; }
  void add_list(const std::vector<std::int32_t>& list) {
    items.insert(items.end(), list.begin(), list.end());
    offsets.push_back(static_cast<std::int32_t>(items.size()));
  }
  // Appends another set of lists whose items are shifted by `item_offset` (batching graphs).
  void append(const IndexLists& other, std::int32_t item_offset) {
    for (std::int32_t s = 0; s < other.num_lists(); ++s) {
      for (std::int32_t k = other.offsets[s]; k < other.offsets[s + 1]; ++k)
        items.push_back(other.items[k] + item_offset);
      offsets.push_back(static_cast<std::int32_t>(items.size()));
    }
  }
  // Throws if any item is outside [0, rows): an index bug must not become a wild read.
  void check(std::int64_t rows, const std::string& what) const {
    NERP_CHECK(!offsets.empty() && offsets.front() == 0 &&
                   offsets.back() == static_cast<std::int32_t>(items.size()),
               what + ": malformed index lists (offsets do not cover the items)");
    for (auto i : items)
      NERP_CHECK(i >= 0 && i < rows, what + ": index " + std::to_string(i) +
                                         " out of range for a tensor with " + std::to_string(rows) +
                                         " rows");
  }
};

// Mean of each list's rows: x (N, M) -> (S, M); an empty list gives a zero row.
template <typename T>
MatT<T> mean_rows(const MatT<T>& x, const IndexLists& lists) {
  MatT<T> out = MatT<T>::Zero(lists.num_lists(), x.cols());
  for (std::int32_t s = 0; s < lists.num_lists(); ++s) {
    const std::int32_t n = lists.size(s);
    if (n == 0) continue;
    for (std::int32_t k = lists.offsets[s]; k < lists.offsets[s + 1]; ++k)
      out.row(s) += x.row(lists.items[k]);
    out.row(s) /= static_cast<T>(n);
  }
  return out;
}

// The adjoint of mean_rows: g (S, M) -> (rows, M), each list's row shared equally by its items.
template <typename T>
MatT<T> spread_mean(const MatT<T>& g, const IndexLists& lists, Index rows) {
  MatT<T> out = MatT<T>::Zero(rows, g.cols());
  for (std::int32_t s = 0; s < lists.num_lists(); ++s) {
    const std::int32_t n = lists.size(s);
    if (n == 0) continue;
    const T inv = T(1) / static_cast<T>(n);
    for (std::int32_t k = lists.offsets[s]; k < lists.offsets[s + 1]; ++k)
      out.row(lists.items[k]) += g.row(s) * inv;
  }
  return out;
}

}  // namespace nerp::ag

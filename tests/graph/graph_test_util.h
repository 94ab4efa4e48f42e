#pragma once
// Helpers shared by the graph tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/error.h"
#include "graph/segment.h"
#include "synthetic_scene.h"

namespace nerp::graph::test {

// The message of the nerp::Error `f` throws; fails the test if it throws nothing.
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected nerp::Error";
  return "";
}

// The instance id most of a segment's points carry (the truth behind a pcl segment).
inline std::int32_t majority_id(const Segment& s, const std::vector<std::int32_t>& ids) {
  std::map<std::int32_t, int> votes;
  for (std::int32_t i : s.indices) ++votes[ids[i]];
  return std::max_element(votes.begin(), votes.end(),
                          [](const auto& a, const auto& b) { return a.second < b.second; })
      ->first;
}

// The same objects somewhere else: every object takes the place of the next one (a derangement,
// as in the paper's problems), turns by an extra yaw, and the list order is shuffled so the
// cloud's point order and the segments' order differ from the original.
inline std::vector<SolidSpec> permuted(const std::vector<SolidSpec>& solids, Rng& rng) {
  std::vector<SolidSpec> out = solids;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const SolidSpec& next = solids[(k + 1) % solids.size()];
    out[k].x = next.x;
    out[k].y = next.y;
    out[k].yaw += static_cast<float>(rng.uniform(-1.0, 1.0));
  }
  rng.shuffle(out);
  return out;
}

}  // namespace nerp::graph::test

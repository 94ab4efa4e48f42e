#include "plan/storage_search.h"

#include "core/error.h"

namespace nerp::plan {

Mat only_node(const Mat& offsets, int keep, const Vec3& keep_offset) {
  Mat o = Mat::Constant(offsets.rows(), 3, 0.0f);
  o.col(0).setConstant(kFarAway);
  o.row(keep) = keep_offset.transpose();
  return o;
}

std::optional<Vec3> find_storage(const Mat& nodes, const Mat& offsets, int j,
                                 const std::vector<const Mat*>& scenes,
                                 const CollisionChecker& checker, const sim::TableSpec& table,
                                 const StorageSearch& search, Rng& rng, CollisionStats* stats,
                                 const std::function<bool(const Vec3&)>& reject) {
  const Index n = nodes.rows();
  NERP_CHECK_SHAPE(
      nodes.cols() == 6 && offsets.rows() == n && offsets.cols() == 3 && checker.num_nodes() == n,
      "find_storage: nodes " + shape_str(nodes) + ", offsets " + shape_str(offsets) +
          ", checker of " + std::to_string(checker.num_nodes()) +
          " nodes; expected (n, 6), (n, 3), n");
  NERP_CHECK(j >= 0 && j < n,
             "find_storage: node " + std::to_string(j) + " of " + std::to_string(n));
  for (const Mat* s : scenes)
    NERP_CHECK_SHAPE(s && s->rows() == n && s->cols() == 3,
                     "find_storage: every scene must be (n, 3) offsets");
  const Vec3 from = nodes.row(j).head<3>().transpose() + offsets.row(j).transpose();
  const double hx = table.half_x(), hy = table.half_y();
  for (int round = 0; round < search.rounds; ++round) {
    std::vector<Vec3> deltas;
    for (int b = 0; b < search.candidates; ++b) {
      const Vec3 spot(static_cast<float>(rng.uniform(-hx, hx)),
                      static_cast<float>(rng.uniform(-hy, hy)), from.z());
      const Vec3 d = spot - from;
      if (checker.on_table(j, offsets.row(j).transpose() + d) && !(reject && reject(d)))
        deltas.push_back(d);
    }
    if (deltas.empty()) continue;
    // Scene-major: query s * |deltas| + b is candidate b in scene s.
    std::vector<CollisionChecker::Query> q;
    for (const Mat* s : scenes)
      for (const Vec3& d : deltas) q.push_back({j, offsets.row(j).transpose() + d, s});
    const std::vector<std::uint8_t> hit = checker.collides(q, rng, stats);
    std::vector<std::size_t> free;
    for (std::size_t b = 0; b < deltas.size(); ++b) {
      bool clear = true;
      for (std::size_t s = 0; s < scenes.size() && clear; ++s) clear = !hit[s * deltas.size() + b];
      if (clear) free.push_back(b);
    }
    if (!free.empty()) return deltas[free[rng.below(free.size())]];
  }
  return std::nullopt;
}

}  // namespace nerp::plan

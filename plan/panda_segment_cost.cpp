#include "plan/panda_segment_cost.h"

#include <algorithm>
#include <limits>
#include <string>

#include "core/error.h"
#include "plan/panda_tuning.h"

namespace nerp::plan::panda {

SegmentCost::SegmentCost(const PandaExecutorParams& params, const sim::PandaKinematics& kin,
                         const sim::World& world, const sim::PandaJoints& target, double opening,
                         int exclude_id, const HeldCloud* held,
                         const std::vector<OtherCloud>* others, const PairCollisionModel* model,
                         Rng& rng, std::int64_t& net_pairs)
    : p_(params),
      kin_(kin),
      world_(world),
      target_(target),
      opening_(opening),
      held_(held),
      others_(others),
      model_(model),
      rng_(rng),
      net_pairs_(net_pairs) {
  query_.max_distance = std::max(p_.arm_clearance, 1e-3);
  query_.exclude_id = exclude_id;
  query_.include_base = false;
}

Eigen::VectorXd SegmentCost::evaluate(const MppiBatch& b) {
  const int K = b.samples, T = b.horizon;
  Eigen::VectorXd cost = Eigen::VectorXd::Zero(K);
  std::vector<PairRef> refs;
  for (int k = 0; k < K; ++k)
    for (int t = 1; t <= T; ++t)
      add_state(k, t, T, b.states.row(static_cast<Index>(k) * (T + 1) + t).transpose(), cost(k),
                refs);
  add_net_costs(refs, cost);
  return cost;
}

void SegmentCost::add_state(int k, int t, int horizon, const sim::PandaJoints& q, double& cost,
                            std::vector<PairRef>& refs) const {
  // Each term is added on its own, in this order: the sums are part of the episode's bytes.
  cost += p_.goal_weight * (q - target_).squaredNorm();
  const sim::PandaFrames f = kin_.forward(q);
  const sim::PandaGeometry g = sim::PandaBody::geometry(f, opening_);
  const double d = sim::PandaBody::scene_distance(g, world_, query_).distance;
  if (d < p_.arm_clearance)
    cost += p_.clearance_weight * (p_.arm_clearance - d) * (p_.arm_clearance - d);
  if (d < -kContact) cost += p_.contact_cost;
  if (!held_) return;
  const Eigen::Isometry3d& tcp = f[sim::PandaFrame::kTcp];
  double low = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& c : held_->corners) low = std::min(low, (tcp * c).z());
  if (low < 0) cost += p_.contact_cost;
  if (!model_ || (t != 1 && t % std::max(1, p_.net_time_stride) != 0 && t != horizon)) return;
  const Eigen::Vector3d centre = tcp * held_->sphere.centre;
  for (std::size_t j = 0; j < others_->size(); ++j) {
    const Sphere& s = (*others_)[j].sphere;
    const double gap = (centre - s.centre).norm() - held_->sphere.radius - s.radius;
    if (gap <= p_.collision_margin) refs.push_back({k, tcp, static_cast<int>(j), gap});
  }
}

void SegmentCost::add_net_costs(std::vector<PairRef>& refs, Eigen::VectorXd& cost) {
  // Over the budget: the pairs whose spheres overlap deepest are the likeliest collisions;
  // the rest count as free.
  if (p_.max_net_pairs > 0 && static_cast<int>(refs.size()) > p_.max_net_pairs) {
    std::nth_element(refs.begin(), refs.begin() + p_.max_net_pairs, refs.end(),
                     [](const PairRef& a, const PairRef& b) { return a.gap < b.gap; });
    refs.resize(static_cast<std::size_t>(p_.max_net_pairs));
  }
  if (refs.empty()) return;
  std::vector<CloudPair> pairs;
  pairs.reserve(refs.size());
  for (const PairRef& r : refs)
    pairs.push_back(
        {to_rows(r.tcp * held_->points), (*others_)[static_cast<std::size_t>(r.other)].points});
  const std::vector<float> prob = model_->probabilities(pairs, rng_);
  NERP_CHECK(prob.size() == pairs.size(), "panda: the collision model returned " +
                                              std::to_string(prob.size()) + " values for " +
                                              std::to_string(pairs.size()) + " pairs");
  for (std::size_t i = 0; i < refs.size(); ++i)
    if (prob[i] > p_.collision_threshold) cost(refs[i].k) += p_.net_cost;
  net_pairs_ += static_cast<std::int64_t>(pairs.size());
}

}  // namespace nerp::plan::panda

#pragma once
// What the Panda executor plans before it moves (Algorithm 1 lines 34-38 on the robot's side):
// the placements to try, which of them u_ξ finds free, and a grasp and a placement that are
// both reachable without contact, as the joint states of their waypoints and straight
// segments. Internal to plan/panda_*.cpp.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/rng.h"
#include "plan/collision_checker.h"
#include "plan/grasp.h"
#include "plan/panda_clouds.h"
#include "plan/panda_motion.h"
#include "plan/panda_params.h"
#include "plan/policy.h"

namespace nerp::plan::panda {

// A grasp the arm can carry out: the joint states of its waypoints and straight segments.
struct GraspPlan {
  GraspCandidate grasp;
  Eigen::Isometry3d tcp;               // grasp TCP pose (possibly turned by pi)
  sim::PandaJoints pre;                // at approach_height above
  std::vector<sim::PandaJoints> down;  // pre -> grasp, ends at the grasp
  std::vector<sim::PandaJoints> up;    // grasp -> lift
};

struct PlacePlan {
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();  // object translation (z = 0)
  double yaw = 0;                      // radians the object turns about the placements' pivot
  sim::PandaJoints pre;                // above the place pose
  std::vector<sim::PandaJoints> down;  // pre -> place
};

// Why waypoints were rejected, for the "no ik" message.
struct Tally {
  int unreachable = 0, crowded = 0, bent = 0;
  bool reachable(const std::optional<sim::PandaJoints>& q) { return q || (++unreachable, false); }
  bool clear(bool ok) { return ok || (++crowded, false); }
  bool straight(bool ok) { return ok || (++bent, false); }
  std::string summary() const;
};

// Where and how the held object may be put down: each shift (an object translation, z = 0)
// with each yaw (radians about the vertical through pivot). The task asks for positions only, so
// a turned object is as good at its goal as an unturned one, and turning moves the fingers off a
// neighbour that stands where they would come down at the pick's yaw (docs/design.md §9). The
// turn pivots on the grasp's footprint centre (the midpoint of the cloud's extents, which a
// partial view biases much less than the node's centroid): an object whose true centre is b
// metres from the pivot ends 2 b sin(yaw / 2) from where the unturned placement would put it,
// hence small yaws first.
struct Placements {
  std::vector<Eigen::Vector3d> shifts;              // best first
  std::vector<double> yaws;                         // tried in order at each shift
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();  // table frame, z = 0
  // The rigid motion (table frame) that puts the object down at shift i turned by yaw j.
  Eigen::Isometry3d motion(std::size_t i, std::size_t j) const;
};

// The placements to try: the decision's placement points (M, 3) by ascending cost (stable),
// each minus the node's position, at most max_placements; without placement points the planned
// delta alone; each with every yaw of `yaws` (radians, tried in that order) about pivot (table
// frame; its z is dropped). The object goes back to the height it came from.
//   requires: !yaws.empty().
Placements placements(const ExecutionRequest& request, int max_placements,
                      const std::vector<double>& yaws, const Eigen::Vector3d& pivot);

// `yaws` (radians) reordered so that those bringing an object already turned by `turned` (radians,
// from where the episode found it) nearest to its original yaw come first; ties keep their order.
// turned = 0 keeps {0, 20, -20, ...} as listed.
std::vector<double> undo_first(const std::vector<double>& yaws, double turned);

// u_ξ on the object's cloud moved by each placement (shift and yaw) against the others' clouds:
// the same for every grasp, so each placement is scored once, when first asked (one thinning of
// the object's cloud and one batched query of rng per placement, in the order asked). Without a
// model every placement is free.
class PlacementScreen {
 public:
  // requires: every reference outlives the screen.
  PlacementScreen(const Mat& object_cloud, const std::vector<OtherCloud>& others,
                  const Placements& placements, const PairCollisionModel* model,
                  const PandaExecutorParams& params, int points, Rng& rng, std::int64_t& net_pairs);
  bool free(std::size_t shift, std::size_t yaw);
  int blocked() const;  // placements scored and found colliding

 private:
  const Mat& object_cloud_;
  const std::vector<OtherCloud>& others_;
  const Placements& placements_;
  const PairCollisionModel* model_;
  const PandaExecutorParams& p_;
  int points_;
  Rng& rng_;
  std::int64_t& net_pairs_;
  Sphere sphere_;             // the object cloud's, before any placement moves it
  std::vector<int> free_at_;  // [shift * yaws + yaw]: -1 not scored, 0 colliding, 1 free
};

// A grasp and a placement for it, or why there is none.
struct MotionPlan {
  std::optional<GraspPlan> grasp;  // with place, or nullopt
  PlacePlan place;
  std::string failure;  // when !grasp: the "no ik" message
};

// Grasp candidates in rank order, each also turned by pi; for each grasp with a reachable,
// contact-free approach and lift (at most p.max_grasp_plans of them), the shifts in order and at
// each shift the yaws in order, the placements that the screen finds free and whose pre-place
// and descent are reachable with the hand keeping its grip. The first such pair wins. id: the
// object's World id (its contact with the fingers is not a collision once held).
MotionPlan plan_motion(PandaMotion& motion, const GraspResult& grasps, const Placements& places,
                       PlacementScreen& screen, const PandaExecutorParams& p, int id);

}  // namespace nerp::plan::panda

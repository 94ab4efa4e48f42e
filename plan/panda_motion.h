#pragma once
// The Panda executor's motion primitives for one execute(): what the arm can check (its signed
// distance and contacts in the true world), plan (IK for a waypoint, a straight TCP line of IK
// points) and do (apply a joint state with the held object moving rigidly with the hand, joint
// interpolation, MPPI to a joint target with plan/panda_segment_cost.h). A motion that fails
// returns a message ("" when it succeeded); the executor decides what a failure means.
// Random streams: IK restarts and MPPI noise draw from the execute's stream, u_ξ's input
// subsamples from the stream handed to mppi_to's cost.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/rng.h"
#include "plan/collision_checker.h"
#include "plan/mppi.h"
#include "plan/panda_clouds.h"
#include "plan/panda_params.h"
#include "sim/panda_body.h"
#include "sim/panda_ik.h"
#include "sim/world.h"

namespace nerp::plan {

// One recorded instant of an execution (for frame sequences).
struct PandaFrame {
  sim::PandaJoints q = sim::PandaJoints::Zero();                // (7) radians
  double opening = 0.08;                                        // metres
  int held_world_id = 0;                                        // 0 = nothing held
  Eigen::Isometry3d held_pose = Eigen::Isometry3d::Identity();  // table frame
};

struct PandaStats {                   // summed over the executor's life
  std::int64_t control_steps = 0;     // MPPI control steps (each one Mppi::step)
  std::int64_t line_steps = 0;        // steps along interpolated segments (vertical, finishing)
  std::int64_t net_pairs = 0;         // u_ξ pairs scored
  double mppi_seconds = 0;            // inside Mppi::step, costs included
  std::int64_t guarded_releases = 0;  // place descents a contact ended (panda.guarded_place)
};

namespace panda {

// (7) the rest posture: elbow up, the hand pointing down over the base's +x.
sim::PandaJoints home_joints();

// PandaMotion::solve's IK without a world (also the reach test of robot-aware planning,
// plan/panda_feasibility.h): nullopt beyond the arm's reach from the shoulder (not tried), else
// the first solution that keeps kGoodLimitMargin from every joint limit from the home posture
// turned towards the target or from `seed` (no restarts), else `ik`'s solution with restarts
// when it keeps kMinLimitMargin. Restarts draw from rng.
//   requires: ik and seed_only built on kin (seed_only without restarts).
std::optional<sim::PandaJoints> solve_waypoint(const sim::PandaKinematics& kin,
                                               const sim::PandaIk& ik,
                                               const sim::PandaIk& seed_only,
                                               const Eigen::Isometry3d& tcp,
                                               const sim::PandaJoints& seed, Rng& rng);
// solve_waypoint's first try alone: whether IK from the home posture turned towards the target
// (a start that depends on the target only) reaches it keeping kGoodLimitMargin. Where this
// holds, solve_waypoint succeeds from any seed; where it does not, it depends on the seed and
// the random restarts.
bool reachable_directly(const sim::PandaKinematics& kin, const sim::PandaIk& seed_only,
                        const Eigen::Isometry3d& tcp, Rng& rng);
// IkOptions without restarts (the seed-only solver of solve_waypoint).
sim::IkOptions without_restarts(sim::IkOptions options);

class PandaMotion {
 public:
  // requires: every reference outlives the motion. q is the arm's state (updated by apply),
  // frames the recording (when params.record_frames), rng the execute's stream.
  PandaMotion(const PandaExecutorParams& p, const PairCollisionModel* model, sim::World& world,
              const sim::PandaConfig& robot, sim::PandaJoints& q, std::vector<PandaFrame>& frames,
              PandaStats& stats, Rng& rng);

  const sim::PandaKinematics& kinematics() const { return kin_; }
  const sim::PandaJoints& q() const { return q_; }  // (7) the arm's current state

  double opening = sim::kPandaMaxOpening;
  int held = 0;     // World id
  int grasped = 0;  // World id of the object being grasped (grasp_contact_depth applies), 0: none
  Eigen::Isometry3d held_in_tcp = Eigen::Isometry3d::Identity();     // object -> TCP frame
  Eigen::Isometry3d last_free_held = Eigen::Isometry3d::Identity();  // last contact-free pose
  // The held object's lowest bound where it rested when grasped: World::bounds of a compound or
  // curved shape reach a little below its true lowest point, so lower than this is the table.
  double held_rest_low = 0;
  // The physical grasp while one holds the object (PandaExecutorParams::physical_grasp): apply
  // then moves the object by the simulated fingers instead of rigidly with the hand, and sets
  // slipped when it moved more than max_slip in the hand.
  std::unique_ptr<sim::Grip> grip;
  bool slipped = false;
  // Whether the last apply's failure was the held object touching another object or the table
  // (not the arm, not a slip): what a guarded place descent stops at (panda.guarded_place).
  bool held_hit = false;
  // Waypoints of the last follow()'s path reached before it stopped (all of them on success).
  std::size_t followed = 0;

  // Signed distance of the arm at q to the world (exclude_id left out, the table included).
  sim::PandaDistance arm_distance(const sim::PandaJoints& q, double open, int exclude_id,
                                  double max_distance = 0.05) const;
  // The arm's contact at q (exclude_id left out), or nullopt when there is none: penetration
  // deeper than kContact, except up to grasp_contact_depth into the object being grasped.
  std::optional<sim::PandaDistance> contact(const sim::PandaJoints& q, double open,
                                            int exclude_id) const;

  // IK for a waypoint, preferring well-conditioned solutions: first from the home posture turned
  // towards the target and from `seed`, accepted when every joint keeps kGoodLimitMargin from
  // its limits; then PandaIk's random restarts, whose solutions may be contorted (a folded
  // elbow, J1 near its stop) and leave no room for the straight segments or for MPPI's limit
  // term. nullopt beyond the arm's reach (not tried) or without an acceptable solution.
  std::optional<sim::PandaJoints> solve(const Eigen::Isometry3d& tcp, const sim::PandaJoints& seed);
  // IK points every line_step along the straight TCP line from -> to (to's orientation), each
  // tracked from the one before, ending exactly at `to`; empty when a point has no solution
  // near its neighbour or the arm (at `open`, `exclude_id` left out) touches the scene there.
  std::vector<sim::PandaJoints> line(const sim::PandaJoints& start, const Eigen::Isometry3d& from,
                                     const Eigen::Isometry3d& to, double open, int exclude_id);

  // Applies a new joint state: moves the held object with the hand (or by the grip, over one
  // control step of mppi.dt seconds), records a frame, and checks the true world. Returns a
  // failure message ("" when nothing touched or slipped).
  std::string apply(const sim::PandaJoints& q);
  void record();  // a frame of the current state, when record_frames
  // Joint interpolation from the current state to target at the velocity limits, every step
  // applied.
  std::string interpolate_to(const sim::PandaJoints& target);
  std::string follow(const std::vector<sim::PandaJoints>& path);  // interpolate_to each
  // MPPI from the current state to the joint target q* (held object and others when carrying),
  // then the last short stretch by interpolation. "" on arrival, else a message; timeout is
  // set when it ran out of max_control_steps.
  std::string mppi_to(const sim::PandaJoints& target, const HeldCloud* held_cloud,
                      const std::vector<OtherCloud>* others, bool& timeout);

 private:
  const PandaExecutorParams& p_;
  const PairCollisionModel* model_;
  sim::World& world_;
  sim::PandaKinematics kin_;
  sim::PandaIk ik_, ik_seed_only_;  // with restarts; only the seed (max_restarts 0)
  sim::PandaJoints& q_;
  std::vector<PandaFrame>& frames_;
  PandaStats& stats_;
  Rng& rng_;
  JointLimits limits_;
};

}  // namespace panda
}  // namespace nerp::plan

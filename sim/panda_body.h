#pragma once
// The Panda's collision geometry: capsules along its links (after Franka's own self-collision
// model: one or two per link, radius 0.04-0.06 m) and two finger boxes whose gap follows the
// gripper opening; and the arm's signed distance to the table top and to a World's objects.
// Built for MPPI's inner loop: fixed-size geometry, bounds culling before any GJK.
#include <Eigen/Geometry>

#include <array>
#include <limits>
#include <vector>

#include "sim/panda_kinematics.h"
#include "sim/table.h"
#include "sim/world.h"

namespace nerp::sim {

inline constexpr int kPandaCapsuleCount = 12;
inline constexpr int kPandaSolidCount = kPandaCapsuleCount + 2;  // capsules, then the fingers

// Finger box size (metres): across the closing direction, along it, along the approach axis.
// The fingertips reach the TCP.
inline const Eigen::Vector3d kPandaFingerSize{0.02, 0.02, 0.05};

struct PandaCapsule {
  Eigen::Vector3d a, b;  // segment ends, table frame
  double radius = 0;
  int link = 0;  // 0 base, 1-7 the links, kPandaHandLink (8) the hand
};

struct PandaBox {
  Eigen::Isometry3d pose;  // box frame -> table frame, centred
  Eigen::Vector3d half;    // half extents
};

struct PandaGeometry {
  std::array<PandaCapsule, kPandaCapsuleCount> capsules;
  std::array<PandaBox, 2> fingers;  // -y side of the hand, +y side
  // World-frame bounds of each solid (index as PandaDistance::solid) and of all of them.
  std::array<Eigen::AlignedBox3d, kPandaSolidCount> solid_bounds;
  Eigen::AlignedBox3d bounds;
};

struct PandaDistance {
  // Signed: > 0 the gap, < 0 minus the penetration depth. When nothing is within max_distance,
  // a lower bound above max_distance (infinity when there was nothing to test).
  double distance = std::numeric_limits<double>::infinity();
  int object = -1;  // the nearest object's World id; 0 for the table; -1 when none within reach
  int solid = -1;   // index of the arm's nearest solid: capsules, then fingers (-y, +y)
};

struct PandaQuery {
  double max_distance = 0.1;  // metres: objects farther than this are culled, not measured
  int exclude_id = 0;         // a World id to ignore (the held object); 0 = none
  // Links 0-1 do not move relative to the base: leave them out where the base is mounted
  // touching the table (they would always read as contact).
  bool include_base = true;
};

class PandaBody {
 public:
  explicit PandaBody(const PandaKinematics& kinematics) : kin_(kinematics) {}

  const PandaKinematics& kinematics() const { return kin_; }

  // q: (7). opening: metres between the finger pads, in [0, kPandaMaxOpening] (throws
  // nerp::Error otherwise).
  PandaGeometry geometry(const PandaJoints& q, double opening) const;
  static PandaGeometry geometry(const PandaFrames& frames, double opening);

  // The arm against the table top box (x, y within half sizes, z in [-thickness, 0]).
  static PandaDistance table_distance(const PandaGeometry& g, const TableSpec& table,
                                      const PandaQuery& query = {});
  // The arm against every object of the world but query.exclude_id. per_object, when given, gets
  // one entry per object measured (ascending id, exclude_id left out), each with that object's
  // own nearest solid; asking for it turns off the culling by the best distance so far.
  static PandaDistance world_distance(const PandaGeometry& g, const World& world,
                                      const PandaQuery& query = {},
                                      std::vector<PandaDistance>* per_object = nullptr);
  // The smaller of the two (object 0 = the table).
  static PandaDistance scene_distance(const PandaGeometry& g, const World& world,
                                      const PandaQuery& query = {});

 private:
  PandaKinematics kin_;
};

}  // namespace nerp::sim

#pragma once
// A Bullet tabletop world: objects added, moved and removed by pose; exact pairwise distance and
// penetration (GJK/EPA on the convex parts); table-bounds checks; settling a dropped object.
//
// Not thread-safe (Debian's Bullet is built without BT_THREADSAFE): use one World per thread.
// Bullet types stay in world.cpp.
#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/config.h"
#include "sim/shape.h"
#include "sim/table.h"

namespace nerp::sim {

// Surfaces closer than this into each other do not count as colliding: it absorbs the GJK/EPA
// tolerance and Bullet's 0.1 mm collision margins.
inline constexpr double kContactTolerance = 2e-4;

struct SettleParams {
  double drop_height = 0.03;  // metres above the resting height the object is released from
  double max_time = 2.0;      // simulated seconds before giving up on coming to rest
  double time_step = 1.0 / 240;
};

// A physical grasp's settings (World::grip). The rigid alternative, moving the object with the
// hand, needs none.
struct GripParams {
  double force = 70;      // N, each finger's largest closing force (the Franka Hand's, continuous)
  double friction = 0.8;  // finger-object friction coefficient
  double mass = 0.2;      // kg, the held object's (as settle's)
  double close_seconds = 0.25;  // the fingers close this long before the hand moves
  // Seconds per physics step: at 1/240 s (settle's) objects squeezed between the fingers crept
  // out of them in every carry of a validation problem, at 1/1000 s in 2 of its 9 (before the
  // fingers' coupling and friction anchors; README, "The Panda executor, measured").
  double time_step = 1.0 / 1000;
  // Keys as the fields; an absent key keeps its value in `defaults`. The ranges are validate()'s.
  static GripParams from_config(const Config& section, const GripParams& defaults);
  // Throws nerp::Error naming prefix + the field out of its range.
  void validate(const std::string& prefix = "grip.") const;
};

// One object held physically (World::grip): two finger boxes that slide along the TCP's y axis,
// each pushed towards the other by a motor of at most GripParams::force, hold it by friction
// while the hand moves; the object is dynamic (gravity, the fingers, the table), every other
// object fixed where it stood when the grip began. The object can slip and fall out.
class Grip {
 public:
  ~Grip();
  Grip(const Grip&) = delete;
  Grip& operator=(const Grip&) = delete;
  // Moves the TCP (table frame; z along the approach, y the fingers' axis) from its last pose to
  // `tcp` in `seconds` (the pose interpolated at every time step) and returns the object's pose.
  // The World is not changed: the caller sets the object's pose.
  Eigen::Isometry3d move(const Eigen::Isometry3d& tcp, double seconds);
  Eigen::Isometry3d object_pose() const;
  double gap() const;  // metres between the fingers' inner faces

 private:
  friend class World;
  struct Impl;
  explicit Grip(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class World {
 public:
  // Throws nerp::Error when the table is invalid.
  explicit World(const TableSpec& table);
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;

  const TableSpec& table() const;

  // Adds a copy of `shape` at `pose` (object frame -> table frame); returns its id (>= 1, never
  // reused within a World, so ids double as instance ids in the camera's mask; 0 is the table).
  int add(const Shape& shape, const Eigen::Isometry3d& pose);
  int add(const Shape& shape, const PlanarPose& pose) { return add(shape, pose.isometry()); }
  void set_pose(int id, const Eigen::Isometry3d& pose);
  void set_pose(int id, const PlanarPose& pose) { set_pose(id, pose.isometry()); }
  void remove(int id);

  bool contains(int id) const;
  std::vector<int> ids() const;  // ascending
  const Shape& shape(int id) const;
  const Eigen::Isometry3d& pose(int id) const;
  // World-frame axis-aligned bounds of an object: (min, max).
  std::pair<Eigen::Vector3d, Eigen::Vector3d> bounds(int id) const;

  // Signed distance between the surfaces of objects a and b: > 0 the gap, < 0 minus the
  // penetration depth. Exact up to GJK/EPA's tolerance (~1e-5 m). When the objects' bounds are
  // more than `max_distance` apart it returns a value > max_distance without running GJK.
  double distance(int a, int b, double max_distance = 0.05) const;
  // distance(a, b) < clearance - kContactTolerance.
  bool collides(int a, int b, double clearance = 0) const;
  // Ids of the other objects that collide with `id`, ascending.
  std::vector<int> colliding_with(int id, double clearance = 0) const;
  // Signed distance between object `id` and a probe solid given in the table frame (the Panda's
  // links and fingers): a capsule around the segment a-b, or a box (box frame -> table frame, half
  // extents). Same contract as distance(): exact up to GJK/EPA's tolerance, and a value
  // > max_distance without running GJK when the bounds are farther apart than that.
  double capsule_distance(int id, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                          double max_distance = 0.05) const;
  double box_distance(int id, const Eigen::Isometry3d& box_pose, const Eigen::Vector3d& half,
                      double max_distance = 0.05) const;
  // Whether the object's footprint lies inside the table top shrunk by `inset` on every side
  // and nothing of it is below the top surface (beyond kContactTolerance). Exact: uses the
  // support points of the convex parts.
  bool on_table(int id, double inset = 0) const;

  // Drops the object from drop_height above its current pose onto the table (other objects stay
  // fixed), simulates until it rests or max_time passes, then freezes it at the final pose.
  // Returns that pose; the object may have tipped over.
  Eigen::Isometry3d settle(int id, const SettleParams& params = {});

  // Begins a physical grasp of object `id`: two fingers (boxes of half extents finger_half,
  // their tips at the TCP, inner faces `opening` apart across the TCP's y axis) close on it for
  // params.close_seconds with the hand at `tcp`.
  //   requires: the World outlives the grip, and no object is added or removed meanwhile.
  // Throws nerp::Error for an unknown id or invalid params.
  std::unique_ptr<Grip> grip(int id, const Eigen::Isometry3d& tcp, double opening,
                             const Eigen::Vector3d& finger_half, const GripParams& params) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nerp::sim

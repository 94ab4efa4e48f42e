#include "sim/panda_body.h"

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCapsuleShape.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "sim/bullet_util.h"

namespace nerp::sim {
namespace {

// A capsule fixed in one chain frame: segment ends in that frame.
struct CapsuleSpec {
  PandaFrame frame;
  Eigen::Vector3d a, b;
  double radius;
  int link;
};

// Housings across the joint axes follow Franka's self-collision capsules; the bars between
// consecutive joint origins (filled from the frames below) make the chain covered end to end.
const std::array<CapsuleSpec, 6> kHousings = {{
    {PandaFrame::kBase, {-0.09, 0, 0.06}, {0, 0, 0.06}, 0.06, 0},  // base plate, behind J1
    {PandaFrame::kJ2, {0, 0, -0.06}, {0, 0, 0.06}, 0.06, 2},       // shoulder, along J2
    {PandaFrame::kJ4, {0, 0, -0.06}, {0, 0, 0.06}, 0.06, 4},       // elbow, along J4
    {PandaFrame::kJ6, {0, 0, -0.06}, {0, 0, 0.04}, 0.05, 6},       // wrist, along J6
    {PandaFrame::kJ7, {0, 0, -0.05}, {0, 0, 0.09}, 0.045, 7},      // J7 drive to the flange
    {PandaFrame::kHand, {0, -0.06, 0.035}, {0, 0.06, 0.035}, 0.04, kPandaHandLink},  // hand, across
                                                                                     // y
}};

Eigen::AlignedBox3d capsule_bounds(const PandaCapsule& c) {
  Eigen::AlignedBox3d box(c.a.cwiseMin(c.b), c.a.cwiseMax(c.b));
  box.min().array() -= c.radius;
  box.max().array() += c.radius;
  return box;
}

Eigen::AlignedBox3d box_bounds(const PandaBox& b) {
  const Eigen::Vector3d e = b.pose.linear().cwiseAbs() * b.half;
  return Eigen::AlignedBox3d(b.pose.translation() - e, b.pose.translation() + e);
}

// Gap between two boxes (0 when they overlap): a lower bound on the distance of what they hold.
double box_gap(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
  const Eigen::Vector3d g =
      (a.min() - b.max()).cwiseMax(b.min() - a.max()).cwiseMax(Eigen::Vector3d::Zero());
  return g.norm();
}

using bullet::bt;
using bullet::gjk_distance;

// Capsule along segment a-b as a Bullet shape pose (its local z along the segment, centred).
btTransform capsule_pose(const PandaCapsule& c) {
  const Eigen::Vector3d axis = c.b - c.a;
  const double length = axis.norm();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  if (length > 1e-12)
    pose.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis / length)
                        .toRotationMatrix();
  pose.translation() = (c.a + c.b) / 2;
  return bt(pose);
}

bool is_base(const PandaGeometry& g, int solid) {
  return solid < kPandaCapsuleCount && g.capsules[solid].link <= 1;
}

// Keeps the nearer of two results.
void keep_nearest(PandaDistance& best, double d, int object, int solid) {
  if (d < best.distance) best = {d, object, solid};
}

}  // namespace

PandaGeometry PandaBody::geometry(const PandaJoints& q, double opening) const {
  return geometry(kin_.forward(q), opening);
}

PandaGeometry PandaBody::geometry(const PandaFrames& f, double opening) {
  NERP_CHECK(opening >= 0 && opening <= kPandaMaxOpening,
             "PandaBody: gripper opening must be in [0, 0.08] m, got " + std::to_string(opening));
  PandaGeometry g;
  int n = 0;
  for (const CapsuleSpec& s : kHousings) {
    const Eigen::Isometry3d& t = f[s.frame];
    g.capsules[n++] = {t * s.a, t * s.b, s.radius, s.link};
  }
  // Bars between consecutive points of the chain. The forearm runs along J5's axis from the
  // point 0.0825 m beside the elbow (J4's frame at x = -0.0825) to the wrist centre.
  const Eigen::Vector3d base_top = f[PandaFrame::kBase] * Eigen::Vector3d(0, 0, 0.06);
  const Eigen::Vector3d shoulder = f[PandaFrame::kJ2].translation();
  const Eigen::Vector3d j3 = f[PandaFrame::kJ3].translation();
  const Eigen::Vector3d elbow = f[PandaFrame::kJ4].translation();
  const Eigen::Vector3d forearm_root = f[PandaFrame::kJ4] * Eigen::Vector3d(-0.0825, 0, 0);
  const Eigen::Vector3d wrist = f[PandaFrame::kJ5].translation();
  const Eigen::Vector3d j7 = f[PandaFrame::kJ7].translation();
  g.capsules[n++] = {base_top, shoulder, 0.06, 1};    // column, J1
  g.capsules[n++] = {shoulder, j3, 0.06, 3};          // upper arm
  g.capsules[n++] = {j3, elbow, 0.055, 3};            // elbow offset
  g.capsules[n++] = {elbow, forearm_root, 0.055, 4};  // elbow to the forearm axis
  g.capsules[n++] = {forearm_root, wrist, 0.055, 5};  // forearm
  g.capsules[n++] = {wrist, j7, 0.05, 6};             // wrist offset to J7
  // Fingers slide along the hand's y; their inner faces are `opening` apart and their tips
  // reach the TCP.
  const Eigen::Isometry3d& hand = f[PandaFrame::kHand];
  const Eigen::Vector3d half = kPandaFingerSize / 2;
  for (int side = 0; side < 2; ++side) {
    const double y = (side == 0 ? -1 : 1) * (opening / 2 + half.y());
    PandaBox& box = g.fingers[side];
    box.pose = hand;
    box.pose.translation() = hand * Eigen::Vector3d(0, y, kPandaTcpOffset - half.z());
    box.half = half;
  }
  g.bounds.setEmpty();
  for (int i = 0; i < kPandaCapsuleCount; ++i) g.solid_bounds[i] = capsule_bounds(g.capsules[i]);
  for (int i = 0; i < 2; ++i) g.solid_bounds[kPandaCapsuleCount + i] = box_bounds(g.fingers[i]);
  for (const Eigen::AlignedBox3d& b : g.solid_bounds) g.bounds.extend(b);
  return g;
}

PandaDistance PandaBody::table_distance(const PandaGeometry& g, const TableSpec& t,
                                        const PandaQuery& query) {
  const Eigen::AlignedBox3d top(Eigen::Vector3d(-t.half_x(), -t.half_y(), -t.thickness),
                                Eigen::Vector3d(t.half_x(), t.half_y(), 0));
  const auto over_top = [&](const Eigen::Vector3d& p) {
    return std::abs(p.x()) <= t.half_x() && std::abs(p.y()) <= t.half_y() && p.z() >= 0;
  };
  btBoxShape table(
      btVector3(btScalar(t.half_x()), btScalar(t.half_y()), btScalar(t.thickness / 2)));
  table.setMargin(
      bullet::kMargin);  // Bullet's default 4 cm margin exceeds a thin top's half height
  const btTransform table_pose(btQuaternion::getIdentity(),
                               btVector3(0, 0, btScalar(-t.thickness / 2)));
  PandaDistance best;
  for (int s = 0; s < kPandaSolidCount; ++s) {
    if (!query.include_base && is_base(g, s)) continue;
    const double gap = box_gap(g.solid_bounds[s], top);
    if (gap > query.max_distance) {
      keep_nearest(best, gap, -1, -1);
      continue;
    }
    double d;
    if (s < kPandaCapsuleCount) {
      const PandaCapsule& c = g.capsules[s];
      // Exact shortcut: over the top surface the nearest table point is straight below, so the
      // distance is the lowest end's height less the radius (also when it dips in: pushing out
      // sideways would cost more than the radius).
      if (over_top(c.a) && over_top(c.b)) {
        d = std::min(c.a.z(), c.b.z()) - c.radius;
      } else {
        const btCapsuleShapeZ capsule(btScalar(c.radius), btScalar((c.b - c.a).norm()));
        d = gjk_distance(capsule, capsule_pose(c), table, table_pose);
      }
    } else {
      const PandaBox& b = g.fingers[s - kPandaCapsuleCount];
      // The same shortcut with the box's corners (its lowest corner is its nearest point).
      bool above = true;
      double lowest = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3d c(k & 1 ? b.half.x() : -b.half.x(), k & 2 ? b.half.y() : -b.half.y(),
                                k & 4 ? b.half.z() : -b.half.z());
        const Eigen::Vector3d p = b.pose * c;
        above = above && over_top(p);
        lowest = std::min(lowest, p.z());
      }
      if (above) {
        d = lowest;
      } else {
        btBoxShape box(bt(b.half));
        box.setMargin(bullet::kMargin);
        d = gjk_distance(box, bt(b.pose), table, table_pose);
      }
    }
    keep_nearest(best, d, d <= query.max_distance ? 0 : -1, d <= query.max_distance ? s : -1);
  }
  return best;
}

PandaDistance PandaBody::world_distance(const PandaGeometry& g, const World& world,
                                        const PandaQuery& query,
                                        std::vector<PandaDistance>* per_object) {
  PandaDistance best;
  if (per_object) per_object->clear();
  for (const int id : world.ids()) {
    if (id == query.exclude_id) continue;
    const auto [lo, hi] = world.bounds(id);
    const Eigen::AlignedBox3d object(lo, hi);
    // Cull first by the whole arm's bounds, then by each solid's: a gap beyond max_distance or
    // beyond the best distance so far cannot give the answer.
    PandaDistance mine;
    const auto cut = [&](double gap) {
      const double best_so_far = per_object ? mine.distance : best.distance;
      return gap > query.max_distance || (gap > 0 && gap > best_so_far);
    };
    const double far = box_gap(g.bounds, object);
    if (cut(far)) {
      keep_nearest(mine, far, -1, -1);
    } else {
      for (int s = 0; s < kPandaSolidCount; ++s) {
        if (!query.include_base && is_base(g, s)) continue;
        const double gap = box_gap(g.solid_bounds[s], object);
        if (cut(gap)) {
          keep_nearest(mine, gap, -1, -1);
          continue;
        }
        double d;
        if (s < kPandaCapsuleCount) {
          const PandaCapsule& c = g.capsules[s];
          d = world.capsule_distance(id, c.a, c.b, c.radius, query.max_distance);
        } else {
          const PandaBox& b = g.fingers[s - kPandaCapsuleCount];
          d = world.box_distance(id, b.pose, b.half, query.max_distance);
        }
        const bool near = d <= query.max_distance;
        keep_nearest(mine, d, near ? id : -1, near ? s : -1);
      }
    }
    if (per_object) per_object->push_back(mine);
    keep_nearest(best, mine.distance, mine.object, mine.solid);
  }
  return best;
}

PandaDistance PandaBody::scene_distance(const PandaGeometry& g, const World& world,
                                        const PandaQuery& query) {
  const PandaDistance table = table_distance(g, world.table(), query);
  const PandaDistance objects = world_distance(g, world, query);
  return objects.distance < table.distance ? objects : table;
}

}  // namespace nerp::sim

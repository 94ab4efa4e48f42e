#include "sim/world.h"

#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <string>

#include "core/error.h"
#include "core/field_check.h"
#include "sim/bullet_util.h"

namespace nerp::sim {
namespace {

using bullet::bt;
using bullet::eig;
using bullet::kMargin;

// An exact ellipsoid for GJK/EPA by its support function, S^2 d / |S d| (S = diag(semi-axes)).
// Bullet has none, and a fine hull of one made support queries (a linear scan of its points)
// the cost of every collision test.
class EllipsoidShape : public btConvexInternalShape {
 public:
  // The core shrinks by the margin so that core + margin stays within ~margin of the ellipsoid.
  EllipsoidShape(const btVector3& semi, btScalar margin) : semi_(semi) {
    m_shapeType = CUSTOM_CONVEX_SHAPE_TYPE;
    setMargin(margin);
    core_ = semi_ - btVector3(margin, margin, margin);
  }
  btVector3 localGetSupportingVertexWithoutMargin(const btVector3& d) const override {
    const btVector3 sd = core_ * d;
    const btScalar n = sd.length();
    if (n < SIMD_EPSILON) return btVector3(core_.x(), 0, 0);
    return core_ * sd / n;
  }
  void batchedUnitVectorGetSupportingVertexWithoutMargin(const btVector3* dirs, btVector3* out,
                                                         int count) const override {
    for (int i = 0; i < count; ++i) out[i] = localGetSupportingVertexWithoutMargin(dirs[i]);
  }
  void getAabb(const btTransform& t, btVector3& lo, btVector3& hi) const override {
    // Half extent along world axis i: |row i of (R S)|.
    const btMatrix3x3& r = t.getBasis();
    btVector3 e;
    for (int i = 0; i < 3; ++i) e[i] = (r[i] * semi_).length();
    lo = t.getOrigin() - e;
    hi = t.getOrigin() + e;
  }
  void calculateLocalInertia(btScalar mass, btVector3& inertia) const override {
    const btVector3 s2 = semi_ * semi_;
    inertia = btVector3(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y()) * (mass / 5);
  }
  const char* getName() const override { return "nerp::EllipsoidShape"; }

 private:
  btVector3 semi_, core_;
};

// The convex hull of a union of convex parts, by its support function (the best of the parts'
// supports). One GJK against it tells that two objects are clear of each other, which saves the
// hundreds of part-pair tests that two bowls near each other would otherwise need.
class UnionHullShape : public btConvexInternalShape {
 public:
  UnionHullShape() {
    m_shapeType = CUSTOM_CONVEX_SHAPE_TYPE;
    setMargin(0);  // the parts' supports already include their margins
  }
  void add(const btConvexShape* part, const btTransform& local) { parts_.push_back({part, local}); }
  btVector3 localGetSupportingVertexWithoutMargin(const btVector3& d) const override {
    btVector3 best(0, 0, 0);
    btScalar best_dot = -BT_LARGE_FLOAT;
    for (const auto& [part, local] : parts_) {
      const btVector3 p = local(part->localGetSupportingVertex(local.getBasis().transpose() * d));
      const btScalar dot = p.dot(d);
      if (dot > best_dot) {
        best_dot = dot;
        best = p;
      }
    }
    return best;
  }
  void batchedUnitVectorGetSupportingVertexWithoutMargin(const btVector3* dirs, btVector3* out,
                                                         int count) const override {
    for (int i = 0; i < count; ++i) out[i] = localGetSupportingVertexWithoutMargin(dirs[i]);
  }
  void getAabb(const btTransform& t, btVector3& lo, btVector3& hi) const override {
    lo = btVector3(BT_LARGE_FLOAT, BT_LARGE_FLOAT, BT_LARGE_FLOAT);
    hi = -lo;
    for (const auto& [part, local] : parts_) {
      btVector3 a, b;
      part->getAabb(t * local, a, b);
      lo.setMin(a);
      hi.setMax(b);
    }
  }
  void calculateLocalInertia(btScalar, btVector3& inertia) const override { inertia.setZero(); }
  const char* getName() const override { return "nerp::UnionHullShape"; }

 private:
  std::vector<std::pair<const btConvexShape*, btTransform>> parts_;
};

std::unique_ptr<btConvexShape> make_bullet_shape(const ConvexPart& part) {
  std::unique_ptr<btConvexShape> s;
  const Eigen::Vector3d& d = part.dims;
  switch (part.kind) {
    case PartKind::kBox:
      s = std::make_unique<btBoxShape>(bt(d));
      break;
    case PartKind::kSphere:
      return std::make_unique<btSphereShape>(btScalar(d.x()));  // its margin is its radius
    case PartKind::kCylinder:
      s = std::make_unique<btCylinderShapeZ>(bt(d));
      break;
    case PartKind::kCone:
      s = std::make_unique<btConeShapeZ>(btScalar(d.x()), btScalar(d.z()));
      break;
    case PartKind::kEllipsoid:
      return std::make_unique<EllipsoidShape>(bt(d), kMargin);
    case PartKind::kHull: {
      auto h = std::make_unique<btConvexHullShape>();
      for (Eigen::Index i = 0; i < part.points.rows(); ++i)
        h->addPoint(bt(Eigen::Vector3d(part.points.row(i).transpose())), false);
      h->recalcLocalAabb();
      s = std::move(h);
      break;
    }
  }
  s->setMargin(kMargin);
  return s;
}

struct Object {
  Shape shape;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::vector<std::unique_ptr<btConvexShape>> parts;  // one per shape.parts entry
  std::unique_ptr<UnionHullShape> hull;               // convex hull of all parts
  std::vector<btTransform> part_world;                // part frame -> table frame
  std::vector<std::pair<btVector3, btVector3>> part_aabb;
  btVector3 lo, hi;  // object AABB

  void update() {  // after every move: Bullet's cached AABBs are not refreshed by itself
    part_world.resize(parts.size());
    part_aabb.resize(parts.size());
    lo = btVector3(BT_LARGE_FLOAT, BT_LARGE_FLOAT, BT_LARGE_FLOAT);
    hi = -lo;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      part_world[i] = bt(pose * shape.parts[i].pose);
      parts[i]->getAabb(part_world[i], part_aabb[i].first, part_aabb[i].second);
      lo.setMin(part_aabb[i].first);
      hi.setMax(part_aabb[i].second);
    }
  }
};

// Gap between the AABBs (0 when they overlap): a lower bound on the surface distance.
double aabb_gap(const btVector3& alo, const btVector3& ahi, const btVector3& blo,
                const btVector3& bhi) {
  double g2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double g = std::max({0.0, double(alo[k] - bhi[k]), double(blo[k] - ahi[k])});
    g2 += g * g;
  }
  return std::sqrt(g2);
}

}  // namespace

struct World::Impl {
  TableSpec table;
  int next_id = 1;
  std::map<int, Object> objects;

  Object& get(int id) {
    auto it = objects.find(id);
    NERP_CHECK(it != objects.end(), "World: no object with id " + std::to_string(id));
    return it->second;
  }
  const Object& get(int id) const { return const_cast<Impl*>(this)->get(id); }
};

World::World(const TableSpec& table) : impl_(std::make_unique<Impl>()) {
  table.validate();
  impl_->table = table;
}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

const TableSpec& World::table() const {
  return impl_->table;
}

int World::add(const Shape& shape, const Eigen::Isometry3d& pose) {
  NERP_CHECK(!shape.parts.empty(), "World::add: shape has no collision parts");
  const int id = impl_->next_id++;
  Object& o = impl_->objects[id];
  o.shape = shape;
  o.pose = pose;
  o.hull = std::make_unique<UnionHullShape>();
  for (const ConvexPart& p : shape.parts) {
    o.parts.push_back(make_bullet_shape(p));
    o.hull->add(o.parts.back().get(), bt(p.pose));
  }
  o.update();
  return id;
}

void World::set_pose(int id, const Eigen::Isometry3d& pose) {
  Object& o = impl_->get(id);
  o.pose = pose;
  o.update();
}

void World::remove(int id) {
  impl_->get(id);
  impl_->objects.erase(id);
}

bool World::contains(int id) const {
  return impl_->objects.count(id) > 0;
}

std::vector<int> World::ids() const {
  std::vector<int> v;
  for (const auto& [id, o] : impl_->objects) v.push_back(id);
  return v;
}

const Shape& World::shape(int id) const {
  return impl_->get(id).shape;
}
const Eigen::Isometry3d& World::pose(int id) const {
  return impl_->get(id).pose;
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> World::bounds(int id) const {
  const Object& o = impl_->get(id);
  return {eig(o.lo), eig(o.hi)};
}

namespace {

// Minimum signed distance over the part pairs of two objects. Shortcuts, all exact for what the
// callers ask: when the objects' hulls are farther apart than `enough`, that lower bound is
// returned; part pairs whose bounds are farther apart than max_distance are skipped; and it
// returns as soon as a pair is closer than stop_below (a collision needs only one such pair).
double min_part_distance(const Object& oa, const Object& ob, double max_distance, double stop_below,
                         double enough) {
  const double far = aabb_gap(oa.lo, oa.hi, ob.lo, ob.hi);
  if (far > max_distance) return far;
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  const btTransform ta = bt(oa.pose), tb = bt(ob.pose);
  if (oa.parts.size() > 1 || ob.parts.size() > 1) {
    const double hull = bullet::gjk_distance(*oa.hull, ta, *ob.hull, tb, simplex, epa);
    if (hull > enough) return hull;
  }
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < oa.parts.size(); ++i) {
    for (std::size_t j = 0; j < ob.parts.size(); ++j) {
      const auto& [alo, ahi] = oa.part_aabb[i];
      const auto& [blo, bhi] = ob.part_aabb[j];
      // A part pair whose bounds are apart by more than the best distance so far cannot lower
      // the minimum; overlapping bounds (gap 0) can always hold a deeper penetration.
      const double gap = aabb_gap(alo, ahi, blo, bhi);
      if (gap > max_distance || (gap > 0 && gap > best)) continue;
      best = std::min(best, bullet::gjk_distance(*oa.parts[i], oa.part_world[i], *ob.parts[j],
                                                 ob.part_world[j], simplex, epa));
      if (best < stop_below) return best;
    }
  }
  // Every part pair was culled: the bounds gap is a lower bound, and larger than max_distance
  // or than a pair we did compute.
  return std::isfinite(best) ? best : std::max(far, max_distance + 1e-9);
}

// Minimum signed distance from an object's parts to one probe shape at `tp`, with the same
// shortcuts as min_part_distance: the bounds gap, then the object's hull, then per-part bounds.
double min_probe_distance(const Object& o, const btConvexShape& probe, const btTransform& tp,
                          double max_distance) {
  btVector3 plo, phi;
  probe.getAabb(tp, plo, phi);
  const double far = aabb_gap(o.lo, o.hi, plo, phi);
  if (far > max_distance) return far;
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  if (o.parts.size() > 1) {
    const double hull = bullet::gjk_distance(*o.hull, bt(o.pose), probe, tp, simplex, epa);
    if (hull > max_distance) return hull;
  }
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < o.parts.size(); ++i) {
    const double gap = aabb_gap(o.part_aabb[i].first, o.part_aabb[i].second, plo, phi);
    if (gap > max_distance || (gap > 0 && gap > best)) continue;
    best =
        std::min(best, bullet::gjk_distance(*o.parts[i], o.part_world[i], probe, tp, simplex, epa));
  }
  return std::isfinite(best) ? best : std::max(far, max_distance + 1e-9);
}

}  // namespace

double World::distance(int a, int b, double max_distance) const {
  NERP_CHECK(a != b, "World::distance: a and b are the same object (id " + std::to_string(a) + ")");
  return min_part_distance(impl_->get(a), impl_->get(b), max_distance,
                           -std::numeric_limits<double>::infinity(), max_distance);
}

bool World::collides(int a, int b, double clearance) const {
  NERP_CHECK(a != b, "World::collides: a and b are the same object (id " + std::to_string(a) + ")");
  const double threshold = clearance - kContactTolerance;
  return min_part_distance(impl_->get(a), impl_->get(b), std::max(clearance, 0.0) + 1e-3, threshold,
                           threshold) < threshold;
}

std::vector<int> World::colliding_with(int id, double clearance) const {
  impl_->get(id);
  std::vector<int> out;
  for (const auto& [other, o] : impl_->objects)
    if (other != id && collides(id, other, clearance)) out.push_back(other);
  return out;
}

double World::capsule_distance(int id, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               double radius, double max_distance) const {
  NERP_CHECK(radius > 0,
             "World::capsule_distance: expected radius > 0, got " + std::to_string(radius));
  const Object& o = impl_->get(id);
  const Eigen::Vector3d axis = b - a;
  const double length = axis.norm();
  // Bullet's capsule lies along its local z, centred; its margin is its radius.
  const btCapsuleShapeZ capsule(static_cast<btScalar>(radius), static_cast<btScalar>(length));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  if (length > 1e-12)
    pose.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis / length)
                        .toRotationMatrix();
  pose.translation() = (a + b) / 2;
  return min_probe_distance(o, capsule, bt(pose), max_distance);
}

double World::box_distance(int id, const Eigen::Isometry3d& box_pose, const Eigen::Vector3d& half,
                           double max_distance) const {
  NERP_CHECK((half.array() > 0).all(), "World::box_distance: expected positive half extents");
  const Object& o = impl_->get(id);
  btBoxShape box(bt(half));
  box.setMargin(kMargin);
  return min_probe_distance(o, box, bt(box_pose), max_distance);
}

bool World::on_table(int id, double inset) const {
  const Object& o = impl_->get(id);
  const TableSpec& t = impl_->table;
  const double hx = t.half_x() - inset, hy = t.half_y() - inset;
  const btVector3 dirs[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, -1}};
  for (std::size_t i = 0; i < o.parts.size(); ++i) {
    const btTransform& w = o.part_world[i];
    for (const btVector3& d : dirs) {
      // Support point of the part in world direction d (with its margin).
      const btVector3 p = w(o.parts[i]->localGetSupportingVertex(w.getBasis().transpose() * d));
      if (std::abs(p.x()) > hx + kContactTolerance || std::abs(p.y()) > hy + kContactTolerance ||
          p.z() < -kContactTolerance)
        return false;
    }
  }
  return true;
}

namespace {

// A Bullet dynamics world of a World's table and objects, every object fixed but `moving`,
// which is dynamic (mass kg, its parts shifted so that the body's origin is an approximate
// centre of mass: bound-volume weighted part centres; Bullet takes the origin as that). The
// compounds borrow the World's part shapes. Used for a settle and for a physical grip.
class DynamicScene {
 public:
  static constexpr btScalar kFriction = 0.8f;  // every body's, the moving object's included

  DynamicScene(const TableSpec& t, std::map<int, Object>& objects, int moving, double mass)
      : dispatcher_(&config_), dyn_(&dispatcher_, &broadphase_, &solver_, &config_) {
    dyn_.setGravity(btVector3(0, 0, -9.81));
    table_shape_ = std::make_unique<btBoxShape>(
        btVector3(btScalar(t.half_x()), btScalar(t.half_y()), btScalar(t.thickness / 2)));
    table_shape_->setMargin(kMargin);
    add_static(table_shape_.get(), btTransform(btQuaternion::getIdentity(),
                                               btVector3(0, 0, btScalar(-t.thickness / 2))));
    for (auto& [other, ob] : objects) {
      if (other == moving) continue;
      auto c = std::make_unique<btCompoundShape>();
      for (std::size_t i = 0; i < ob.parts.size(); ++i)
        c->addChildShape(bt(ob.shape.parts[i].pose), ob.parts[i].get());
      add_static(c.get(), bt(ob.pose));
      shapes_.push_back(std::move(c));
    }
    const Object& o = objects.at(moving);
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    double total = 0;
    for (const ConvexPart& p : o.shape.parts) {
      const auto [lo, hi] = p.local_bounds();
      const double v = (hi - lo).prod();
      com += v * (p.pose * ((lo + hi) / 2));
      total += v;
    }
    shift_ = Eigen::Translation3d(com / total);
    for (std::size_t i = 0; i < o.parts.size(); ++i)
      moving_shape_.addChildShape(bt(shift_.inverse() * o.shape.parts[i].pose), o.parts[i].get());
    btVector3 inertia;
    moving_shape_.calculateLocalInertia(btScalar(mass), inertia);
    body_ = std::make_unique<btRigidBody>(btScalar(mass), nullptr, &moving_shape_, inertia);
    body_->setWorldTransform(bt(o.pose * shift_));
    body_->setFriction(kFriction);
    body_->setRollingFriction(0.01f);
    body_->setDamping(0.05f, 0.2f);
    dyn_.addRigidBody(body_.get());
  }
  ~DynamicScene() {
    for (int i = dyn_.getNumConstraints() - 1; i >= 0; --i)
      dyn_.removeConstraint(dyn_.getConstraint(i));
    for (int i = dyn_.getNumCollisionObjects() - 1; i >= 0; --i)
      dyn_.removeCollisionObject(dyn_.getCollisionObjectArray()[i]);
  }
  DynamicScene(const DynamicScene&) = delete;
  DynamicScene& operator=(const DynamicScene&) = delete;

  btDiscreteDynamicsWorld& dynamics() { return dyn_; }
  btRigidBody& body() { return *body_; }
  // The moving object's pose (its World frame, not the centre of mass's).
  Eigen::Isometry3d pose() const { return eig(body_->getWorldTransform()) * shift_.inverse(); }
  void set_pose(const Eigen::Isometry3d& pose) { body_->setWorldTransform(bt(pose * shift_)); }
  void step(double dt) { dyn_.stepSimulation(btScalar(dt), 1, btScalar(dt)); }
  bool at_rest() const {
    return body_->getLinearVelocity().length() < 2e-3f &&
           body_->getAngularVelocity().length() < 2e-2f;
  }

 private:
  void add_static(btCollisionShape* shape, const btTransform& pose) {
    auto body = std::make_unique<btRigidBody>(0, nullptr, shape);
    body->setWorldTransform(pose);
    body->setFriction(kFriction);
    dyn_.addRigidBody(body.get());
    statics_.push_back(std::move(body));
  }

  btDefaultCollisionConfiguration config_;
  btCollisionDispatcher dispatcher_;
  btDbvtBroadphase broadphase_;
  btSequentialImpulseConstraintSolver solver_;
  btDiscreteDynamicsWorld dyn_;
  std::unique_ptr<btBoxShape> table_shape_;
  std::vector<std::unique_ptr<btCompoundShape>> shapes_;
  std::vector<std::unique_ptr<btRigidBody>> statics_;
  btCompoundShape moving_shape_;
  Eigen::Isometry3d shift_ = Eigen::Isometry3d::Identity();
  std::unique_ptr<btRigidBody> body_;
};

}  // namespace

GripParams GripParams::from_config(const Config& s, const GripParams& defaults) {
  GripParams p = defaults;
  p.force = s.get_double("force", p.force);
  p.friction = s.get_double("friction", p.friction);
  p.mass = s.get_double("mass", p.mass);
  p.close_seconds = s.get_double("close_seconds", p.close_seconds);
  p.time_step = s.get_double("time_step", p.time_step);
  p.validate(s.file() + ": " + (s.path().empty() ? "" : s.path() + "."));
  return p;
}

void GripParams::validate(const std::string& prefix) const {
  require_in_range(prefix, "force", force, 0.0, 1e4);
  require_in_range(prefix, "friction", friction, 0.0, 10.0);
  require_in_range(prefix, "mass", mass, 1e-3, 100.0);
  require_in_range(prefix, "close_seconds", close_seconds, 0.0, 10.0);
  require_in_range(prefix, "time_step", time_step, 1e-4, 0.1);
}

// The grip's bodies are declared before the scene so that they outlive it: the scene's
// destructor takes them out of its dynamics world.
struct Grip::Impl {
  GripParams p;
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  btSphereShape palm_shape{btScalar(1e-3)};
  btBoxShape finger_shape;
  btVector3 finger_inertia{0, 0, 0};
  std::unique_ptr<btRigidBody> palm;
  std::array<std::unique_ptr<btRigidBody>, 2> fingers;
  std::array<std::unique_ptr<btSliderConstraint>, 2> sliders;
  std::unique_ptr<DynamicScene> scene;
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();

  Impl(const TableSpec& table, std::map<int, Object>& objects, int id, const Eigen::Isometry3d& at,
       double opening, const Eigen::Vector3d& finger_half, const GripParams& params)
      : p(params), half(finger_half), finger_shape(bt(finger_half)), tcp(at) {
    scene = std::make_unique<DynamicScene>(table, objects, id, p.mass);
    btDiscreteDynamicsWorld& dyn = scene->dynamics();
    dyn.getSolverInfo().m_numIterations = 50;  // a squeezed object between two motors is stiff
    scene->body().setActivationState(DISABLE_DEACTIVATION);
    scene->body().setSpinningFriction(1);
    anchor_friction(scene->body());
    // The palm: a kinematic body without contacts that carries the sliders.
    palm = std::make_unique<btRigidBody>(0, nullptr, &palm_shape);
    palm->setCollisionFlags(palm->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT |
                            btCollisionObject::CF_NO_CONTACT_RESPONSE);
    palm->setActivationState(DISABLE_DEACTIVATION);
    // Set as the interpolation pose too: a kinematic body's velocity is the step's change of it.
    palm->setWorldTransform(bt(tcp));
    palm->setInterpolationWorldTransform(bt(tcp));
    dyn.addRigidBody(palm.get());
    finger_shape.setMargin(kMargin);
    finger_shape.calculateLocalInertia(kFingerMass, finger_inertia);
    for (int side = 0; side < 2; ++side) add_finger(side, opening);
    const int steps = static_cast<int>(std::ceil(p.close_seconds / p.time_step));
    for (int i = 0; i < steps; ++i) step(p.time_step);
  }

  // Bullet's friction anchors keep a contact point while its friction stays inside the cone,
  // and its solver then corrects the point's drift too: without them static friction holds
  // only to the solver's residual each step, and a squeezed object crept 1-2 mm/s out of a
  // hand at rest (docs/design.md §9).
  static void anchor_friction(btRigidBody& body) {
    body.setCollisionFlags(body.getCollisionFlags() | btCollisionObject::CF_HAS_FRICTION_ANCHOR);
  }

  // One physics step. The Franka Hand's fingers are coupled (one drive, a mechanism that keeps
  // them symmetric about the TCP); two independent force-limited motors pushing against each
  // other leave the pair and the object free to drift along the closing axis (9 mm in 5 s at
  // rest). The coupling is modelled as a stiff spring-damper on the fingers' mean offset that
  // shifts force between the two motors; their sum stays 2 x force while neither saturates.
  void step(double dt) {
    const btTransform to_palm = palm->getWorldTransform().inverse();
    const double mean = ((to_palm * fingers[0]->getWorldTransform().getOrigin()).y() +
                         (to_palm * fingers[1]->getWorldTransform().getOrigin()).y()) /
                        2;
    const double rate = stepped && dt > 0 ? (mean - last_mean) / dt : 0.0;
    stepped = true;
    last_mean = mean;
    const double shift = kCouplingStiffness * mean + kCouplingDamping * rate;
    sliders[0]->setMaxLinMotorForce(btScalar(std::clamp(p.force - shift, 0.0, 2 * p.force)));
    sliders[1]->setMaxLinMotorForce(btScalar(std::clamp(p.force + shift, 0.0, 2 * p.force)));
    scene->step(dt);
  }

  // Finger `side` (0: on the TCP's -y) slides along the TCP's y (a slider's axis is its frames'
  // x: turn z by 90 deg; its position is the finger centre's y, half a finger above the tip),
  // and its motor closes it with at most `force`.
  void add_finger(int side, double opening) {
    const Eigen::Isometry3d axis_y{
        Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ())};
    const double sign = side == 0 ? -1 : 1;
    const double y = sign * (opening / 2 + half.y());
    const Eigen::Isometry3d in_tcp{Eigen::Translation3d(0, y, -half.z())};
    btRigidBody::btRigidBodyConstructionInfo info(kFingerMass, nullptr, &finger_shape,
                                                  finger_inertia);
    info.m_friction = btScalar(p.friction / DynamicScene::kFriction);  // Bullet multiplies them
    // A pad's torsional friction about the contact normal (the closing axis), about friction
    // x force x 2/3 of the pad's half width: without it two point contacts leave the object
    // free to swing about the line between them. Bullet applies it only where the rolling
    // friction is not zero, and multiplies the two bodies' values (the object's is 1).
    info.m_spinningFriction = btScalar(p.friction * 2.0 / 3.0 * half.x());
    info.m_rollingFriction = btScalar(1e-3);
    fingers[side] = std::make_unique<btRigidBody>(info);
    btRigidBody& f = *fingers[side];
    f.setFlags(f.getFlags() | BT_DISABLE_WORLD_GRAVITY);
    anchor_friction(f);
    f.setActivationState(DISABLE_DEACTIVATION);
    f.setWorldTransform(bt(tcp * in_tcp));
    f.setInterpolationWorldTransform(bt(tcp * in_tcp));
    scene->dynamics().addRigidBody(&f);
    sliders[side] = std::make_unique<btSliderConstraint>(
        *palm, f, bt(Eigen::Translation3d(0, 0, -half.z()) * axis_y), bt(axis_y), true);
    btSliderConstraint& s = *sliders[side];
    s.setLowerLinLimit(btScalar(std::min(y, sign * half.y())));
    s.setUpperLinLimit(btScalar(std::max(y, sign * half.y())));
    s.setLowerAngLimit(0);
    s.setUpperAngLimit(0);
    s.setPoweredLinMotor(true);
    s.setTargetLinMotorVelocity(btScalar(-sign * kCloseSpeed));
    s.setMaxLinMotorForce(btScalar(p.force));
    scene->dynamics().addConstraint(&s, true);
  }

  // The slider offset of finger `side` along the TCP's y.
  double finger_y(int side) const {
    return (bt(tcp).inverse() * fingers[side]->getWorldTransform().getOrigin()).y();
  }

  static constexpr btScalar kFingerMass = 0.05f;  // kg
  static constexpr double kCloseSpeed = 0.1;      // m/s, each finger's motor
  // The coupling: 1 mm off centre shifts 10 N; critically damped for the ~0.3 kg of two
  // fingers and an object (2 sqrt(k m) = 110 N s/m), and stable at 1 ms steps (k dt^2 / m =
  // 0.03).
  static constexpr double kCouplingStiffness = 1e4;  // N/m
  static constexpr double kCouplingDamping = 100;    // N s/m
  bool stepped = false;
  double last_mean = 0;
  // The hand's velocity at the end of the last move (table frame) and its angular velocity
  // (the TCP's frame): the next move starts from them.
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d spin = Eigen::Vector3d::Zero();
};

Grip::Grip(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Grip::~Grip() = default;

namespace {

Eigen::Matrix3d rotation_from_vector(const Eigen::Vector3d& r) {
  const double angle = r.norm();
  return angle > 0 ? Eigen::AngleAxisd(angle, r / angle).toRotationMatrix()
                   : Eigen::Matrix3d::Identity();
}

}  // namespace

Eigen::Isometry3d Grip::move(const Eigen::Isometry3d& to, double seconds) {
  Impl& m = *impl_;
  NERP_CHECK(seconds >= 0, "Grip::move: expected seconds >= 0");
  const Eigen::Isometry3d from = m.tcp;
  const int steps = std::max(1, static_cast<int>(std::ceil(seconds / m.p.time_step)));
  if (seconds == 0) {  // a jump: no velocity to carry on
    m.velocity.setZero();
    m.spin.setZero();
  }
  const double T = std::max(seconds, m.p.time_step);
  const Eigen::Vector3d move = to.translation() - from.translation();
  const Eigen::AngleAxisd turn(from.linear().transpose() * to.linear());
  const Eigen::Vector3d v1 = move / T, w1 = turn.axis() * (turn.angle() / T);
  for (int i = 1; i <= steps; ++i) {
    // A cubic Hermite from the last move's velocity to this move's mean velocity, ending at
    // `to`: a real arm's controller bounds its acceleration, and the piecewise-constant
    // velocities of the commanded waypoints (MPPI's controls change every 50 ms) would jolt
    // the hand by up to 1 m/s in one 1 ms step, a 100 g shake no friction grip holds. The path
    // stays within a few millimetres of the straight one.
    const double a = static_cast<double>(i) / steps;
    const double h01 = a * a * (3 - 2 * a), h10 = a * (1 - a) * (1 - a), h11 = a * a * (a - 1);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = from.translation() + h01 * move + T * (h10 * m.velocity + h11 * v1);
    t.linear() = from.linear() * rotation_from_vector(T * (h10 * m.spin + (h01 + h11) * w1));
    m.palm->setWorldTransform(bt(t));
    m.step(seconds / steps);
  }
  m.velocity = seconds > 0 ? v1 : Eigen::Vector3d::Zero();
  m.spin = seconds > 0 ? Eigen::Vector3d(to.linear().transpose() * from.linear() * w1)
                       : Eigen::Vector3d::Zero();
  m.tcp = to;
  return object_pose();
}

Eigen::Isometry3d Grip::object_pose() const {
  return impl_->scene->pose();
}

double Grip::gap() const {
  return impl_->finger_y(1) - impl_->finger_y(0) - 2 * impl_->half.y();
}

std::unique_ptr<Grip> World::grip(int id, const Eigen::Isometry3d& tcp, double opening,
                                  const Eigen::Vector3d& finger_half,
                                  const GripParams& params) const {
  impl_->get(id);
  params.validate();
  NERP_CHECK(opening > 0 && (finger_half.array() > 0).all(),
             "World::grip: expected opening > 0 and positive finger half extents");
  return std::unique_ptr<Grip>(new Grip(std::make_unique<Grip::Impl>(
      impl_->table, impl_->objects, id, tcp, opening, finger_half, params)));
}

Eigen::Isometry3d World::settle(int id, const SettleParams& sp) {
  Object& o = impl_->get(id);
  NERP_CHECK(sp.time_step > 0 && sp.max_time > 0 && sp.drop_height >= 0,
             "World::settle: expected time_step > 0, max_time > 0, drop_height >= 0");
  DynamicScene scene(impl_->table, impl_->objects, id, 0.2);
  Eigen::Isometry3d start = o.pose;
  start.translation().z() += sp.drop_height;
  scene.set_pose(start);
  const int steps = static_cast<int>(std::ceil(sp.max_time / sp.time_step));
  int still = 0;
  for (int s = 0; s < steps && still < 30; ++s) {
    scene.step(sp.time_step);
    still = scene.at_rest() ? still + 1 : 0;
  }
  const Eigen::Isometry3d final_pose = scene.pose();
  set_pose(id, final_pose);
  return final_pose;
}

}  // namespace nerp::sim

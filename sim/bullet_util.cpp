#include "sim/bullet_util.h"

#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>

#include <limits>

namespace nerp::sim::bullet {

btVector3 bt(const Eigen::Vector3d& v) {
  return btVector3(btScalar(v.x()), btScalar(v.y()), btScalar(v.z()));
}

Eigen::Vector3d eig(const btVector3& v) {
  return Eigen::Vector3d(v.x(), v.y(), v.z());
}

btTransform bt(const Eigen::Isometry3d& p) {
  const Eigen::Quaterniond q(p.linear());
  return btTransform(
      btQuaternion(btScalar(q.x()), btScalar(q.y()), btScalar(q.z()), btScalar(q.w())),
      bt(Eigen::Vector3d(p.translation())));
}

Eigen::Isometry3d eig(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  p.translation() = eig(t.getOrigin());
  return p;
}

double gjk_distance(const btConvexShape& a, const btTransform& ta, const btConvexShape& b,
                    const btTransform& tb, btVoronoiSimplexSolver& simplex,
                    btGjkEpaPenetrationDepthSolver& epa) {
  btGjkPairDetector gjk(&a, &b, &simplex, &epa);
  btGjkPairDetector::ClosestPointInput in;
  in.m_transformA = ta;
  in.m_transformB = tb;
  in.m_maximumDistanceSquared = BT_LARGE_FLOAT;
  btPointCollector out;
  gjk.getClosestPoints(in, out, nullptr);
  return out.m_hasResult ? double(out.m_distance) : std::numeric_limits<double>::infinity();
}

double gjk_distance(const btConvexShape& a, const btTransform& ta, const btConvexShape& b,
                    const btTransform& tb) {
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  return gjk_distance(a, ta, b, tb, simplex, epa);
}

}  // namespace nerp::sim::bullet

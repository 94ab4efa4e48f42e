#pragma once
// Conversions between Eigen and Bullet types and the one GJK distance query, shared by the
// modules of sim/ that talk to Bullet (world.cpp, panda_body.cpp). Internal to sim/: Bullet
// types stay at this module's edge and never appear in a public sim/ header.

#include <BulletCollision/CollisionShapes/btConvexShape.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>
#include <LinearMath/btTransform.h>

#include <Eigen/Geometry>

namespace nerp::sim::bullet {

// Small margins keep Bullet's surfaces within 0.1 mm of the analytic ones (docs/design.md §13).
// Box and cylinder keep their outer size (Bullet shrinks the core); hulls and cones grow by it.
inline constexpr btScalar kMargin = btScalar(1e-4);

btVector3 bt(const Eigen::Vector3d& v);
Eigen::Vector3d eig(const btVector3& v);
btTransform bt(const Eigen::Isometry3d& p);
Eigen::Isometry3d eig(const btTransform& t);  // rotation re-normalised

// Signed distance between two convex shapes at their poses (negative: penetration depth, from
// EPA); +inf when GJK reports no result. The solvers are scratch space the caller may reuse
// across queries (they hold no state between calls that changes the answer).
double gjk_distance(const btConvexShape& a, const btTransform& ta, const btConvexShape& b,
                    const btTransform& tb, btVoronoiSimplexSolver& simplex,
                    btGjkEpaPenetrationDepthSolver& epa);
// The same with solvers of its own.
double gjk_distance(const btConvexShape& a, const btTransform& ta, const btConvexShape& b,
                    const btTransform& tb);

}  // namespace nerp::sim::bullet

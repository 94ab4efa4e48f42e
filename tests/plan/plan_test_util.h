#pragma once
// Scenes, views and test doubles shared by the plan tests.
#include <Eigen/Geometry>

#include <vector>

#include "plan/collision_checker.h"
#include "plan/model_bundle.h"
#include "plan/observed_view.h"
#include "plan/perception.h"
#include "sim/scene.h"

namespace nerp::plan::test {

// Distinctly coloured objects of different families on an 0.8 x 0.6 table; object k starts at
// initial[k] and must go to target[k].
inline sim::SceneSpec make_scene(const std::vector<sim::PlanarPose>& initial,
                                 const std::vector<sim::PlanarPose>& target) {
  static const Eigen::Vector3f colours[] = {
      {0.85f, 0.15f, 0.1f}, {0.1f, 0.3f, 0.85f}, {0.15f, 0.75f, 0.2f}, {0.9f, 0.8f, 0.1f}};
  sim::SceneSpec s;
  s.table = sim::TableSpec{0.8, 0.6, 0.04};
  for (std::size_t k = 0; k < initial.size(); ++k) {
    const Eigen::Vector3f c = colours[k % 4];
    switch (k % 3) {
      case 0:
        s.shapes.push_back(sim::make_shape(sim::ShapeFamily::kBox, {0.07, 0.06, 0.08}, c));
        break;
      case 1:
        s.shapes.push_back(sim::make_shape(sim::ShapeFamily::kCylinder, {0.035, 0.1}, c));
        break;
      default:
        s.shapes.push_back(sim::make_shape(sim::ShapeFamily::kBox, {0.05, 0.09, 0.05}, c));
    }
  }
  s.initial = initial;
  s.target = target;
  return s;
}

inline Eigen::Isometry3d test_camera() {
  return sim::RayCastCamera::look_at({0.05, -0.55, 0.75}, {0, 0, 0});
}

inline ViewParams test_view() {
  ViewParams v;
  v.render_scale = 0.5;
  return v;
}

// A collision model that knows geometry: two clouds collide when any two of their points are
// closer than `gap`. Stands in for a trained u_xi.
class GeometricCollision : public PairCollisionModel {
 public:
  explicit GeometricCollision(float gap = 0.01f) : gap_(gap) {}
  std::vector<float> probabilities(const std::vector<CloudPair>& pairs, Rng&) const override {
    std::vector<float> out;
    for (const CloudPair& p : pairs) {
      float best = 1e9f;
      for (Index i = 0; i < p.moved.rows(); ++i)
        best = std::min(best, (p.other.rowwise() - p.moved.row(i)).rowwise().norm().minCoeff());
      out.push_back(best < gap_ ? 1.0f : 0.0f);
    }
    calls += 1;
    scored += static_cast<int>(pairs.size());
    return out;
  }
  mutable int calls = 0, scored = 0;

 private:
  float gap_;
};

// A cylinder-like cloud (radius r, height h) of points standing on the table at (x, y).
inline Mat disc_cloud(float x, float y, float r = 0.03f, float h = 0.06f, int rings = 4,
                      int around = 16) {
  Mat c(rings * around, 3);
  for (int k = 0; k < rings; ++k)
    for (int a = 0; a < around; ++a) {
      const float t = 6.2831853f * a / around;
      c.row(k * around + a) << x + r * std::cos(t), y + r * std::sin(t), h * (k + 0.5f) / rings;
    }
  return c;
}

// Heads that know what a perfect NeRP would: z_i is the node itself ([p_t, p_T]); the selector
// prefers nodes away from their goal; each proposal is the goal move with probability 1/2 and a
// random spot on the table otherwise (deterministic: always the goal move); the goal net says
// yes exactly when p_t + δ reaches p_T.
class ScriptedModel : public PlannerModel {
 public:
  Mat encode(const Mat& nodes, int graphs, const std::vector<float>&) const override {
    encode_calls += 1;
    encoded_graphs += graphs;
    return nodes;
  }
  Mat selector_logits(const Mat& z) const override {
    Mat out(z.rows(), 1);
    for (Index i = 0; i < z.rows(); ++i)
      out(i, 0) = (z.block<1, 3>(i, 0) - z.block<1, 3>(i, 3)).norm() > 0.003f ? 0.0f : -20.0f;
    return out;
  }
  Mat propose(const Mat& z, const Mat&, bool stochastic, Rng& rng) const override {
    Mat d(z.rows(), 3);
    for (Index b = 0; b < z.rows(); ++b) {
      const Vec3 goal = (z.block<1, 3>(b, 3) - z.block<1, 3>(b, 0)).transpose();
      if (!stochastic || rng.bernoulli(0.5)) {
        d.row(b) = goal.transpose();
      } else {
        const Vec3 spot(static_cast<float>(rng.uniform(-0.35, 0.35)),
                        static_cast<float>(rng.uniform(-0.25, 0.25)), 0.0f);
        d.row(b) = (spot - z.block<1, 3>(b, 0).transpose()).transpose();
      }
    }
    last_proposals = d;
    return d;
  }
  Mat goal_logits(const Mat& z, const Mat&, const Mat& delta) const override {
    Mat out(z.rows(), 1);
    for (Index b = 0; b < z.rows(); ++b)
      out(b, 0) = (z.block<1, 3>(b, 0) + delta.row(b) - z.block<1, 3>(b, 3)).norm() < 0.005f
                      ? 10.0f
                      : -10.0f;
    return out;
  }
  mutable int encode_calls = 0, encoded_graphs = 0;
  mutable Mat last_proposals;
};

// A perceived scene made by hand: node i is a disc cloud at now[i] that must go to goal[i].
inline Perceived hand_made(const std::vector<Vec3>& now, const std::vector<Vec3>& goal) {
  Perceived p;
  const auto n = static_cast<Index>(now.size());
  p.graph.nodes.resize(n, 6);
  for (Index i = 0; i < n; ++i) {
    p.clouds.push_back(test::disc_cloud(now[i].x(), now[i].y()));
    p.target_clouds.push_back(test::disc_cloud(goal[i].x(), goal[i].y()));
    p.graph.nodes.block<1, 3>(i, 0) = p.clouds.back().colwise().mean();
    p.graph.nodes.block<1, 3>(i, 3) = p.target_clouds.back().colwise().mean();
    p.graph.radius.push_back(0.03f);  // disc_cloud's default radius
    p.node_object.push_back(static_cast<int>(i));
  }
  return p;
}

}  // namespace nerp::plan::test

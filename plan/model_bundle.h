#pragma once
// The networks the planner calls, behind a small interface (so tests can script them), and
// loading them from training run folders.
//
// Run folder layout (train/core_trainer.h; the collision-net trainer writes the same):
//   RUN/config.yaml        the resolved training config; its `model:` section is the
//                          architecture (NerpNetConfig, or CollisionNetConfig + num_points)
//   RUN/model.safetensors  the weights (F32, or F16 widened on load)
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/rng.h"
#include "core/tensor.h"
#include "nn/collision_net.h"
#include "nn/nerp_model.h"
#include "plan/collision_checker.h"

namespace nerp::plan {

// The four heads of the NeRP core model as the planner uses them: plain matrices in and out,
// no gradients.
class PlannerModel {
 public:
  virtual ~PlannerModel() = default;
  // nodes (G * n, 6): G complete graphs of n nodes each, stacked; radius (n) the nodes'
  // footprint radii (SceneGraph::radius), the same in every graph (the rollouts move objects,
  // they do not change them) -> z (G * n, hidden).
  virtual Mat encode(const Mat& nodes, int graphs, const std::vector<float>& radius) const = 0;
  // z (N, hidden) -> (N, 1) selection logits (sigmoid: the paper's ρ).
  virtual Mat selector_logits(const Mat& z) const = 0;
  // z_rows (B, hidden), v_rows (B, 6) the node features V of each row's node -> δ (B, 3).
  // stochastic: every row its own dropout mask from rng.
  virtual Mat propose(const Mat& z_rows, const Mat& v_rows, bool stochastic, Rng& rng) const = 0;
  // z_rows (B, hidden), v_rows (B, 6), delta (B, 3) -> (B, 1) goal logits (sigmoid: r_Ψ's
  // score).
  virtual Mat goal_logits(const Mat& z_rows, const Mat& v_rows, const Mat& delta) const = 0;
};

// PlannerModel over a trained nn::NerpModel (in eval mode; dropout only where asked).
class NerpModelAdapter : public PlannerModel {
 public:
  explicit NerpModelAdapter(const nn::NerpModel<float>& model) : model_(model) {}
  Mat encode(const Mat& nodes, int graphs, const std::vector<float>& radius) const override;
  Mat selector_logits(const Mat& z) const override;
  Mat propose(const Mat& z_rows, const Mat& v_rows, bool stochastic, Rng& rng) const override;
  Mat goal_logits(const Mat& z_rows, const Mat& v_rows, const Mat& delta) const override;

 private:
  const nn::NerpModel<float>& model_;
};

struct LoadedCoreModel {
  std::string dir;
  nn::NerpNetConfig config;
  std::unique_ptr<nn::NerpModel<float>> model;  // eval mode
};

struct LoadedCollisionNet {
  std::string dir;
  nn::CollisionNetConfig config;
  int num_points = 128;  // points per network input, as trained (model.num_points)
  std::unique_ptr<nn::CollisionNet<float>> net;  // eval mode
};

// requires: run_dir/config.yaml and run_dir/model.safetensors exist and agree.
// throws: nerp::Error naming the file (and for weights, the first missing, unexpected or
//         mismatched tensor).
LoadedCoreModel load_core_model(const std::string& run_dir);
LoadedCollisionNet load_collision_net(const std::string& run_dir);

// SHA-256 (64 hex digits) over the files the loaders above read from a run or export folder,
// config.yaml and model.safetensors: the digest of "<name> <sha256 of the file>\n" for each, in
// that order. A training run's other files (checkpoints, metrics) change as it trains without
// changing the model, so they are left out. The evaluation records it per episode.
//   throws: nerp::Error naming the folder as the loaders do when a file is missing.
std::string model_folder_hash(const std::string& run_dir);

// The trained networks a NeRP planner runs on, with the adapters it calls. Not movable once
// the adapters exist (they point into the loaded models): hold it by unique_ptr.
struct ModelBundle {
  LoadedCoreModel core;
  std::optional<LoadedCollisionNet> collision;  // absent: the planner runs with collision none
  std::unique_ptr<NerpModelAdapter> model;
  std::unique_ptr<CollisionNetPairModel> pairs;

  const PlannerModel& planner_model() const { return *model; }
  const PairCollisionModel* collision_model() const { return pairs.get(); }

  // collision_dir empty: no collision net. collision_points 0: the net's training value.
  static std::unique_ptr<ModelBundle> load(const std::string& core_dir,
                                           const std::string& collision_dir,
                                           int collision_points = 0);
};

}  // namespace nerp::plan

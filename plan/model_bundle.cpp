#include "plan/model_bundle.h"

#include <filesystem>

#include "autograd/ops.h"
#include "core/error.h"
#include "nn/graph_batch.h"
#include "nn/net_config.h"
#include "nn/state_dict.h"
#include "sim/sha256.h"

namespace nerp::plan {
namespace fs = std::filesystem;

Mat NerpModelAdapter::encode(const Mat& nodes, int graphs, const std::vector<float>& radius) const {
  NERP_CHECK_SHAPE(graphs >= 1 && nodes.rows() % graphs == 0 && nodes.cols() == 6,
                   "encode: nodes " + shape_str(nodes) + " is not " + std::to_string(graphs) +
                       " graphs of (n, 6)");
  const int n = static_cast<int>(nodes.rows() / graphs);
  const nn::GraphBatch batch = nn::GraphBatch::build(std::vector<int>(graphs, n));
  const ag::NoGradGuard no_grad;
  if (!model_.config().size_features) return model_.encode(batch, ag::Var<float>(nodes)).value();
  NERP_CHECK_SHAPE(static_cast<int>(radius.size()) == n,
                   "encode: " + std::to_string(radius.size()) + " footprint radii for graphs of " +
                       std::to_string(n) + " nodes (the model reads model.size_features)");
  Mat x(nodes.rows(), 7);  // (G * n, 7) [V, r]
  x.leftCols(6) = nodes;
  for (Index k = 0; k < x.rows(); ++k) x(k, 6) = radius[static_cast<std::size_t>(k % n)];
  return model_.encode(batch, ag::Var<float>(std::move(x))).value();
}

Mat NerpModelAdapter::selector_logits(const Mat& z) const {
  const ag::NoGradGuard no_grad;
  return model_.selector_logits(ag::Var<float>(z)).value();
}

Mat NerpModelAdapter::propose(const Mat& z_rows, const Mat& v_rows, bool stochastic,
                              Rng& rng) const {
  const ag::NoGradGuard no_grad;
  return model_.propose(ag::Var<float>(z_rows), v_rows, stochastic, rng).value();
}

Mat NerpModelAdapter::goal_logits(const Mat& z_rows, const Mat& v_rows, const Mat& delta) const {
  const ag::NoGradGuard no_grad;
  return model_.goal_logits(ag::Var<float>(z_rows), v_rows, ag::Var<float>(delta)).value();
}

namespace {

// RUN/config.yaml and RUN/model.safetensors, or a clear error.
std::pair<std::string, std::string> run_files(const std::string& run_dir, const char* what) {
  const std::string config = (fs::path(run_dir) / "config.yaml").string();
  const std::string weights = (fs::path(run_dir) / "model.safetensors").string();
  NERP_CHECK(fs::is_directory(run_dir),
             run_dir + ": no such folder (expected a " + what + " run folder)");
  NERP_CHECK(fs::exists(config), run_dir + ": not a " + what + " run folder (no config.yaml)");
  NERP_CHECK(fs::exists(weights),
             run_dir + ": no model.safetensors (is the " + what + " training finished?)");
  return {config, weights};
}

}  // namespace

std::string model_folder_hash(const std::string& run_dir) {
  const auto [config, weights] = run_files(run_dir, "model");
  std::string listing;
  for (const std::string& f : {config, weights})
    listing += fs::path(f).filename().string() + " " + sim::sha256_file(f) + "\n";
  sim::Sha256 h;
  h.update(listing.data(), listing.size());
  return h.hex_digest();
}

LoadedCoreModel load_core_model(const std::string& run_dir) {
  const auto [config_path, weights] = run_files(run_dir, "core-model");
  LoadedCoreModel out;
  out.dir = run_dir;
  // The run's own config was validated when it was written; only the model section matters.
  out.config = nn::read_nerp_net_config(Config::load(config_path).section("model"));
  Rng init(0);  // overwritten by the weights
  out.model = std::make_unique<nn::NerpModel<float>>(out.config, init);
  nn::load_weights(*out.model, weights);
  out.model->eval();
  return out;
}

LoadedCollisionNet load_collision_net(const std::string& run_dir) {
  const auto [config_path, weights] = run_files(run_dir, "collision-net");
  LoadedCollisionNet out;
  out.dir = run_dir;
  // The same reader of model.* (architecture and num_points) as the collision trainer's.
  out.config =
      nn::read_collision_net_config(Config::load(config_path).section("model"), &out.num_points);
  Rng init(0);
  out.net = std::make_unique<nn::CollisionNet<float>>(out.config, init);
  nn::load_weights(*out.net, weights);
  out.net->eval();
  return out;
}

std::unique_ptr<ModelBundle> ModelBundle::load(const std::string& core_dir,
                                               const std::string& collision_dir,
                                               int collision_points) {
  auto b = std::make_unique<ModelBundle>();
  b->core = load_core_model(core_dir);
  b->model = std::make_unique<NerpModelAdapter>(*b->core.model);
  if (!collision_dir.empty()) {
    b->collision = load_collision_net(collision_dir);
    b->pairs = std::make_unique<CollisionNetPairModel>(
        *b->collision->net, collision_points > 0 ? collision_points : b->collision->num_points);
  }
  return b;
}

}  // namespace nerp::plan

// The evaluation protocol of issue 15: validation and test sets kept apart, provenance in every
// episode record, Wilson intervals, and the lower bound on the moves of a problem.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <set>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/error.h"
#include "plan/eval_config.h"
#include "plan/eval_harness.h"
#include "sim/datagen_params.h"
#include "support/test_util.h"

namespace nerp::plan {
namespace {

std::string source(const std::string& rel) {
  return std::string(NERP_SOURCE_DIR) + "/" + rel;
}

using test::error_of;

// ---- validation / test -----------------------------------------------------------------------

TEST(EvalProtocol, TheValidationSetIsTheEvalGeneratorWithItsOwnSeed) {
  const Config val = Config::load(source("configs/datagen-val.yaml"));
  const Config test = Config::load(source("configs/datagen-eval.yaml"));
  const sim::DatagenParams v = sim::DatagenParams::from_config(val);
  const sim::DatagenParams t = sim::DatagenParams::from_config(test);
  val.check_unknown_keys();
  EXPECT_EQ(v.split, "validation");
  EXPECT_EQ(t.split, "");  // the test set's manifest stays as it was
  EXPECT_NE(v.seed, t.seed);
  EXPECT_NE(v.seed, 0u);     // training
  EXPECT_NE(v.seed, 2000u);  // the unseen-object test set (configs/datagen-eval-unseen.yaml)
  EXPECT_EQ(v.scene.num_objects, 5);
  EXPECT_EQ(v.problems, t.problems);
  // The same generator: scene, objects, camera, rendering.
  EXPECT_EQ(v.scene.families.size(), t.scene.families.size());
  EXPECT_EQ(v.scene.table_size_x.lo, t.scene.table_size_x.lo);
  EXPECT_EQ(v.scene.table_size_y.hi, t.scene.table_size_y.hi);
  EXPECT_EQ(v.scene.min_gap, t.scene.min_gap);
  EXPECT_EQ(v.points_per_object, t.points_per_object);
  EXPECT_EQ(v.camera.width, t.camera.width);
  EXPECT_EQ(v.camera.fx, t.camera.fx);
  EXPECT_EQ(v.families, t.families);
  EXPECT_EQ(v.expert.storage_attempts, t.expert.storage_attempts);
  // The 2- and 8-object variants are overrides.
  Config eight = Config::load(source("configs/datagen-val.yaml"));
  eight.apply_override("scene.num_objects=8");
  EXPECT_EQ(sim::DatagenParams::from_config(eight).scene.num_objects, 8);
}

// The robot task sets (issue 19): each validation file is its test file's generator with a seed
// of its own, and the sets are what the configs say (a swap of two objects; bowls and mugs in
// turn, sorted; the workspace table at 0.7 scale).
TEST(EvalProtocol, TheRobotTaskSetsHaveValidationTwins) {
  std::set<std::uint64_t> seeds = {0, 1000, 2000, 3000};
  for (const char* task : {"workspace", "swap", "sort"}) {
    const std::string name = task;
    const Config val = Config::load(source("configs/datagen-val-" + name + ".yaml"));
    const Config test = Config::load(source("configs/datagen-eval-" + name + ".yaml"));
    const sim::DatagenParams v = sim::DatagenParams::from_config(val);
    const sim::DatagenParams t = sim::DatagenParams::from_config(test);
    val.check_unknown_keys();
    test.check_unknown_keys();
    EXPECT_EQ(v.split, "validation") << task;
    EXPECT_NE(v.seed, t.seed) << task;
    if (name != "workspace") {  // the workspace set is datagen-eval's problems (seed 1000) rescaled
      EXPECT_TRUE(seeds.insert(v.seed).second) << task;
      EXPECT_TRUE(seeds.insert(t.seed).second) << task;
    }
    EXPECT_EQ(v.scene.num_objects, t.scene.num_objects) << task;
    EXPECT_EQ(v.scene.shapes.scale, 0.7) << task;
    EXPECT_EQ(t.scene.table_size_x.hi, 0.6) << task;
    EXPECT_EQ(v.scene.target_layout, t.scene.target_layout) << task;
    EXPECT_EQ(v.scene.families, t.scene.families) << task;
  }
  const sim::DatagenParams swap =
      sim::DatagenParams::from_config(Config::load(source("configs/datagen-eval-swap.yaml")));
  EXPECT_EQ(swap.scene.num_objects, 2);
  const sim::DatagenParams sort =
      sim::DatagenParams::from_config(Config::load(source("configs/datagen-eval-sort.yaml")));
  EXPECT_EQ(sort.scene.target_layout, sim::TargetLayout::kSort);
  EXPECT_EQ(sort.scene.families,
            (std::vector<sim::ShapeFamily>{sim::ShapeFamily::kBowl, sim::ShapeFamily::kMug}));
}

sim::DatasetManifest manifest(std::uint64_t seed, const std::string& split) {
  sim::DatasetManifest m;
  m.seed = seed;
  m.config =
      "seed: " + std::to_string(seed) + "\n" + (split.empty() ? "" : "split: " + split + "\n");
  return m;
}

EvalConfig two_sets(const std::string& a_split = "", const std::string& b_split = "") {
  EvalConfig c;
  c.file = "configs/eval/x.yaml";
  c.problem_sets.resize(2);
  c.problem_sets[0].name = "val";
  c.problem_sets[0].data = "runs/val/objects-5";
  c.problem_sets[0].split = a_split;
  c.problem_sets[1].name = "test";
  c.problem_sets[1].data = "runs/eval/objects-5";
  c.problem_sets[1].split = b_split;
  return c;
}

TEST(EvalProtocol, AValidationAndATestSetOfOneSeedAreRefused) {
  EXPECT_EQ(manifest_split(manifest(3000, "validation")), "validation");
  EXPECT_EQ(manifest_split(manifest(1000, "")), "");
  // Different seeds: fine. Two test sets of one seed (the same set twice): fine.
  check_splits(two_sets(), {manifest(3000, "validation"), manifest(1000, "")});
  check_splits(two_sets(), {manifest(1000, ""), manifest(1000, "")});
  // The manifest says validation, the other set (no split recorded) is a test set.
  const std::string msg = error_of([] {
    check_splits(two_sets(), {manifest(1000, "validation"), manifest(1000, "")});
  });
  for (const char* part : {"configs/eval/x.yaml", "problem_sets.val.data", "problem_sets.test.data",
                           "share datagen seed 1000", "configs/datagen-val.yaml"})
    EXPECT_NE(msg.find(part), std::string::npos) << msg << "\n  missing: " << part;
  // The config may say it too (a set made before `split` existed).
  EXPECT_NE(error_of([] {
              check_splits(two_sets("validation"), {manifest(1000, ""), manifest(1000, "")});
            }).find("share datagen seed"),
            std::string::npos);
  // ... but not contradict the manifest.
  EXPECT_NE(error_of([] {
              check_splits(two_sets("test"), {manifest(3000, "validation"), manifest(1000, "")});
            })
                .find("problem_sets.val.split: 'test', but runs/val/objects-5 was generated as a "
                      "validation set"),
            std::string::npos);
}

TEST(EvalProtocol, AnEvalConfigMayDeclareASplit) {
  const EvalConfig c =
      EvalConfig::load(source("configs/eval/table1.yaml"),
                       {"problem_sets.objects-5.split=validation", "only=[expert]"});
  EXPECT_EQ(c.problem_sets[0].split, "validation");
  EXPECT_NE(error_of([] {
              EvalConfig::load(source("configs/eval/table1.yaml"),
                               {"problem_sets.objects-5.split=tuning"});
            }).find("problem_sets.objects-5.split: expected one of"),
            std::string::npos);
  // Not given: not in the resolved config, so the fingerprint of the shipped config holds.
  const EvalConfig plain = EvalConfig::load(source("configs/eval/table1.yaml"), {});
  EXPECT_EQ(plain.problem_sets[0].split, "");
  EXPECT_EQ(plain.resolved.find("\n    split: "), std::string::npos);
  EXPECT_NE(c.resolved.find("\n    split: validation"), std::string::npos) << c.resolved;
}

// ---- provenance -------------------------------------------------------------------------------

TEST(EvalProtocol, ProvenanceDifferencesNameWhatChanged) {
  Provenance now;
  now.nerp_version = "nerp 0.1.0 (new)";
  now.model_hashes = {{"nerp", std::string(64, 'a')}, {"expert", std::string(64, 'e')}};
  EpisodeRecord same;
  same.method = "nerp";
  same.nerp_version = now.nerp_version;
  same.model_hash = now.model_hashes["nerp"];
  auto eval_json = [](const std::string& version, char hash) {
    nlohmann::json j;
    j["provenance"]["nerp_version"] = version;
    j["provenance"]["models"]["nerp"] = std::string(64, hash);
    return j.dump();
  };
  // A fresh folder, or one of this build and these models: nothing.
  EXPECT_TRUE(provenance_differences("", {}, now).empty());
  EXPECT_TRUE(provenance_differences(eval_json(now.nerp_version, 'a'), {same}, now).empty());
  // A folder from before provenance: its creating build, and no model hashes.
  EpisodeRecord legacy;  // no fields
  legacy.method = "nerp";
  const std::vector<std::string> old = provenance_differences(
      nlohmann::json{{"nerp_version", "nerp 0.1.0 (old)"}}.dump(), {legacy}, now);
  ASSERT_EQ(old.size(), 2u);
  EXPECT_EQ(old[0], "nerp version: recorded 'nerp 0.1.0 (old)', this build 'nerp 0.1.0 (new)'");
  EXPECT_EQ(old[1], "model hashes: not recorded (a folder from before they were)");
  // Other models in eval.json, and records of another build (e.g. copied in).
  EpisodeRecord copied = same;
  copied.nerp_version = "nerp 0.0.9 (older)";
  const std::vector<std::string> d =
      provenance_differences(eval_json(now.nerp_version, 'b'), {same, copied}, now);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0], "models of method nerp: recorded bbbbbbbbbbbb, now aaaaaaaaaaaa");
  EXPECT_EQ(d[1], "1 recorded episodes made by 'nerp 0.0.9 (older)'");
  // Methods this run does not ask for are not compared.
  EpisodeRecord elsewhere = copied;
  elsewhere.method = "random";
  EXPECT_TRUE(
      provenance_differences(eval_json(now.nerp_version, 'a'), {same, elsewhere}, now).empty());
}

// ---- the no-dropout model ---------------------------------------------------------------------

TEST(EvalProtocol, AMissingNoDropoutModelNamesTheKeyTheFolderAndHowToMakeIt) {
  const std::string file = source("configs/eval/table3-paper.yaml");
  const EvalConfig c =
      EvalConfig::load(file, {"runs=/nonexistent-runs", "only=[no_dropout_paper]"});
  const std::string msg = error_of([&] { check_model_folders(c); });
  for (const std::string& part : std::vector<std::string>{
           file + ": methods.no_dropout_paper.model",
           "/nonexistent-runs/nerp-occupancy-no-dropout: no such model folder", "make it with:",
           "nerp train --config configs/train/nerp-occupancy-no-dropout.yaml --data "
           "/nonexistent-runs/data --out /nonexistent-runs/nerp-occupancy-no-dropout"})
    EXPECT_NE(msg.find(part), std::string::npos) << msg << "\n  missing: " << part;
  // The shipped models are there (the other rows; paths relative to the repository).
  check_model_folders(EvalConfig::load(
      file, {"only=[nerp_paper]", "methods.nerp_paper.model=" + source("models/default/core"),
             "methods.nerp_paper.collision=" + source("models/default/collision")}));
  // A missing collision net names its key too.
  const EvalConfig bad =
      EvalConfig::load(file, {"only=[nerp]", "methods.nerp.model=" + source("models/default/core"),
                              "methods.nerp.collision=/nonexistent-runs/collision"});
  EXPECT_NE(error_of([&] { check_model_folders(bad); }).find("methods.nerp.collision"),
            std::string::npos);
}

}  // namespace
}  // namespace nerp::plan

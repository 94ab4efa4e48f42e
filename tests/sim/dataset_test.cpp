// The dataset's round trip, determinism, resume and validation (sim/datagen_run.h,
// sim/dataset_reader.h). Small runs: 2-3 objects, 80x60 views, a few problems per shard.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "sim/datagen_run.h"
#include "sim/dataset_reader.h"
#include "sim/problem_generator.h"
#include "sim/sha256.h"

namespace nerp::sim {
namespace {
namespace fs = std::filesystem;

DatagenParams small_params(std::int64_t problems = 6) {
  Config cfg = Config::parse(
      "seed: 7\nscene: {num_objects: 3}\ndatagen: {problems_per_shard: 3, points_per_object: 32, "
      "render_scale: 0.125}\n",
      "test.yaml");
  cfg.apply_override("problems=" + std::to_string(problems));
  DatagenParams p = DatagenParams::from_config(cfg);
  cfg.check_unknown_keys();
  return p;
}

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("nerp-dataset-test-" + name)) {
    fs::remove_all(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string str() const { return path.string(); }
};

DatagenReport run(const DatagenParams& p, const TempDir& dir, int jobs = 1) {
  DatagenRunOptions o;
  o.out_dir = dir.str();
  o.jobs = jobs;
  o.config_dump = "test config";
  o.progress_bar = false;
  return run_datagen(p, o);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Sha256, KnownVectors) {
  Sha256 a;
  EXPECT_EQ(a.hex_digest(), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  Sha256 b;
  b.update("abc", 3);
  EXPECT_EQ(b.hex_digest(), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // 56 bytes: the padding spills into a second block.
  Sha256 c;
  const std::string m = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  c.update(m.data(), m.size());
  EXPECT_EQ(c.hex_digest(), "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Resample, WithoutReplacementWhenEnoughRepeatsOtherwise) {
  Rng rng(1);
  std::vector<int> a = resample_indices(100, 32, rng);
  std::sort(a.begin(), a.end());
  EXPECT_EQ(std::unique(a.begin(), a.end()), a.end());
  const std::vector<int> b = resample_indices(5, 12, rng);
  ASSERT_EQ(b.size(), 12u);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(b[static_cast<std::size_t>(k)], k);  // all seen once
  for (int v : b) EXPECT_LT(v, 5);
}

TEST(Dataset, WriteReadRoundTrip) {
  const DatagenParams p = small_params(5);
  TempDir dir("roundtrip");
  const DatagenReport r = run(p, dir);
  ASSERT_FALSE(r.interrupted);
  ASSERT_EQ(r.manifest.shards.size(), 2u);  // 3 + 2 problems

  DatasetReader data(dir.str(), /*verify_checksums=*/true);
  EXPECT_EQ(data.manifest().format, kDatasetFormat);
  EXPECT_EQ(data.size(), r.manifest.written());
  ProblemGenerator gen(p);
  for (std::int64_t i = 0; i < data.size(); ++i) {
    const Problem got = data.load(i);
    const Problem want = *gen.generate(data.summary(i).index);
    EXPECT_EQ(got.index, want.index);
    EXPECT_EQ(got.success, want.success);
    EXPECT_EQ(got.scene.table.size_x, want.scene.table.size_x);
    ASSERT_EQ(got.scene.size(), want.scene.size());
    for (int k = 0; k < want.scene.size(); ++k) {
      const auto ku = static_cast<std::size_t>(k);
      EXPECT_EQ(got.scene.shapes[ku].family, want.scene.shapes[ku].family);
      EXPECT_EQ(got.scene.shapes[ku].params, want.scene.shapes[ku].params);
      EXPECT_EQ(got.scene.shapes[ku].color, want.scene.shapes[ku].color);
      EXPECT_EQ(got.scene.initial[ku], want.scene.initial[ku]);
      EXPECT_EQ(got.scene.target[ku], want.scene.target[ku]);
    }
    ASSERT_EQ(got.steps.size(), want.steps.size());
    for (std::size_t s = 0; s < want.steps.size(); ++s) {
      EXPECT_EQ(got.steps[s].object, want.steps[s].object);
      EXPECT_EQ(got.steps[s].translation, want.steps[s].translation);
      EXPECT_EQ(got.steps[s].to_goal, want.steps[s].to_goal);
      EXPECT_EQ(got.steps[s].to, want.steps[s].to);
    }
    ASSERT_EQ(got.observations.size(), want.steps.size() + 2);
    for (std::size_t v = 0; v < want.observations.size(); ++v) {
      const Observation &a = got.observations[v], &b = want.observations[v];
      EXPECT_EQ(a.kind, b.kind);
      EXPECT_EQ(a.step, b.step);
      EXPECT_TRUE(a.camera_pose.matrix() == b.camera_pose.matrix());
      EXPECT_EQ(a.instance_ids, b.instance_ids);
      EXPECT_EQ(a.visible_points, b.visible_points);
      EXPECT_EQ(a.xyz, b.xyz);
      EXPECT_EQ(a.rgb, b.rgb);
      EXPECT_EQ(a.xyz.rows(), a.num_objects() * p.points_per_object);
    }
    // One camera pose per problem by default.
    EXPECT_TRUE(got.observations[0].camera_pose.matrix() ==
                got.observations.back().camera_pose.matrix());
  }
}

TEST(Dataset, SameSeedSameBytesWhateverJobs) {
  const DatagenParams p = small_params(6);
  TempDir a("jobs1"), b("jobs2");
  const DatagenReport ra = run(p, a, 1), rb = run(p, b, 2);
  ASSERT_EQ(ra.manifest.shards.size(), rb.manifest.shards.size());
  for (std::size_t s = 0; s < ra.manifest.shards.size(); ++s)
    EXPECT_EQ(ra.manifest.shards[s].sha256, rb.manifest.shards[s].sha256) << "shard " << s;
  EXPECT_EQ(read_file((a.path / "manifest.json").string()),
            read_file((b.path / "manifest.json").string()));
}

TEST(Dataset, ResumeRedoesOnlyTheMissingShard) {
  const DatagenParams p = small_params(9);
  TempDir dir("resume");
  const DatagenReport first = run(p, dir);
  const std::string manifest = read_file((dir.path / "manifest.json").string());
  fs::remove(dir.path / "shard-00001.h5");
  // A half-written shard from a crash is discarded.
  { std::ofstream(dir.path / "shard-00002.h5.tmp") << "torn"; }
  // So is the temp file of an atomic_write that a kill cut short.
  { std::ofstream(dir.path / "progress.json.tmp.4242") << "{\"shar"; }
  const DatagenReport again = run(p, dir);
  EXPECT_EQ(again.shards_made, 1);
  EXPECT_EQ(again.shards_reused, 2);
  EXPECT_EQ(again.problems_attempted, 3);
  EXPECT_FALSE(fs::exists(dir.path / "shard-00002.h5.tmp"));
  EXPECT_FALSE(fs::exists(dir.path / "progress.json.tmp.4242"));
  EXPECT_EQ(read_file((dir.path / "manifest.json").string()), manifest);
  EXPECT_EQ(sha256_file((dir.path / "shard-00001.h5").string()), first.manifest.shards[1].sha256);
}

TEST(Dataset, InterruptedRunResumes) {
  const DatagenParams p = small_params(6);
  TempDir dir("interrupt");
  set_interrupted(true);
  const DatagenReport stopped = run(p, dir);
  set_interrupted(false);
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_FALSE(fs::exists(dir.path / "manifest.json"));
  const DatagenReport done = run(p, dir);
  EXPECT_FALSE(done.interrupted);
  EXPECT_TRUE(fs::exists(dir.path / "manifest.json"));
  EXPECT_FALSE(fs::exists(dir.path / "progress.json"));
}

TEST(Dataset, ResumeRefusesAnotherSeed) {
  DatagenParams p = small_params(3);
  TempDir dir("seed");
  run(p, dir);
  p.seed = 8;
  EXPECT_NE(error_of([&] { run(p, dir); }).find("seed"), std::string::npos);
}

TEST(Dataset, BadManifestsAreClearErrors) {
  const DatagenParams p = small_params(6);
  TempDir dir("bad");
  run(p, dir);
  const fs::path mpath = dir.path / "manifest.json";
  const std::string good = read_file(mpath.string());

  // Wrong format version.
  std::string bad = good;
  bad.replace(bad.find("nerp-dataset-1"), 14, "nerp-dataset-0");
  atomic_write(mpath.string(), bad);
  std::string e = error_of([&] { DatasetReader r(dir.str()); });
  EXPECT_NE(e.find("manifest.json"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 'nerp-dataset-1', found 'nerp-dataset-0'"), std::string::npos) << e;
  atomic_write(mpath.string(), good);

  // Missing shard.
  fs::rename(dir.path / "shard-00001.h5", dir.path / "moved.h5");
  e = error_of([&] { DatasetReader r(dir.str()); });
  EXPECT_NE(e.find("shard-00001.h5"), std::string::npos) << e;
  EXPECT_NE(e.find("missing"), std::string::npos) << e;
  EXPECT_NE(e.find("problems [3, 6)"), std::string::npos) << e;
  fs::rename(dir.path / "moved.h5", dir.path / "shard-00001.h5");

  // Corrupted shard (same size, one byte flipped near the end: cloud data).
  const fs::path shard = dir.path / "shard-00001.h5";
  std::string bytes = read_file(shard.string());
  bytes[bytes.size() - 100] ^= 0x5a;
  atomic_write(shard.string(), bytes);
  DatasetReader r(dir.str());  // sizes match: opening is fine
  EXPECT_NO_THROW(r.load(0));  // shard 0 is intact
  e = error_of([&] { r.load(r.size() - 1); });
  EXPECT_NE(e.find("shard-00001.h5"), std::string::npos) << e;
  EXPECT_NE(e.find("checksum mismatch"), std::string::npos) << e;
  EXPECT_NE(e.find("expected sha256"), std::string::npos) << e;
  EXPECT_NE(e.find("found"), std::string::npos) << e;
  EXPECT_NE(e.find("problem " + std::to_string(r.size() - 1)), std::string::npos) << e;
  e = error_of([&] { DatasetReader v(dir.str(), /*verify_checksums=*/true); });
  EXPECT_NE(e.find("checksum mismatch"), std::string::npos) << e;
}

TEST(DatagenParams, BadConfigsNameTheKey) {
  auto err = [](const std::string& yaml) {
    return error_of([&] {
      Config c = Config::parse(yaml, "bad.yaml");
      DatagenParams::from_config(c);
      c.check_unknown_keys();
    });
  };
  std::string e = err("scene: {table_size_x: [-0.5, 0.9]}\n");
  EXPECT_NE(e.find("bad.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("scene.table_size_x"), std::string::npos) << e;
  e = err("datagen: {points_per_object: -3}\n");
  EXPECT_NE(e.find("datagen.points_per_object"), std::string::npos) << e;
  e = err("scene: {num_objects: 8, table_size_x: [0.1, 0.1], table_size_y: [0.1, 0.1]}\n");
  EXPECT_NE(e.find("bad.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("scene.num_objects"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot fit"), std::string::npos) << e;
  e = err("scene: {num_objcts: 3}\n");
  EXPECT_NE(e.find("scene.num_objcts"), std::string::npos) << e;
  e = err("camera: {distance: [1.0, 0.5]}\n");
  EXPECT_NE(e.find("camera.distance"), std::string::npos) << e;
  EXPECT_EQ(err("scene: {num_objects: 3}\n"), "");
}

}  // namespace
}  // namespace nerp::sim

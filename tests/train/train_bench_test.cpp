// `nerp bench train` (train/train_bench.h) on a tiny generated dataset: it loads the samples
// `nerp train` would, times real steps next to the synthetic ones, and rejects bad options.
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "sim/datagen_run.h"
#include "train/train_bench.h"

namespace nerp {
namespace {

namespace fs = std::filesystem;

class TrainBenchTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("nerp-train-bench-test-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    Config cfg = Config::parse(
        "seed: 5\nproblems: 4\nscene: {num_objects: 3}\n"
        "datagen: {problems_per_shard: 2, points_per_object: 16, render_scale: 0.125}\n",
        "test.yaml");
    sim::DatagenRunOptions run;
    run.out_dir = dir_.string();
    run.progress_bar = false;
    sim::run_datagen(sim::DatagenParams::from_config(cfg), run);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static train::TrainBenchOptions options() {
    train::TrainBenchOptions o;
    o.data = dir_.string();
    o.batch = 4;
    o.steps = 2;
    o.warmup = 1;
    o.threads = 1;
    o.show_progress = false;
    return o;
  }

  static fs::path dir_;
};
fs::path TrainBenchTest::dir_;

TEST_F(TrainBenchTest, TimesRealSamplesNextToTheSyntheticStep) {
  const auto o = options();
  const auto r = train::bench_train(o);
  EXPECT_EQ(r.dataset_problems, 4);
  EXPECT_EQ(r.problems, 4);
  EXPECT_EQ(r.objects, 3);
  EXPECT_EQ(r.synthetic_objects, 3);
  EXPECT_GE(r.stats.samples, o.batch);
  EXPECT_GE(r.mean_nodes, 1.0);
  EXPECT_LE(r.mean_nodes, 3.0);
  EXPECT_GT(r.median_ms, 0);
  EXPECT_LE(r.min_ms, r.median_ms);
  EXPECT_GE(r.max_ms, r.median_ms);
  EXPECT_GT(r.synthetic_ms, 0);
  EXPECT_GT(r.pair_ratio, 0);
  EXPECT_GT(r.synthetic_gflops, 0);
  EXPECT_GT(r.gemm_peak_gflops, 0);
  EXPECT_NEAR(r.graphs_per_s, o.batch / (r.median_ms / 1000), 1e-6 * r.graphs_per_s);
  // All problems loaded: the epoch is ceil(samples / batch) steps.
  EXPECT_NEAR(r.epoch_s, std::ceil(r.stats.samples / 4.0) * r.median_ms / 1000, 1e-9);
  EXPECT_GT(r.peak_rss, 0);
  const std::string text = train::format_report(o, r);
  EXPECT_NE(text.find("dataset/synth."), std::string::npos) << text;
  EXPECT_NE(text.find("GEMM peak"), std::string::npos) << text;

  // Half the problems, extrapolated to the whole dataset; feature alignment works on them too.
  auto half = o;
  half.problems = 2;
  half.samples.alignment = train::SampleAlignment::kFeatures;
  const auto h = train::bench_train(half);
  EXPECT_EQ(h.problems, 2);
  EXPECT_LE(h.stats.samples, r.stats.samples);
}

TEST_F(TrainBenchTest, RejectsBadOptions) {
  auto o = options();
  o.batch = 4096;  // more than the samples of 4 problems
  try {
    train::bench_train(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fewer than one batch"), std::string::npos) << e.what();
  }
  o = options();
  o.steps = 0;
  EXPECT_THROW(train::bench_train(o), Error);
  o = options();
  o.data = (dir_ / "missing").string();
  EXPECT_THROW(train::bench_train(o), Error);
}

}  // namespace
}  // namespace nerp

// curves.png (train/curve_plot.h): log-scale loss axes with labelled ticks, linear metric axes.
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/rng.h"
#include "train/curve_plot.h"

namespace nerp {
namespace {

namespace fs = std::filesystem;

void expect_ticks(const std::vector<double>& got, const std::vector<double>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-12 * want[i]);
}

TEST(CurvePlot, LogTicksAreOneTwoFiveStepsOrPowersOfTen) {
  expect_ticks(train::log_axis_ticks(0.013, 2.1), {0.02, 0.05, 0.1, 0.2, 0.5, 1, 2});
  expect_ticks(train::log_axis_ticks(1e-4, 10), {1e-4, 1e-3, 1e-2, 0.1, 1, 10});
  expect_ticks(train::log_axis_ticks(0.25, 0.9), {0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9});
  // Twelve decades: every other power of ten.
  expect_ticks(train::log_axis_ticks(1e-9, 1e3), {1e-9, 1e-7, 1e-5, 1e-3, 1e-1, 10, 1e3});
  // No digit step inside: the range's ends and log-even values between.
  const auto narrow = train::log_axis_ticks(0.31, 0.33);
  ASSERT_EQ(narrow.size(), 5u);
  EXPECT_DOUBLE_EQ(narrow.front(), 0.31);
  EXPECT_NEAR(narrow.back(), 0.33, 1e-15);
  EXPECT_THROW(train::log_axis_ticks(0, 1), Error);
  EXPECT_THROW(train::log_axis_ticks(2, 1), Error);
}

TEST(CurvePlot, LogTicksLieInTheRangeAscending) {
  Rng rng(3);
  for (int trial = 0; trial < 500; ++trial) {
    const double lo = std::pow(10.0, rng.uniform(-8, 3));
    const double hi = lo * std::pow(10.0, rng.uniform(0.001, 10));
    const auto t = train::log_axis_ticks(lo, hi);
    ASSERT_GE(t.size(), 2u) << lo << " " << hi;
    ASSERT_LE(t.size(), 7u) << lo << " " << hi;
    for (std::size_t i = 0; i < t.size(); ++i) {
      EXPECT_GE(t[i], lo * (1 - 1e-9));
      EXPECT_LE(t[i], hi * (1 + 1e-9));
      if (i > 0) {
        EXPECT_GT(t[i], t[i - 1]);
      }
    }
  }
}

// Width and height from a PNG's IHDR chunk.
std::pair<int, int> png_size(const std::string& path) {
  const std::string b = read_file(path);
  EXPECT_GE(b.size(), 24u);
  EXPECT_EQ(b.substr(1, 3), "PNG");
  auto be32 = [&](std::size_t o) {
    return (static_cast<unsigned char>(b[o]) << 24) | (static_cast<unsigned char>(b[o + 1]) << 16) |
           (static_cast<unsigned char>(b[o + 2]) << 8) | static_cast<unsigned char>(b[o + 3]);
  };
  return {static_cast<int>(be32(16)), static_cast<int>(be32(20))};
}

TEST(CurvePlot, DrawsLossesOnLogAxes) {
  const fs::path dir =
      fs::temp_directory_path() / ("nerp-curve-plot-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string csv = (dir / "metrics.csv").string();
  // Losses over three decades; one row's goal loss is 0 (no logarithm: left out, not a crash).
  atomic_write(csv,
               "step,epoch,loss,selector_loss,delta_loss,goal_loss,val_loss,val_selector_top1,"
               "val_delta_error_goal,val_delta_error_storage,val_goal_auc,lr,graphs_per_s\n"
               "50,0,2.5,0.7,0.3,0.69,,,,,,0.01,900\n"
               "100,0,0.9,0.4,0.1,0,1.0,0.6,0.08,0.1,0.7,0.01,900\n"
               "150,0,0.05,0.01,0.02,0.003,0.06,0.95,0.01,0.02,0.99,0.01,900\n");
  const std::string png = (dir / "curves.png").string();
  train::plot_training_curves(csv, png);
  EXPECT_EQ(png_size(png), std::make_pair(1120, 640));
  // The log flag changes the picture; the linear drawing of the same panel differs.
  const std::vector<train::CurveSeries> loss{{"train", "loss", 0}};
  const std::string log_png = (dir / "log.png").string(), lin_png = (dir / "lin.png").string();
  train::plot_curve_panels(csv, log_png, {{"loss", loss, true}});
  train::plot_curve_panels(csv, lin_png, {{"loss", loss, false}});
  EXPECT_NE(read_file(log_png), read_file(lin_png));
  EXPECT_THROW(train::plot_training_curves((dir / "missing.csv").string(), png), Error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace nerp

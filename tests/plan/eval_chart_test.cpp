// results.png (plan/eval_chart.h): bar geometry follows the summary's numbers, the paper's
// diamond sits at its success rate, and the PNG written has the layout's size.
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/atomic_file.h"
#include "core/error.h"
#include "plan/eval_chart.h"

namespace nerp::plan {
namespace {

namespace fs = std::filesystem;

EpisodeRecord rec(const std::string& method, std::uint64_t seed, std::int64_t problem, bool ok) {
  EpisodeRecord r;
  r.problem_set = "objects-5";
  r.method = method;
  r.seed = seed;
  r.problem = problem;
  r.objects = 5;
  r.thresholds = {0.005, 0.01};
  r.success = {static_cast<std::uint8_t>(ok), static_cast<std::uint8_t>(ok)};
  r.actions = 5;
  r.final_error = ok ? 0.001 : 0.1;
  r.decision_seconds = {0.1};
  return r;
}

// expert: 2/2 in seed 1 and 1/2 in seed 2 (75 ± 35.36); nerp: 1/2 in both (50 ± 0);
// random: no records.
EvalSummary summary() {
  const std::vector<EpisodeRecord> r{rec("expert", 1, 0, true), rec("expert", 1, 1, true),
                                     rec("expert", 2, 0, true), rec("expert", 2, 1, false),
                                     rec("nerp", 1, 0, true),   rec("nerp", 1, 1, false),
                                     rec("nerp", 2, 0, false),  rec("nerp", 2, 1, true)};
  return summarize(r,
                   {{"objects-5", "expert", "Model-based expert", "expert"},
                    {"objects-5", "nerp", "NeRP (ours)", "nerp"},
                    {"objects-5", "random", "A much longer label for the random row", ""}},
                   {0.005, 0.01}, 0, "table1", "Chart test");
}

// Width and height from a PNG's IHDR chunk (big-endian at bytes 16 and 20).
std::pair<int, int> png_size(const std::string& path) {
  const std::string b = read_file(path);
  EXPECT_GE(b.size(), 24u);
  EXPECT_EQ(b.substr(1, 3), "PNG");
  auto be32 = [&](std::size_t o) {
    int v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(b[o + i]);
    return v;
  };
  return {be32(16), be32(20)};
}

TEST(EvalChart, BarsEndAtTheSuccessRateAndThePaperDiamondAtThePapers) {
  const ChartLayout l = results_chart_layout(summary());
  ASSERT_EQ(l.bars.size(), 3u);
  EXPECT_GT(l.plot_right, l.plot_left);
  EXPECT_EQ(l.x_of(0), l.plot_left);
  EXPECT_EQ(l.x_of(100), l.plot_right);
  EXPECT_EQ(l.x_of(150), l.plot_right);  // clamped
  EXPECT_EQ(l.x_of(-5), l.plot_left);
  const ChartBar& e = l.bars[0];
  EXPECT_EQ(e.label, "Model-based expert");
  EXPECT_EQ(e.episodes, 4);
  EXPECT_NEAR(e.percent, 75.0, 1e-9);
  EXPECT_NEAR(e.std_percent, 35.355339, 1e-5);  // sample std of 100 and 50
  EXPECT_EQ(e.end_x, l.x_of(75.0));
  ASSERT_TRUE(e.paper_x.has_value());
  EXPECT_EQ(*e.paper_x, l.x_of(90.67));  // the paper's expert in Table I
  const ChartBar& n = l.bars[1];
  EXPECT_NEAR(n.percent, 50.0, 1e-9);
  EXPECT_EQ(n.std_percent, 0.0);
  EXPECT_EQ(*n.paper_x, l.x_of(94.56));
  EXPECT_LT(n.end_x, e.end_x);
  // No records: no bar; no paper key: no diamond.
  EXPECT_EQ(l.bars[2].episodes, 0);
  EXPECT_FALSE(l.bars[2].paper_x.has_value());
  // Rows top to bottom, inside the picture; the labels fit left of the axis.
  EXPECT_LT(l.bars[0].centre_y, l.bars[1].centre_y);
  EXPECT_LT(l.bars[1].centre_y, l.bars[2].centre_y);
  EXPECT_LT(l.bars[2].centre_y + l.bar_height / 2, l.height);
  EXPECT_LT(l.plot_right, l.width);
  EXPECT_GT(l.plot_left, results_chart_layout(EvalSummary{}).plot_left);  // the long label
}

TEST(EvalChart, WritesAPngOfTheLayoutsSizeAndNamesAnUnwritablePath) {
  const fs::path dir = fs::temp_directory_path() / ("nerp_chart_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const EvalSummary s = summary();
  const std::string png = (dir / "results.png").string();
  write_results_chart(s, png);
  const ChartLayout l = results_chart_layout(s);
  EXPECT_EQ(png_size(png), std::make_pair(l.width, l.height));
  // An empty summary still makes a picture (title and axis).
  write_results_chart(EvalSummary{}, png);
  EXPECT_EQ(png_size(png).second, results_chart_layout(EvalSummary{}).height);
  try {
    write_results_chart(s, (dir / "missing" / "results.png").string());
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing/results.png"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace nerp::plan

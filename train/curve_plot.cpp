#include "train/curve_plot.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace nerp::train {
namespace {

struct Series {
  std::string name;
  cv::Scalar colour;
  std::vector<std::pair<double, double>> points;  // (step, value)
};

// Columns by header name; empty cells (no validation at that step) are skipped.
std::map<std::string, std::vector<std::pair<double, double>>> read_columns(
    const std::string& path) {
  std::ifstream in(path);
  NERP_CHECK(in.good(), path + ": cannot open");
  std::string line;
  NERP_CHECK(static_cast<bool>(std::getline(in, line)), path + ": empty file, expected a header");
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  NERP_CHECK(!names.empty() && names[0] == "step", path + ": first column must be 'step'");
  std::map<std::string, std::vector<std::pair<double, double>>> cols;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::vector<std::string> cells;
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    if (cells.empty()) continue;
    const double step = std::strtod(cells[0].c_str(), nullptr);
    for (std::size_t k = 1; k < std::min(cells.size(), names.size()); ++k)
      if (!cells[k].empty())
        cols[names[k]].push_back({step, std::strtod(cells[k].c_str(), nullptr)});
  }
  return cols;
}

std::string tick_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

void draw_panel(cv::Mat& img, cv::Rect area, const std::string& title,
                const std::vector<Series>& series) {
  const cv::Scalar ink(40, 40, 40), grid(220, 220, 220);
  const int left = 60, right = 10, top = 28, bottom = 30;
  const cv::Rect plot(area.x + left, area.y + top, area.width - left - right,
                      area.height - top - bottom);
  cv::putText(img, title, {area.x + left, area.y + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1,
              cv::LINE_AA);
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series)
    for (auto [x, y] : s.points) {
      if (!std::isfinite(y)) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  cv::rectangle(img, plot, ink, 1);
  if (!(x1 >= x0)) {
    cv::putText(img, "no data yet", {plot.x + 10, plot.y + plot.height / 2},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
    return;
  }
  if (x1 == x0) x1 = x0 + 1;
  if (y1 == y0) y1 = y0 + 1e-6 + std::abs(y0) * 0.1;
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  auto to_px = [&](double x, double y) {
    return cv::Point(plot.x + static_cast<int>((x - x0) / (x1 - x0) * plot.width),
                     plot.y + plot.height - static_cast<int>((y - y0) / (y1 - y0) * plot.height));
  };
  for (int i = 0; i <= 4; ++i) {
    const double y = y0 + (y1 - y0) * i / 4.0;
    const cv::Point p = to_px(x0, y);
    cv::line(img, {plot.x + 1, p.y}, {plot.x + plot.width - 1, p.y}, grid, 1);
    cv::putText(img, tick_label(y), {area.x + 4, p.y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.35, ink, 1,
                cv::LINE_AA);
  }
  cv::putText(img, "step " + tick_label(x0), {plot.x, plot.y + plot.height + 16},
              cv::FONT_HERSHEY_SIMPLEX, 0.35, ink, 1, cv::LINE_AA);
  cv::putText(img, tick_label(x1), {plot.x + plot.width - 40, plot.y + plot.height + 16},
              cv::FONT_HERSHEY_SIMPLEX, 0.35, ink, 1, cv::LINE_AA);
  int legend_y = plot.y + 14;
  for (const auto& s : series) {
    for (std::size_t i = 1; i < s.points.size(); ++i)
      cv::line(img, to_px(s.points[i - 1].first, s.points[i - 1].second),
               to_px(s.points[i].first, s.points[i].second), s.colour, 2, cv::LINE_AA);
    if (s.points.size() == 1)
      cv::circle(img, to_px(s.points[0].first, s.points[0].second), 3, s.colour, -1);
    cv::line(img, {plot.x + plot.width - 150, legend_y - 4},
             {plot.x + plot.width - 130, legend_y - 4}, s.colour, 2);
    cv::putText(img, s.name, {plot.x + plot.width - 125, legend_y}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                ink, 1, cv::LINE_AA);
    legend_y += 16;
  }
}

}  // namespace

void plot_training_curves(const std::string& metrics_csv, const std::string& png_path) {
  auto cols = read_columns(metrics_csv);
  const cv::Scalar blue(180, 90, 30), orange(20, 130, 240), green(60, 160, 60), red(50, 50, 200);
  const int w = 560, h = 320;
  cv::Mat img(2 * h, 2 * w, CV_8UC3, cv::Scalar(255, 255, 255));
  draw_panel(img, {0, 0, w, h}, "joint loss (eq. 9)",
             {{"train", blue, cols["loss"]}, {"validation", orange, cols["val_loss"]}});
  draw_panel(img, {w, 0, w, h}, "train loss per head",
             {{"selector (BCE)", blue, cols["selector_loss"]},
              {"delta (L2, m)", orange, cols["delta_loss"]},
              {"goal (BCE)", green, cols["goal_loss"]}});
  draw_panel(img, {0, h, w, h}, "validation: selector top-1, goal AUC",
             {{"selector top-1", blue, cols["val_selector_top1"]},
              {"goal ROC AUC", green, cols["val_goal_auc"]}});
  draw_panel(img, {w, h, w, h}, "validation: delta error (m)",
             {{"goal moves", blue, cols["val_delta_error_goal"]},
              {"storage moves", red, cols["val_delta_error_storage"]}});
  // Through a temp file and rename, like every other output.
  const std::string tmp = png_path + ".tmp.png";
  NERP_CHECK(cv::imwrite(tmp, img), png_path + ": cannot write PNG");
  NERP_CHECK(std::rename(tmp.c_str(), png_path.c_str()) == 0, png_path + ": cannot rename");
}

}  // namespace nerp::train

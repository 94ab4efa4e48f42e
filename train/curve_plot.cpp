#include "train/curve_plot.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/png.h"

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

// Evenly spaced ticks of a linear axis (the range's ends and three between).
std::vector<double> linear_ticks(double lo, double hi) {
  std::vector<double> t;
  for (int i = 0; i <= 4; ++i) t.push_back(lo + (hi - lo) * i / 4.0);
  return t;
}

// log_y: values are drawn at log10(value), and values <= 0 (which have none) are left out.
void draw_panel(cv::Mat& img, cv::Rect area, const std::string& title,
                const std::vector<Series>& series, bool log_y) {
  const cv::Scalar ink(40, 40, 40), grid(220, 220, 220);
  const int left = 60, right = 10, top = 28, bottom = 30;
  const cv::Rect plot(area.x + left, area.y + top, area.width - left - right,
                      area.height - top - bottom);
  cv::putText(img, title + (log_y ? " (log scale)" : ""), {area.x + left, area.y + 18},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
  auto drawable = [&](double y) { return std::isfinite(y) && (!log_y || y > 0); };
  auto axis = [&](double y) { return log_y ? std::log10(y) : y; };  // value -> axis coordinate
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series)
    for (auto [x, y] : s.points) {
      if (!drawable(y)) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, axis(y));
      y1 = std::max(y1, axis(y));
    }
  cv::rectangle(img, plot, ink, 1);
  if (!(x1 >= x0)) {
    cv::putText(img, "no data yet", {plot.x + 10, plot.y + plot.height / 2},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
    return;
  }
  if (x1 == x0) x1 = x0 + 1;
  if (y1 == y0) y1 = y0 + (log_y ? 0.1 : 1e-6 + std::abs(y0) * 0.1);
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  auto to_px = [&](double x, double a) {  // a: axis coordinate
    return cv::Point(plot.x + static_cast<int>((x - x0) / (x1 - x0) * plot.width),
                     plot.y + plot.height - static_cast<int>((a - y0) / (y1 - y0) * plot.height));
  };
  const std::vector<double> ticks =
      log_y ? log_axis_ticks(std::pow(10.0, y0), std::pow(10.0, y1)) : linear_ticks(y0, y1);
  for (double v : ticks) {
    const cv::Point p = to_px(x0, axis(v));
    cv::line(img, {plot.x + 1, p.y}, {plot.x + plot.width - 1, p.y}, grid, 1);
    cv::putText(img, tick_label(v), {area.x + 4, p.y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.35, ink, 1,
                cv::LINE_AA);
  }
  cv::putText(img, "step " + tick_label(x0), {plot.x, plot.y + plot.height + 16},
              cv::FONT_HERSHEY_SIMPLEX, 0.35, ink, 1, cv::LINE_AA);
  cv::putText(img, tick_label(x1), {plot.x + plot.width - 40, plot.y + plot.height + 16},
              cv::FONT_HERSHEY_SIMPLEX, 0.35, ink, 1, cv::LINE_AA);
  int legend_y = plot.y + 14;
  for (const auto& s : series) {
    std::vector<cv::Point> px;  // the drawable points; a gap (e.g. a zero loss) is bridged
    for (auto [x, y] : s.points)
      if (drawable(y)) px.push_back(to_px(x, axis(y)));
    for (std::size_t i = 1; i < px.size(); ++i)
      cv::line(img, px[i - 1], px[i], s.colour, 2, cv::LINE_AA);
    if (px.size() == 1) cv::circle(img, px[0], 3, s.colour, -1);
    cv::line(img, {plot.x + plot.width - 150, legend_y - 4},
             {plot.x + plot.width - 130, legend_y - 4}, s.colour, 2);
    cv::putText(img, s.name, {plot.x + plot.width - 125, legend_y}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                ink, 1, cv::LINE_AA);
    legend_y += 16;
  }
}

}  // namespace

std::vector<double> log_axis_ticks(double lo, double hi) {
  NERP_CHECK(
      lo > 0 && hi >= lo && std::isfinite(hi),
      "log_axis_ticks: expected 0 < lo <= hi, got " + tick_label(lo) + ", " + tick_label(hi));
  const int k0 = static_cast<int>(std::floor(std::log10(lo))) - 1;
  const int k1 = static_cast<int>(std::ceil(std::log10(hi))) + 1;
  auto steps = [&](const std::vector<double>& mantissas) {
    std::vector<double> out;
    for (int k = k0; k <= k1; ++k)
      for (double m : mantissas) {
        const double v = m * std::pow(10.0, k);
        if (v >= lo * (1 - 1e-12) && v <= hi * (1 + 1e-12)) out.push_back(v);
      }
    return out;
  };
  constexpr std::size_t kMost = 7;  // labelled lines that still fit a panel's height
  // The densest of: every digit, 1-2-5, powers of ten, that fits.
  for (const std::vector<double>& m : {std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9},
                                       std::vector<double>{1, 2, 5}, std::vector<double>{1}}) {
    std::vector<double> out = steps(m);
    if (out.size() > kMost && m.size() > 1) continue;
    while (out.size() > kMost) {  // many decades: every other power of ten
      std::vector<double> half;
      for (std::size_t i = 0; i < out.size(); i += 2) half.push_back(out[i]);
      out.swap(half);
    }
    if (out.size() >= 2) return out;
    break;  // a sparser set has even fewer
  }
  // Inside one digit step: log-evenly spaced, as a linear axis would be.
  std::vector<double> out;
  for (int i = 0; i <= 4; ++i) out.push_back(lo * std::pow(hi / lo, i / 4.0));
  return out;
}

void plot_curve_panels(const std::string& metrics_csv, const std::string& png_path,
                       const std::vector<CurvePanel>& panels) {
  NERP_CHECK(panels.size() <= 4,
             png_path + ": at most 4 panels, got " + std::to_string(panels.size()));
  auto cols = read_columns(metrics_csv);
  const cv::Scalar palette[4] = {{180, 90, 30}, {20, 130, 240}, {60, 160, 60}, {50, 50, 200}};
  const int w = 560, h = 320;
  cv::Mat img(2 * h, 2 * w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (std::size_t p = 0; p < panels.size(); ++p) {
    std::vector<Series> series;
    for (const auto& s : panels[p].series)
      series.push_back({s.label, palette[static_cast<std::size_t>(s.colour) % 4], cols[s.column]});
    const int x = static_cast<int>(p % 2) * w, y = static_cast<int>(p / 2) * h;
    draw_panel(img, {x, y, w, h}, panels[p].title, series, panels[p].log_y);
  }
  write_png(png_path, img.data, img.rows, img.cols, img.channels(), img.step);
}

void plot_training_curves(const std::string& metrics_csv, const std::string& png_path) {
  plot_curve_panels(
      metrics_csv, png_path,
      {{"joint loss (eq. 9)", {{"train", "loss", 0}, {"validation", "val_loss", 1}}, true},
       {"train loss per head",
        {{"selector (BCE)", "selector_loss", 0},
         {"delta (L2, m)", "delta_loss", 1},
         {"goal (BCE)", "goal_loss", 2}},
        true},
       {"validation: selector top-1, goal AUC",
        {{"selector top-1", "val_selector_top1", 0}, {"goal ROC AUC", "val_goal_auc", 2}}},
       {"validation: delta error (m)",
        {{"goal moves", "val_delta_error_goal", 0},
         {"storage moves", "val_delta_error_storage", 3}}}});
}

}  // namespace nerp::train

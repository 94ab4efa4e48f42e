#include "plan/eval_chart.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/png.h"

namespace nerp::plan {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kScale = 0.45;
constexpr int kTop = 56, kBottom = 52, kRow = 34, kBar = 20, kMargin = 14;
constexpr int kPlotWidth = 520, kValueWidth = 150;  // value text to the right of 100%

int text_width(const std::string& s) {
  int base = 0;
  return cv::getTextSize(s, kFont, kScale, 1, &base).width;
}

std::string fmt2(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

void text(cv::Mat& img, const std::string& s, cv::Point at, cv::Scalar colour = {20, 20, 20},
          double scale = kScale) {
  cv::putText(img, s, at, kFont, scale, colour, 1, cv::LINE_AA);
}

}  // namespace

int ChartLayout::x_of(double percent) const {
  const double p = std::clamp(percent, 0.0, 100.0);
  return plot_left + static_cast<int>(std::lround(p / 100.0 * (plot_right - plot_left)));
}

ChartLayout results_chart_layout(const EvalSummary& s) {
  ChartLayout l;
  int label_w = 0;
  for (const ResultRow& r : s.rows) label_w = std::max(label_w, text_width(r.spec.label));
  l.plot_left = kMargin + label_w + kMargin;
  l.plot_right = l.plot_left + kPlotWidth;
  l.width = l.plot_right + kValueWidth;
  l.bar_height = kBar;
  l.height = kTop + kRow * static_cast<int>(s.rows.size()) + kBottom;
  const auto P = static_cast<std::size_t>(s.primary);
  for (std::size_t i = 0; i < s.rows.size(); ++i) {
    const ResultRow& r = s.rows[i];
    ChartBar b;
    b.label = r.spec.label;
    b.episodes = r.episodes;
    if (P < r.success_rate.size() && r.success_rate[P].n > 0) {
      b.percent = 100.0 * r.success_rate[P].mean;
      b.std_percent = 100.0 * r.success_rate[P].std;
    } else {
      b.episodes = 0;  // nothing to draw: no seed had an episode
    }
    b.centre_y = kTop + kRow * static_cast<int>(i) + kRow / 2;
    b.end_x = l.x_of(b.percent);
    if (r.paper) b.paper_x = l.x_of(r.paper->success_mean);
    l.bars.push_back(b);
  }
  return l;
}

void write_results_chart(const EvalSummary& s, const std::string& png_path) {
  const ChartLayout l = results_chart_layout(s);
  cv::Mat img(l.height, l.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar ink(20, 20, 20), grid(225, 225, 225), bar(200, 130, 40), whisker(90, 50, 10);
  const auto P = static_cast<std::size_t>(s.primary);
  char radius[32] = "?";
  if (P < s.thresholds.size())
    std::snprintf(radius, sizeof radius, "%g mm", 1000.0 * s.thresholds[P]);
  text(img, s.title, {kMargin, 22}, ink, 0.55);
  text(img,
       std::string("success at ") + radius +
           " (%), mean over seeds with their std; black: the paper",
       {kMargin, 42}, {90, 90, 90});
  const int y0 = kTop - 4, y1 = l.height - kBottom + 4;
  for (int t = 0; t <= 100; t += 10) {  // grid and axis labels
    const int x = l.x_of(t);
    cv::line(img, {x, y0}, {x, y1}, t == 0 ? ink : grid, 1);
    const std::string v = std::to_string(t);
    text(img, v, {x - text_width(v) / 2, y1 + 18});
  }
  for (std::size_t i = 0; i < l.bars.size(); ++i) {
    const ChartBar& b = l.bars[i];
    const int top = b.centre_y - l.bar_height / 2;
    text(img, b.label, {l.plot_left - kMargin - text_width(b.label), b.centre_y + 5});
    if (b.episodes == 0) {
      text(img, "no episodes", {l.plot_left + 6, b.centre_y + 5}, {120, 120, 120});
    } else {
      if (b.end_x > l.plot_left)
        cv::rectangle(img, cv::Rect(l.plot_left, top, b.end_x - l.plot_left, l.bar_height), bar,
                      cv::FILLED);
      if (b.std_percent > 0) {
        const int lo = l.x_of(b.percent - b.std_percent), hi = l.x_of(b.percent + b.std_percent);
        cv::line(img, {lo, b.centre_y}, {hi, b.centre_y}, whisker, 2);
        cv::line(img, {lo, top + 4}, {lo, top + l.bar_height - 4}, whisker, 2);
        cv::line(img, {hi, top + 4}, {hi, top + l.bar_height - 4}, whisker, 2);
      }
      text(img, fmt2(b.percent) + " +- " + fmt2(b.std_percent), {l.plot_right + 8, b.centre_y + 5});
    }
    if (b.paper_x) {
      const ResultRow& r = s.rows[i];  // bars are the rows, in order
      const int lo = l.x_of(r.paper->success_mean - r.paper->success_std),
                hi = l.x_of(r.paper->success_mean + r.paper->success_std);
      cv::line(img, {lo, top - 3}, {hi, top - 3}, ink, 1);
      const int x = *b.paper_x, y = top - 3;
      const std::vector<cv::Point> diamond{{x, y - 5}, {x + 5, y}, {x, y + 5}, {x - 5, y}};
      cv::fillConvexPoly(img, diamond, ink, cv::LINE_AA);
    }
  }
  write_png(png_path, img.data, img.rows, img.cols, img.channels(), img.step);
}

}  // namespace nerp::plan

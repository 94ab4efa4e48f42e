#pragma once
// Training curves as a PNG, redrawn from metrics.csv whenever the trainer validates.
#include <string>
#include <vector>

namespace nerp::train {

// Reads a metrics.csv written by train_core and draws four panels: total loss (train and
// validation) and per-head train losses on log-scale y axes (losses fall over decades), then
// validation selector top-1 and goal AUC, and validation δ errors on linear axes. Throws
// nerp::Error naming the file if it cannot be read or written.
void plot_training_curves(const std::string& metrics_csv, const std::string& png_path);

// One line of a panel: the metrics.csv column `column`, drawn in palette colour `colour`
// (0 blue, 1 orange, 2 green, 3 red).
struct CurveSeries {
  std::string label, column;
  int colour = 0;
};
struct CurvePanel {
  std::string title;
  std::vector<CurveSeries> series;
  bool log_y = false;  // log-scale y axis (values <= 0 are not drawn)
};
// Any training loop's curves: up to four panels in a 2 x 2 grid, from the columns of a
// metrics.csv whose first column is "step". Throws nerp::Error naming the file if it cannot be
// read or written, or if there are more than four panels.
void plot_curve_panels(const std::string& metrics_csv, const std::string& png_path,
                       const std::vector<CurvePanel>& panels);

// The labelled values of a log-scale axis over [lo, hi], ascending, at least two: 1-2-5 steps
// per decade (every digit on a narrow range, powers of ten on a wide one, thinned to about six),
// or log-evenly spaced values when no such step falls inside.
//   requires: 0 < lo <= hi, finite (throws nerp::Error otherwise).
std::vector<double> log_axis_ticks(double lo, double hi);

}  // namespace nerp::train

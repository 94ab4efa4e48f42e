#pragma once
// results.png: an evaluation's success rates at the primary radius as one horizontal bar per
// result row (mean over the seeds, the seeds' std as a whisker), with the paper's number as a
// black diamond and its ± as a thin line where the paper has the row. The tables are read for
// exact numbers; the chart is for seeing at a glance which rows are above or below the paper.
#include <optional>
#include <string>
#include <vector>

#include "plan/eval_tables.h"

namespace nerp::plan {

// Pixel geometry of the chart, computed from the summary alone (the drawing follows it).
struct ChartBar {
  std::string label;           // the row's label
  int episodes = 0;            // 0: no bar, "no episodes" is written instead
  double percent = 0;          // success at the primary radius, mean over seeds, in [0, 100]
  double std_percent = 0;      // over the seeds
  int centre_y = 0;            // the bar's vertical centre
  int end_x = 0;               // where the bar ends: x_of(percent)
  std::optional<int> paper_x;  // x_of(the paper's success) when the paper has the row
};
struct ChartLayout {
  int width = 0, height = 0;
  int plot_left = 0, plot_right = 0;  // x of 0% and of 100%
  int bar_height = 0;
  std::vector<ChartBar> bars;  // one per summary row, top to bottom in row order
  // The x pixel of a success rate in percent (clamped to [0, 100]).
  int x_of(double percent) const;
};

// requires: nothing (a summary without rows gives a chart with a title and an empty axis).
ChartLayout results_chart_layout(const EvalSummary& s);

// Draws the chart and writes it as PNG through a temporary file and rename.
// Throws nerp::Error naming the path when it cannot be written.
void write_results_chart(const EvalSummary& s, const std::string& png_path);

}  // namespace nerp::plan

#pragma once
// Training curves as a PNG, redrawn from metrics.csv whenever the trainer validates.
#include <string>

namespace nerp::train {

// Reads a metrics.csv written by train_core and draws four panels: total loss (train and
// validation), per-head train losses, validation selector top-1 and goal AUC, validation δ
// errors. Throws nerp::Error naming the file if it cannot be read or written.
void plot_training_curves(const std::string& metrics_csv, const std::string& png_path);

}  // namespace nerp::train

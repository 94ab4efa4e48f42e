#pragma once
// `nerp bench datagen`: how fast datagen runs here (rays/s, views/s, problems/s with J workers,
// the projected time of the full dataset), its peak memory and bytes per problem, and what the
// lower datagen resolution costs in accuracy (object-cloud centroids against full resolution).
#include <string>

#include "sim/datagen_params.h"

namespace nerp::sim {

struct DatagenBenchOptions {
  int problems = 24;         // problems generated end to end (HDF5 shards included)
  int jobs = 2;              // worker threads for that run
  int views = 20;            // single-thread render timing: views at datagen and at full resolution
  int accuracy_scenes = 10;  // scenes compared at datagen vs full resolution
};

struct DatagenBenchResult {
  int width = 0, height = 0, full_width = 0, full_height = 0;
  double rays_per_s = 0;        // one thread, datagen resolution
  double views_per_s = 0;       // one thread, datagen resolution
  double full_views_per_s = 0;  // one thread, full resolution
  double problems_per_s = 0;    // J workers, sampling + expert + views + shards
  double seconds_per_problem_per_worker = 0;
  double projected_s = 0;  // for params.problems at this rate
  double views_per_problem = 0;
  double bytes_per_problem = 0;
  double peak_rss_mib = 0;  // of this process (getrusage)
  // Object-cloud centroid differences over accuracy_scenes initial views (millimetres).
  double centroid_shift_resolution_mm = 0;  // datagen vs full resolution, all visible points
  double centroid_shift_resample_mm = 0;    // points_per_object resample vs all points
  double max_centroid_shift_resolution_mm = 0;
};

// requires: params valid; options positive. Writes its shards into a temporary folder that it
// removes.
DatagenBenchResult bench_datagen(const DatagenParams& params, const DatagenBenchOptions& opts);
std::string format_report(const DatagenParams& params, const DatagenBenchOptions& opts,
                          const DatagenBenchResult& r);

}  // namespace nerp::sim

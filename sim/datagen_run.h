#pragma once
// `nerp datagen`'s engine: generates every problem of a datagen config into a dataset folder,
// shard by shard, on several worker threads, resumably.
//
// Determinism: shard s holds problems [s * problems_per_shard, ...) and problem i depends only
// on Rng(seed).split(i), so a shard's bytes do not depend on the number of workers or on which
// worker wrote it. Each worker owns its Bullet worlds (Debian's Bullet is not thread-safe).
//
// Resume: a shard is written to "<file>.tmp", hashed, renamed, and then recorded in
// progress.json (atomically). A rerun with the same config and seed keeps every recorded shard
// whose file is present with the recorded size and redoes the rest; half-written .tmp files are
// discarded. When all shards exist, manifest.json is written and progress.json removed.
#include <cstdint>
#include <string>

#include "sim/datagen_params.h"
#include "sim/dataset_manifest.h"

namespace nerp::sim {

struct DatagenRunOptions {
  std::string out_dir;
  int jobs = 1;             // worker threads, >= 1
  std::string config_dump;  // the resolved config (Config::dump()), recorded in the manifest
  bool progress_bar = true;
};

struct DatagenReport {
  DatasetManifest manifest;  // the final manifest, or the progress so far when interrupted
  bool interrupted = false;  // stopped by Ctrl-C / SIGTERM; rerun the same command to resume
  std::int64_t shards_reused = 0, shards_made = 0;
  std::int64_t problems_attempted = 0;  // by this run (skips included)
  std::int64_t views_rendered = 0, rays_cast = 0;
  double seconds = 0;
};

// Writes the dataset into opts.out_dir (created if needed; nothing is written elsewhere).
//   requires: params valid (DatagenParams::from_config); opts.jobs >= 1.
//   ensures:  unless interrupted, out_dir holds num_shards() shards and manifest.json.
//   throws:   nerp::Error when out_dir holds a run of another config or seed, or on I/O errors.
DatagenReport run_datagen(const DatagenParams& params, const DatagenRunOptions& opts);

// "shard-00012.h5"
std::string shard_file_name(std::int64_t shard);

}  // namespace nerp::sim

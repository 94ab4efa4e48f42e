#pragma once
// manifest.json of a nerp dataset folder: what was asked for, what was written, and a SHA-256 of
// every shard file. The same structure, with only the finished shards and complete = false, is
// datagen's progress file (progress.json), from which an interrupted run resumes.
#include <cstdint>
#include <string>
#include <vector>

#include "sim/camera.h"

namespace nerp::sim {

struct ShardEntry {
  std::string file;  // name inside the dataset folder, e.g. "shard-00003.h5"
  std::int64_t shard = 0;
  std::int64_t first_problem = 0, end_problem = 0;  // generator indices [first, end)
  std::int64_t written = 0;                         // problems stored
  std::int64_t skipped = 0;                         // indices the sampler could not make
  std::int64_t successes = 0;                       // stored problems the expert solved
  std::int64_t bytes = 0;                           // file size
  std::string sha256;                               // of the file's bytes, 64 hex digits
};

struct DatasetManifest {
  std::string format;  // kDatasetFormat
  std::string nerp_version;
  std::uint64_t seed = 0;
  std::string config;  // the resolved datagen config (Config::dump(), YAML)
  std::int64_t problems_requested = 0;
  std::int64_t problems_per_shard = 0;
  std::int64_t num_shards = 0;
  int points_per_object = 0;
  int num_objects = 0;
  CameraIntrinsics camera;         // as rendered
  bool complete = false;           // every shard written (manifest.json); false in progress.json
  std::vector<ShardEntry> shards;  // ascending shard number

  std::int64_t written() const;
  std::int64_t skipped() const;
  std::int64_t successes() const;

  // Pretty JSON with a trailing newline; deterministic (no times), so two runs with the same
  // seed and config give the same manifest.
  std::string to_json() const;
  // throws: nerp::Error "<path>: ..." for malformed JSON or missing fields.
  static DatasetManifest from_json(const std::string& text, const std::string& path);
  static DatasetManifest load(const std::string& path);
};

}  // namespace nerp::sim

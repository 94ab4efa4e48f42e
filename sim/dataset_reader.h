#pragma once
// Reads a nerp dataset folder (manifest.json + shard-NNNNN.h5) one problem at a time: only the
// requested problem's rows are read, so memory does not grow with the dataset.
//
//   DatasetReader data("runs/data");
//   for (std::int64_t i = 0; i < data.size(); ++i)
//     if (data.summary(i).success) use(data.load(i));
//
// Not thread-safe (it caches open shards); give each thread its own reader.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sim/dataset_manifest.h"
#include "sim/dataset_problem.h"
#include "sim/dataset_shard.h"

namespace nerp::sim {

class DatasetReader {
 public:
  // Opens `dir` and validates its manifest: format version, completeness, every shard file
  // present with the recorded size. verify_checksums: also hash every shard now (otherwise each
  // shard is hashed the first time a problem of it is loaded).
  //   throws: nerp::Error naming the file (and, for shard errors, the problems it holds) with
  //           what was expected and what was found.
  explicit DatasetReader(const std::string& dir, bool verify_checksums = false);
  ~DatasetReader();

  const DatasetManifest& manifest() const { return manifest_; }
  // Problems stored (skipped indices are not stored), addressed 0..size()-1 in generator order.
  std::int64_t size() const { return static_cast<std::int64_t>(summaries_.size()); }
  // Without loading clouds. requires: 0 <= i < size().
  const ProblemSummary& summary(std::int64_t i) const;
  const std::vector<ProblemSummary>& list() const { return summaries_; }
  // Problem i in full. requires: 0 <= i < size().
  //   throws: nerp::Error when its shard's checksum does not match the manifest.
  Problem load(std::int64_t i);

 private:
  ShardReader& shard(std::size_t s);

  std::string dir_;
  DatasetManifest manifest_;
  std::vector<ProblemSummary> summaries_;
  std::vector<std::pair<std::size_t, int>> where_;  // i -> (shard entry, row in the shard)
  std::map<std::size_t, std::unique_ptr<ShardReader>> open_;
  std::vector<bool> verified_;  // shard s hashed and matching the manifest
};

// Checks that the shard file at `path` has the manifest's size and SHA-256.
//   throws: nerp::Error "<path>: ... (problems [a, b)): expected ..., found ...".
void verify_shard_file(const std::string& path, const ShardEntry& entry);

}  // namespace nerp::sim

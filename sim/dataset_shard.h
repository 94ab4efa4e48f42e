#pragma once
// One shard file of a nerp dataset: up to `problems_per_shard` consecutive problems in HDF5.
// The file layout (documented in dataset_shard.cpp) stays behind this interface; readers load
// one problem's rows without reading the rest of the shard.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/camera.h"
#include "sim/dataset_problem.h"

namespace nerp::sim {

inline constexpr const char* kDatasetFormat = "nerp-dataset-1";

struct ShardHeader {
  std::string format = kDatasetFormat;
  std::string nerp_version;  // version_string() of the writer
  std::uint64_t seed = 0;
  std::int64_t shard = 0;
  std::int64_t first_problem = 0, end_problem = 0;  // generator indices [first, end)
  int points_per_object = 0;
  CameraIntrinsics camera;  // as rendered
};

// Writes `problems` (ascending index, within [first_problem, end_problem)) to `path`,
// replacing it. The bytes depend only on the header and the problems.
//   requires: every observation holds header.points_per_object points per object.
//   throws:   nerp::Error naming the path when HDF5 fails.
void write_shard(const std::string& path, const ShardHeader& header,
                 const std::vector<Problem>& problems);

// Summary of one stored problem, read without its clouds.
struct ProblemSummary {
  std::int64_t index = 0;  // generator index
  bool success = false;
  int num_objects = 0, num_steps = 0;
};

class ShardReader {
 public:
  // Opens the shard and reads its small index arrays.
  //   throws: nerp::Error naming the path when it is not a readable shard of this format.
  explicit ShardReader(const std::string& path);
  ~ShardReader();
  ShardReader(ShardReader&&) noexcept;
  ShardReader& operator=(ShardReader&&) noexcept;

  const ShardHeader& header() const;
  int size() const;  // problems stored
  const ProblemSummary& summary(int j) const;
  // Problem j of this shard (0 <= j < size()), shapes rebuilt from their parameters.
  Problem load(int j) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nerp::sim

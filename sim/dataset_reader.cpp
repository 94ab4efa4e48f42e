#include "sim/dataset_reader.h"

#include <filesystem>

#include "core/error.h"
#include "sim/sha256.h"

namespace nerp::sim {
namespace fs = std::filesystem;

namespace {

std::string range_of(const ShardEntry& e) {
  return "problems [" + std::to_string(e.first_problem) + ", " + std::to_string(e.end_problem) +
         ")";
}

void check_present(const std::string& path, const ShardEntry& e) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) throw Error(path + ": shard missing (" + range_of(e) + "): " + ec.message());
  if (static_cast<std::int64_t>(size) != e.bytes)
    throw Error(path + ": shard size mismatch (" + range_of(e) + "): expected " +
                std::to_string(e.bytes) + " bytes, found " + std::to_string(size));
}

}  // namespace

void verify_shard_file(const std::string& path, const ShardEntry& e) {
  check_present(path, e);
  const std::string found = sha256_file(path);
  if (found != e.sha256)
    throw Error(path + ": shard checksum mismatch (" + range_of(e) + "): expected sha256 " +
                e.sha256 + ", found " + found);
}

DatasetReader::DatasetReader(const std::string& dir, bool verify_checksums) : dir_(dir) {
  const std::string mpath = (fs::path(dir) / "manifest.json").string();
  if (!fs::exists(mpath))
    throw Error(mpath +
                ": no manifest (not a nerp dataset, or datagen did not finish; rerun "
                "it to resume)");
  manifest_ = DatasetManifest::load(mpath);
  if (manifest_.format != kDatasetFormat)
    throw Error(mpath + ": format: expected '" + std::string(kDatasetFormat) + "', found '" +
                manifest_.format + "'");
  if (!manifest_.complete)
    throw Error(mpath +
                ": incomplete dataset: \"complete\" is false (datagen did not finish; "
                "rerun it to resume)");
  if (static_cast<std::int64_t>(manifest_.shards.size()) != manifest_.num_shards)
    throw Error(mpath + ": incomplete dataset: expected " + std::to_string(manifest_.num_shards) +
                " shards, the manifest lists " + std::to_string(manifest_.shards.size()));
  for (std::size_t s = 0; s < manifest_.shards.size(); ++s) {
    const ShardEntry& e = manifest_.shards[s];
    const std::string path = (fs::path(dir) / e.file).string();
    if (verify_checksums)
      verify_shard_file(path, e);
    else
      check_present(path, e);
  }
  // The per-problem summaries come from the shards' small index arrays (checksums are checked
  // when a shard's problems are first loaded, or above when asked for).
  verified_.assign(manifest_.shards.size(), verify_checksums);
  for (std::size_t s = 0; s < manifest_.shards.size(); ++s) {
    const ShardEntry& e = manifest_.shards[s];
    ShardReader& r = shard(s);
    if (r.size() != e.written)
      throw Error((fs::path(dir) / e.file).string() + ": expected " + std::to_string(e.written) +
                  " problems (" + range_of(e) + "), found " + std::to_string(r.size()));
    for (int j = 0; j < r.size(); ++j) {
      summaries_.push_back(r.summary(j));
      where_.emplace_back(s, j);
    }
  }
}

DatasetReader::~DatasetReader() = default;

ShardReader& DatasetReader::shard(std::size_t s) {
  auto it = open_.find(s);
  if (it != open_.end()) return *it->second;
  const ShardEntry& e = manifest_.shards[s];
  const std::string path = (fs::path(dir_) / e.file).string();
  std::unique_ptr<ShardReader> r;
  try {
    r = std::make_unique<ShardReader>(path);
  } catch (const Error&) {
    verify_shard_file(path, e);  // a damaged file: say so with the checksums
    throw;
  }
  if (r->header().first_problem != e.first_problem || r->header().end_problem != e.end_problem)
    throw Error(path + ": holds problems [" + std::to_string(r->header().first_problem) + ", " +
                std::to_string(r->header().end_problem) + "), the manifest says " + range_of(e));
  // Only a few shards stay open: their index arrays are small, file handles are not free.
  if (open_.size() >= 4) open_.erase(open_.begin());
  return *open_.emplace(s, std::move(r)).first->second;
}

const ProblemSummary& DatasetReader::summary(std::int64_t i) const {
  NERP_CHECK(i >= 0 && i < size(), dir_ + ": problem " + std::to_string(i) + " out of range [0, " +
                                       std::to_string(size()) + ")");
  return summaries_[static_cast<std::size_t>(i)];
}

Problem DatasetReader::load(std::int64_t i) {
  const ProblemSummary& sum = summary(i);  // range check
  const auto [s, j] = where_[static_cast<std::size_t>(i)];
  if (!verified_[s]) {
    // Hash before trusting anything of the shard: a damaged shard is reported, never half-read.
    const ShardEntry& e = manifest_.shards[s];
    try {
      verify_shard_file((fs::path(dir_) / e.file).string(), e);
    } catch (const Error& err) {
      throw Error(std::string(err.what()) + " [while loading problem " + std::to_string(i) +
                  ", generator index " + std::to_string(sum.index) + "]");
    }
    verified_[s] = true;
  }
  return shard(s).load(j);
}

}  // namespace nerp::sim

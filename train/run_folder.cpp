#include "train/run_folder.h"

#include <charconv>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace nerp::train {

namespace fs = std::filesystem;

std::string exact(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

const std::string& meta_value(const std::map<std::string, std::string>& meta,
                              const std::string& key, const std::string& path) {
  auto it = meta.find(key);
  NERP_CHECK(it != meta.end(), path + ": checkpoint metadata lacks '" + key + "'");
  return it->second;
}

double parse_exact(const std::map<std::string, std::string>& meta, const std::string& key,
                   const std::string& path) {
  return std::strtod(meta_value(meta, key, path).c_str(), nullptr);
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string step_checkpoint_name(std::int64_t step) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "step-%09lld.safetensors", static_cast<long long>(step));
  return buf;
}

std::string latest_checkpoint(const std::string& run_dir) {
  const fs::path dir = fs::path(run_dir) / "checkpoints";
  if (!fs::is_directory(dir)) return "";
  std::string best;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("step-", 0) == 0 && e.path().extension() == ".safetensors" && name > best)
      best = name;
  }
  return best.empty() ? "" : (dir / best).string();
}

void refuse_existing_run(const std::string& run_dir) {
  if (fs::exists(fs::path(run_dir) / "config.yaml"))
    throw Error(run_dir + ": already holds a run (config.yaml exists); use --resume " + run_dir +
                " to continue it, or another --out");
}

CheckpointRing::CheckpointRing(const std::string& run_dir, int keep)
    : dir_((fs::path(run_dir) / "checkpoints").string()), keep_(keep) {
  NERP_CHECK(keep >= 1, "CheckpointRing: keep must be >= 1, got " + std::to_string(keep));
  if (fs::is_directory(dir_))
    for (const auto& e : fs::directory_iterator(dir_))
      if (e.path().filename().string().rfind("step-", 0) == 0) kept_.push_back(e.path().string());
  std::sort(kept_.begin(), kept_.end());
}

std::string CheckpointRing::path_for(std::int64_t step) const {
  return (fs::path(dir_) / step_checkpoint_name(step)).string();
}

void CheckpointRing::added(const std::string& path) {
  if (kept_.empty() || kept_.back() != path) kept_.push_back(path);
  while (static_cast<int>(kept_.size()) > keep_) {
    fs::remove(kept_.front());
    kept_.erase(kept_.begin());
  }
}

void truncate_metrics(const std::string& path, std::int64_t step, const std::string& header) {
  std::ifstream in(path);
  if (!in) {
    atomic_write(path, header);
    return;
  }
  std::string line, out = header;
  std::getline(in, line);
  NERP_CHECK(line + "\n" == header,
             path + ": line 1: expected the header of this run's metrics ('" +
                 header.substr(0, header.find(',')) + ",...'), found '" + line.substr(0, 40) + "'");
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::int64_t row_step = 0;
    // The comma first: a row without one has no step field (and no end pointer to parse to).
    const std::size_t comma = line.find(',');
    const char* end = line.data() + (comma == std::string::npos ? 0 : comma);
    const auto [ptr, ec] = std::from_chars(line.data(), end, row_step);
    NERP_CHECK(comma != std::string::npos && comma > 0 && ec == std::errc() && ptr == end,
               path + ": line " + std::to_string(number) +
                   ": expected a row starting with its step number, found '" + line.substr(0, 40) +
                   "'");
    if (row_step <= step) out += line + "\n";
  }
  atomic_write(path, out);
}

void append_line(const std::string& path, const std::string& line) {
  std::ofstream out(path, std::ios::app);
  NERP_CHECK(out.good(), path + ": cannot append");
  out << line;
  out.flush();
  NERP_CHECK(out.good(), path + ": write failed");
}

}  // namespace nerp::train

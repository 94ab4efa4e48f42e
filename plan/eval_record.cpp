#include "plan/eval_record.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace nerp::plan {
namespace {

using nlohmann::json;

std::string sys_error(const std::string& path, const char* step) {
  return path + ": " + step + " failed: " + std::strerror(errno);
}

// Splits the log text into complete lines; `tail` gets the bytes after the last newline.
std::vector<std::string> complete_lines(const std::string& text, std::string* tail) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  for (std::size_t nl; (nl = text.find('\n', start)) != std::string::npos; start = nl + 1)
    lines.push_back(text.substr(start, nl - start));
  *tail = text.substr(start);
  return lines;
}

std::vector<EpisodeRecord> parse_lines(const std::string& path, const std::string& text, int* torn,
                                       std::size_t* keep_bytes) {
  std::string tail;
  const std::vector<std::string> lines = complete_lines(text, &tail);
  std::vector<EpisodeRecord> out;
  *torn = tail.empty() ? 0 : 1;
  *keep_bytes = text.size() - tail.size();
  for (std::size_t k = 0; k < lines.size(); ++k) {
    if (lines[k].empty()) continue;
    out.push_back(EpisodeRecord::from_json_line(lines[k], path + ":" + std::to_string(k + 1)));
  }
  return out;
}

}  // namespace

std::string EpisodeRecord::to_json_line() const {
  json j;
  j["set"] = problem_set;
  j["method"] = method;
  j["seed"] = seed;
  j["problem"] = problem;
  j["objects"] = objects;
  j["thresholds"] = thresholds;
  j["success"] = success;
  j["actions"] = actions;
  j["failed_executions"] = failed_executions;
  if (!failure_modes.empty()) j["failure_modes"] = failure_modes;
  j["horizon"] = horizon;
  j["out_of_budget"] = out_of_budget;
  j["stopped"] = stopped;
  j["end"] = end_reason;
  j["final_error"] = final_error;
  j["max_error"] = max_error;
  j["decision_seconds"] = decision_seconds;
  j["seconds"] = seconds;
  if (!error.empty()) j["error"] = error;
  if (!nerp_version.empty()) j["nerp_version"] = nerp_version;
  if (!model_hash.empty()) j["model_hash"] = model_hash;
  if (min_moves >= 0) j["min_moves"] = min_moves;
  if (table_error >= 0) j["table_error"] = table_error;
  return j.dump();
}

EpisodeRecord EpisodeRecord::from_json_line(const std::string& line, const std::string& what) {
  EpisodeRecord r;
  try {
    const json j = json::parse(line);
    r.problem_set = j.at("set").get<std::string>();
    r.method = j.at("method").get<std::string>();
    r.seed = j.at("seed").get<std::uint64_t>();
    r.problem = j.at("problem").get<std::int64_t>();
    r.objects = j.at("objects").get<int>();
    r.thresholds = j.at("thresholds").get<std::vector<double>>();
    r.success = j.at("success").get<std::vector<std::uint8_t>>();
    r.actions = j.at("actions").get<int>();
    r.failed_executions = j.at("failed_executions").get<int>();
    if (j.contains("failure_modes"))
      r.failure_modes = j.at("failure_modes").get<std::map<std::string, int>>();
    r.horizon = j.at("horizon").get<int>();
    r.out_of_budget = j.at("out_of_budget").get<bool>();
    r.stopped = j.at("stopped").get<bool>();
    r.end_reason = j.at("end").get<std::string>();
    r.final_error = j.at("final_error").get<double>();
    r.max_error = j.at("max_error").get<double>();
    r.decision_seconds = j.at("decision_seconds").get<std::vector<double>>();
    r.seconds = j.at("seconds").get<double>();
    r.error = j.value("error", std::string());
    // Absent in older logs.
    r.nerp_version = j.value("nerp_version", std::string());
    r.model_hash = j.value("model_hash", std::string());
    r.min_moves = j.value("min_moves", -1);
    r.table_error = j.value("table_error", -1.0);
  } catch (const json::exception& e) {
    throw Error(what + ": not an episode record: " + e.what());
  }
  NERP_CHECK(r.success.size() == r.thresholds.size(),
             what + ": " + std::to_string(r.success.size()) + " success flags for " +
                 std::to_string(r.thresholds.size()) + " thresholds");
  return r;
}

std::vector<EpisodeRecord> EpisodeLog::read(const std::string& path, int* torn) {
  int t = 0;
  std::size_t keep = 0;
  std::vector<EpisodeRecord> out = parse_lines(path, read_file(path), &t, &keep);
  if (torn) *torn = t;
  return out;
}

EpisodeLog::EpisodeLog(const std::string& path) : path_(path) {
  if (std::filesystem::exists(path)) {
    std::size_t keep = 0;
    records_ = parse_lines(path, read_file(path), &torn_, &keep);
    // A torn append: cut it off so the next record starts on its own line.
    if (torn_ > 0 && ::truncate(path.c_str(), static_cast<off_t>(keep)) != 0)
      throw Error(sys_error(path, "truncate"));
  }
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(sys_error(path, "open"));
}

EpisodeLog::~EpisodeLog() {
  if (fd_ >= 0) ::close(fd_);
}

void EpisodeLog::append(const EpisodeRecord& r) {
  const std::string line = r.to_json_line() + "\n";
  std::lock_guard<std::mutex> lock(mu_);
  // One write per line: appends from one process never interleave, and a crash tears at most
  // the line being written.
  const off_t before = ::lseek(fd_, 0, SEEK_END);
  errno = 0;
  const ssize_t n = ::write(fd_, line.data(), line.size());
  if (n != static_cast<ssize_t>(line.size())) {
    // A short write sets no errno (the disk filled up part way): say so, and cut the partial
    // line off so that the log holds only whole episodes.
    const std::string why = n >= 0 ? "wrote " + std::to_string(n) + " of " +
                                         std::to_string(line.size()) +
                                         " bytes (no space left on device?)"
                                   : std::string(std::strerror(errno));
    if (before >= 0) (void)!::ftruncate(fd_, before);  // best effort: resume drops a torn line
    throw Error(path_ + ": write failed: " + why);
  }
  if (::fsync(fd_) != 0) throw Error(sys_error(path_, "fsync"));
  records_.push_back(r);
}

}  // namespace nerp::plan

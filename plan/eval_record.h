#pragma once
// One evaluated episode as a line of RUN/episodes.jsonl, and that append-only log.
//
// The log is what makes an evaluation resumable: every finished episode is appended as one
// JSON line with a single write(2) on an O_APPEND descriptor followed by fsync, so a killed
// run leaves whole lines plus at most one torn last line. Opening the log drops a torn last
// line (truncating the file to the last newline) and returns the recorded episodes, which the
// harness then skips.
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

namespace nerp::plan {

struct EpisodeRecord {
  std::string problem_set, method;
  std::uint64_t seed = 0;
  std::int64_t problem = 0;  // the dataset's generator index
  int objects = 0;
  std::vector<double> thresholds;     // success radii, metres
  std::vector<std::uint8_t> success;  // per threshold
  int actions = 0;                    // planning steps (actions attempted)
  int failed_executions = 0;
  std::map<std::string, int> failure_modes;  // failed executions by mode (older logs: empty)
  int horizon = 0;
  bool out_of_budget = false;
  bool stopped = false;  // the policy said stop
  std::string end_reason;
  double final_error = 0;  // mean over objects of ||true - target||, metres
  double max_error = 0;
  std::vector<double> decision_seconds;  // every decision, perception included
  double seconds = 0;                    // the whole episode, wall clock
  std::string error;                     // non-empty: the episode threw (counted as a failure)
  // Provenance: the build that ran it (version_string(): version and git commit) and
  // method_model_hash() of its method's model folders. "" in logs older than these fields.
  std::string nerp_version, model_hash;
  // sim::min_moves_lower_bound() of the problem: no plan solves it in fewer moves. -1 in logs
  // older than the field.
  int min_moves = -1;
  // EpisodeResult::table_extent_error with episode.perception.table estimated, else -1 (and in
  // logs older than the field).
  double table_error = -1;

  // What identifies an episode across runs.
  using Key = std::tuple<std::string, std::string, std::uint64_t, std::int64_t>;
  Key key() const { return {problem_set, method, seed, problem}; }

  std::string to_json_line() const;  // one line, no newline
  // throws: nerp::Error "<what>: ..." when the line is not a valid record.
  static EpisodeRecord from_json_line(const std::string& line, const std::string& what);
};

class EpisodeLog {
 public:
  // Opens (creating) `path` for appending. Existing records are parsed into records(); a last
  // line without its newline (a torn append) is cut off and counted in torn_lines().
  //   throws: nerp::Error "<path>:<line>: ..." for a malformed line that is not the last one,
  //           or on I/O errors.
  explicit EpisodeLog(const std::string& path);
  ~EpisodeLog();
  EpisodeLog(const EpisodeLog&) = delete;
  EpisodeLog& operator=(const EpisodeLog&) = delete;

  const std::vector<EpisodeRecord>& records() const { return records_; }
  int torn_lines() const { return torn_; }
  // Appends one record durably. Thread-safe.
  void append(const EpisodeRecord& r);

  // Reads the records of a log without opening it for writing (a torn last line is skipped).
  static std::vector<EpisodeRecord> read(const std::string& path, int* torn = nullptr);

 private:
  std::string path_;
  int fd_ = -1;
  int torn_ = 0;
  std::vector<EpisodeRecord> records_;
  std::mutex mu_;
};

}  // namespace nerp::plan

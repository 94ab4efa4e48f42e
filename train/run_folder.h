#pragma once
// Pieces every training loop's run folder shares (train_core, train_collision): exact numbers
// in checkpoint metadata, step checkpoint names and rotation, metrics.csv rows that a resumed
// run rewrites, and the "already holds a run" guard.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace nerp::train {

// Exact text for doubles in checkpoint metadata (hex float round-trips bit for bit).
std::string exact(double v);
// The double stored under `key` by exact(). Throws nerp::Error naming `path` and the key if it
// is absent.
double parse_exact(const std::map<std::string, std::string>& meta, const std::string& key,
                   const std::string& path);
// The string stored under `key`. Throws nerp::Error naming `path` and the key if it is absent.
const std::string& meta_value(const std::map<std::string, std::string>& meta,
                              const std::string& key, const std::string& path);

// "%.6g": the numbers of metrics.csv and log lines.
std::string fmt(double v);

// "step-000000042.safetensors": names that sort by step.
std::string step_checkpoint_name(std::int64_t step);

// The newest checkpoint in run_dir/checkpoints, or "" if there is none.
std::string latest_checkpoint(const std::string& run_dir);

// Throws nerp::Error if run_dir already holds a run (config.yaml exists): nothing is
// overwritten. The message says how to continue it.
void refuse_existing_run(const std::string& run_dir);

// The step checkpoints of run_dir/checkpoints, keeping the newest `keep` on disk.
class CheckpointRing {
 public:
  // Lists the step checkpoints already there (a resumed run rotates them too).
  CheckpointRing(const std::string& run_dir, int keep);
  // The path for `step`'s checkpoint; the caller writes it, then calls added(path).
  std::string path_for(std::int64_t step) const;
  // Records a written checkpoint and deletes the oldest beyond `keep`.
  void added(const std::string& path);
  // path_for(step), write(path), added(path): the whole checkpoint of a training loop.
  template <typename Write>
  void save(std::int64_t step, Write&& write) {
    const std::string path = path_for(step);
    write(path);
    added(path);
  }

 private:
  std::string dir_;
  int keep_;
  std::vector<std::string> kept_;  // oldest first
};

// metrics.csv: keeps the header and the rows up to `step` (a resumed run rewrites what came
// after); writes just the header if the file does not exist.
void truncate_metrics(const std::string& path, std::int64_t step, const std::string& header);
// Appends one line (with its '\n') and flushes. Throws nerp::Error naming the path.
void append_line(const std::string& path, const std::string& line);

}  // namespace nerp::train

#include "sim/datagen_run.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/folder_lock.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "core/progress.h"
#include "sim/dataset_shard.h"
#include "sim/problem_generator.h"
#include "sim/sha256.h"

namespace nerp::sim {
namespace fs = std::filesystem;

std::string shard_file_name(std::int64_t shard) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "shard-%05lld.h5", static_cast<long long>(shard));
  return buf;
}

namespace {

DatasetManifest blank_manifest(const DatagenParams& p, const std::string& config) {
  DatasetManifest m;
  m.format = kDatasetFormat;
  m.nerp_version = version_string();
  m.seed = p.seed;
  m.config = config;
  m.problems_requested = p.problems;
  m.problems_per_shard = p.problems_per_shard;
  m.num_shards = p.num_shards();
  m.points_per_object = p.points_per_object;
  m.num_objects = p.scene.num_objects;
  m.camera = p.camera;
  return m;
}

// The shards of an earlier run in `dir` that can be kept: recorded in progress.json (or a
// finished manifest.json) and present with the recorded size and SHA-256 (a shard damaged in
// place keeps its size).
std::vector<ShardEntry> finished_shards(const std::string& dir, const DatasetManifest& want) {
  const fs::path progress = fs::path(dir) / "progress.json",
                 manifest = fs::path(dir) / "manifest.json";
  const fs::path from = fs::exists(progress) ? progress : manifest;
  if (!fs::exists(from)) return {};
  const DatasetManifest had = DatasetManifest::load(from.string());
  if (had.format != want.format || had.seed != want.seed || had.config != want.config)
    throw Error(from.string() + ": this folder holds a datagen run with another " +
                (had.format != want.format ? "format ('" + had.format + "')"
                 : had.seed != want.seed   ? "seed (" + std::to_string(had.seed) + ")"
                                           : std::string("configuration")) +
                "; use another --out, or delete the folder to start over");
  if (had.nerp_version != want.nerp_version)
    logging::warn(from.string(), ": written by ", had.nerp_version, ", resuming with ",
                  want.nerp_version);
  std::vector<ShardEntry> keep;
  for (const ShardEntry& e : had.shards) {
    std::error_code ec;
    const auto size = fs::file_size(fs::path(dir) / e.file, ec);
    if (!ec && static_cast<std::int64_t>(size) == e.bytes && e.shard < want.num_shards &&
        sha256_file((fs::path(dir) / e.file).string()) == e.sha256)
      keep.push_back(e);
    else
      logging::info(e.file, ": missing or changed, will be redone");
  }
  return keep;
}

}  // namespace

DatagenReport run_datagen(const DatagenParams& params, const DatagenRunOptions& opts) {
  NERP_CHECK(opts.jobs >= 1, "--jobs: expected >= 1, got " + std::to_string(opts.jobs));
  const auto t0 = std::chrono::steady_clock::now();
  const std::string& dir = opts.out_dir;
  fs::create_directories(dir);
  const FolderLock lock(dir, "nerp datagen");
  DatagenReport report;
  DatasetManifest progress = blank_manifest(params, opts.config_dump);
  progress.shards = finished_shards(dir, progress);
  report.shards_reused = static_cast<std::int64_t>(progress.shards.size());
  // The old manifest is no longer true once any shard is redone; it is rewritten at the end.
  fs::remove(fs::path(dir) / "manifest.json");
  // Half-written shards (<shard>.tmp) and the temp files of an atomic_write that a kill cut
  // short (<file>.tmp.<pid>, e.g. progress.json's): the folder lock says no writer is alive.
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() == ".tmp" || name.find(".tmp.") != std::string::npos)
      fs::remove(entry.path());
  }

  std::vector<std::int64_t> todo;
  std::int64_t todo_problems = 0;
  const std::int64_t pps = params.problems_per_shard;
  for (std::int64_t s = 0; s < params.num_shards(); ++s) {
    const bool done = std::any_of(progress.shards.begin(), progress.shards.end(),
                                  [&](const ShardEntry& e) { return e.shard == s; });
    if (done) continue;
    todo.push_back(s);
    todo_problems += std::min(params.problems, (s + 1) * pps) - s * pps;
  }
  if (report.shards_reused > 0)
    logging::info(dir, ": resuming, ", report.shards_reused, " of ", params.num_shards(),
                  " shards already done");

  std::mutex mu;  // guards progress, report counters, first_error
  std::exception_ptr first_error;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  ProgressBar bar("datagen", todo_problems);
  if (!opts.progress_bar) ProgressBar::set_quiet(true);
  auto record = [&](const ShardEntry& e) {
    std::lock_guard<std::mutex> lock(mu);
    progress.shards.push_back(e);
    std::sort(progress.shards.begin(), progress.shards.end(),
              [](const ShardEntry& a, const ShardEntry& b) { return a.shard < b.shard; });
    atomic_write((fs::path(dir) / "progress.json").string(), progress.to_json());
    ++report.shards_made;
    bar.set_postfix("shards " + std::to_string(progress.shards.size()) + "/" +
                    std::to_string(params.num_shards()));
  };

  auto worker = [&] {
    ProblemGenerator gen(params);
    std::int64_t attempted = 0;
    try {
      for (std::size_t t; !stop && (t = next.fetch_add(1)) < todo.size();) {
        const std::int64_t s = todo[t];
        ShardHeader h;
        h.nerp_version = version_string();
        h.seed = params.seed;
        h.shard = s;
        h.first_problem = s * pps;
        h.end_problem = std::min(params.problems, (s + 1) * pps);
        h.points_per_object = params.points_per_object;
        h.camera = params.camera;
        ShardEntry e;
        e.file = shard_file_name(s);
        e.shard = s;
        e.first_problem = h.first_problem;
        e.end_problem = h.end_problem;
        std::vector<Problem> problems;
        for (std::int64_t i = h.first_problem; i < h.end_problem && !stop; ++i) {
          if (interrupted()) stop = true;
          if (stop) break;
          std::optional<Problem> p = gen.generate(i);
          ++attempted;
          bar.tick();
          if (!p) {
            ++e.skipped;
            continue;
          }
          e.successes += p->success ? 1 : 0;
          problems.push_back(std::move(*p));
        }
        if (stop) break;  // the unfinished shard is redone by the next run
        e.written = static_cast<std::int64_t>(problems.size());
        // Written as <shard>.tmp and renamed when complete: a kill leaves a .tmp (removed by the
        // next run), a failed write (a full disk) removes it here.
        const fs::path final_path = fs::path(dir) / e.file;
        const std::string tmp = final_path.string() + ".tmp";
        try {
          write_shard(tmp, h, problems);
        } catch (...) {
          std::error_code ignored;
          fs::remove(tmp, ignored);
          throw;
        }
        problems = {};
        e.sha256 = sha256_file(tmp);
        e.bytes = static_cast<std::int64_t>(fs::file_size(tmp));
        fs::rename(tmp, final_path);
        record(e);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!first_error) first_error = std::current_exception();
      stop = true;
    }
    std::lock_guard<std::mutex> lock(mu);
    report.problems_attempted += attempted;
    report.views_rendered += gen.views_rendered();
    report.rays_cast += gen.rays_cast();
  };
  std::vector<std::thread> threads;
  const int jobs =
      static_cast<int>(std::min<std::size_t>(opts.jobs, std::max<std::size_t>(todo.size(), 1)));
  for (int j = 0; j < jobs; ++j) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  bar.set_postfix("shards " + std::to_string(progress.shards.size()) + "/" +
                  std::to_string(params.num_shards()));
  bar.finish();
  if (!opts.progress_bar) ProgressBar::set_quiet(false);
  if (first_error) std::rethrow_exception(first_error);

  report.interrupted = static_cast<std::int64_t>(progress.shards.size()) < params.num_shards();
  if (!report.interrupted) {
    progress.complete = true;
    atomic_write((fs::path(dir) / "manifest.json").string(), progress.to_json());
    fs::remove(fs::path(dir) / "progress.json");
  }
  report.manifest = progress;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace nerp::sim

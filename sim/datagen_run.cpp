#include "sim/datagen_run.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include "core/atomic_file.h"
#include "core/distributed.h"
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
  // progress.json is rank 0's record (the only one of a one-process run), progress.rank-R.json
  // rank R's in an MPI job (docs/design.md §16), whatever the number of ranks that wrote them.
  std::vector<fs::path> records;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name == "progress.json" || (name.starts_with("progress.rank-") && name.ends_with(".json")))
      records.push_back(entry.path());
  }
  std::sort(records.begin(), records.end());
  const fs::path manifest = fs::path(dir) / "manifest.json";
  if (records.empty() && fs::exists(manifest)) records.push_back(manifest);
  std::vector<ShardEntry> keep;
  for (const fs::path& from : records) {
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
    for (const ShardEntry& e : had.shards) {
      if (std::any_of(keep.begin(), keep.end(),
                      [&](const ShardEntry& k) { return k.shard == e.shard; }))
        continue;
      std::error_code ec;
      const auto size = fs::file_size(fs::path(dir) / e.file, ec);
      if (!ec && static_cast<std::int64_t>(size) == e.bytes && e.shard < want.num_shards &&
          sha256_file((fs::path(dir) / e.file).string()) == e.sha256)
        keep.push_back(e);
      else
        logging::info(e.file, ": missing or changed, will be redone");
    }
  }
  std::sort(keep.begin(), keep.end(),
            [](const ShardEntry& a, const ShardEntry& b) { return a.shard < b.shard; });
  return keep;
}

// The file this rank records its finished shards in.
std::string progress_file(const std::string& dir) {
  return (fs::path(dir) / (dist::is_root()
                               ? std::string("progress.json")
                               : "progress.rank-" + std::to_string(dist::rank()) + ".json"))
      .string();
}

// Removes every rank's progress record (the manifest now holds them all).
void remove_progress_files(const std::string& dir) {
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name == "progress.json" || (name.starts_with("progress.rank-") && name.ends_with(".json")))
      fs::remove(entry.path());
  }
}

}  // namespace

DatagenReport run_datagen(const DatagenParams& params, const DatagenRunOptions& opts) {
  NERP_CHECK(opts.jobs >= 1, "--jobs: expected >= 1, got " + std::to_string(opts.jobs));
  const auto t0 = std::chrono::steady_clock::now();
  const std::string& dir = opts.out_dir;
  fs::create_directories(dir);
  // An MPI job (docs/design.md §16): rank 0 holds the folder, finds what an earlier run left
  // and tells the others; rank r makes every size()-th missing shard from the r-th; each rank
  // records its own in progress.json / progress.rank-R.json; rank 0 writes the manifest once
  // every rank is done. One process: rank 0 of 1.
  dist::check_same("the datagen configuration and --out",
                   opts.config_dump + "\n" + std::to_string(params.seed) + "\n" +
                       std::to_string(params.problems) + "\n" + fs::absolute(dir).string());
  std::optional<FolderLock> lock;
  DatagenReport report;
  DatasetManifest progress = blank_manifest(params, opts.config_dump);
  std::string error;  // rank 0's setup error, told to every rank
  if (dist::is_root()) {
    try {
      lock.emplace(dir, "nerp datagen");
      progress.shards = finished_shards(dir, progress);
      // The old manifest is no longer true once any shard is redone; rewritten at the end.
      fs::remove(fs::path(dir) / "manifest.json");
      // Half-written shards (<shard>.tmp) and the temp files of an atomic_write that a kill cut
      // short (<file>.tmp.<pid>, e.g. progress.json's): the folder lock says no writer is alive.
      for (const auto& entry : fs::directory_iterator(dir)) {
        const std::string name = entry.path().filename().string();
        if (entry.path().extension() == ".tmp" || name.find(".tmp.") != std::string::npos)
          fs::remove(entry.path());
      }
      remove_progress_files(dir);
      if (!progress.shards.empty())
        atomic_write((fs::path(dir) / "progress.json").string(), progress.to_json());
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  error = dist::broadcast(error);
  NERP_CHECK(error.empty(), error);
  const DatasetManifest reused =
      DatasetManifest::from_json(dist::broadcast(progress.to_json()), "rank 0's progress");
  report.shards_reused = static_cast<std::int64_t>(reused.shards.size());
  // What this rank records: rank 0 keeps the reused shards in its own record.
  if (!dist::is_root()) progress.shards.clear();

  std::vector<std::int64_t> todo;
  std::int64_t todo_problems = 0;
  const std::int64_t pps = params.problems_per_shard;
  std::int64_t missing = 0;
  for (std::int64_t s = 0; s < params.num_shards(); ++s) {
    const bool done = std::any_of(reused.shards.begin(), reused.shards.end(),
                                  [&](const ShardEntry& e) { return e.shard == s; });
    if (done) continue;
    if (missing++ % dist::size() != dist::rank()) continue;  // another rank's
    todo.push_back(s);
    todo_problems += std::min(params.problems, (s + 1) * pps) - s * pps;
  }
  if (report.shards_reused > 0 && dist::is_root())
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
    atomic_write(progress_file(dir), progress.to_json());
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
  // Every rank reaches the gather, interrupted or failed too, so that none waits forever.
  std::string mine = progress.to_json();
  if (first_error) {
    try {
      std::rethrow_exception(first_error);
    } catch (const std::exception& e) {
      if (dist::size() > 1) dist::abort(e.what(), 2);  // the others would wait for this rank
      throw;
    }
  }
  const std::vector<std::string> all = dist::gather(mine);
  DatasetManifest total = progress;
  if (dist::is_root()) {
    for (std::size_t r = 1; r < all.size(); ++r)
      for (const ShardEntry& e : DatasetManifest::from_json(all[r], "rank progress").shards) {
        total.shards.push_back(e);
        report.shards_made += 1;  // the job's totals, on rank 0
        report.problems_attempted += e.end_problem - e.first_problem;
      }
    std::sort(total.shards.begin(), total.shards.end(),
              [](const ShardEntry& a, const ShardEntry& b) { return a.shard < b.shard; });
    report.interrupted = static_cast<std::int64_t>(total.shards.size()) < params.num_shards();
    if (!report.interrupted) {
      total.complete = true;
      atomic_write((fs::path(dir) / "manifest.json").string(), total.to_json());
      remove_progress_files(dir);
    }
  }
  report.interrupted = dist::broadcast(report.interrupted ? "1" : "0") == "1";
  progress = total;
  report.manifest = progress;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace nerp::sim

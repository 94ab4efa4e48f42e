// nerp export: a trained run folder -> a compact model folder for inference (what the repo
// ships under models/): the resolved config, the run summary and the weights, in half
// precision by default (the planner widens them to float32 when it loads them).
#include <cstdio>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/log.h"
#include "core/safetensors.h"
#include "subcommands.h"

namespace nerp::cli {
namespace {

struct ExportArgs {
  std::string run, out, dtype = "f16";
  bool force = false;
};

// The model folder may not be the run (its float32 weights would become the F16 copy) nor hold
// anything already, unless --force says to replace an earlier export.
void check_destination(const ExportArgs& a) {
  namespace fs = std::filesystem;
  std::error_code ec;
  NERP_CHECK(!fs::equivalent(a.run, a.out, ec),
             "--out " + a.out + ": this is the run folder itself (--run " + a.run +
                 "); export writes a separate model folder");
  if (!fs::exists(a.out)) return;
  NERP_CHECK(fs::is_directory(a.out), "--out " + a.out + ": exists and is not a folder");
  NERP_CHECK(a.force || fs::is_empty(a.out),
             "--out " + a.out +
                 ": the folder exists and is not empty; choose another, or pass --force to "
                 "replace the model in it");
}

void run_export(const ExportArgs& a) {
  namespace fs = std::filesystem;
  const fs::path run(a.run), out(a.out);
  for (const char* f : {"config.yaml", "model.safetensors"})
    NERP_CHECK(fs::exists(run / f), a.run + ": not a finished training run (no " + f + ")");
  check_destination(a);
  const safetensors::DType dtype =
      a.dtype == "f16" ? safetensors::DType::F16 : safetensors::DType::F32;
  const safetensors::File in = safetensors::read((run / "model.safetensors").string());
  safetensors::File w;
  w.metadata = in.metadata;
  w.metadata["exported_by"] = version_string();
  w.metadata["exported_from"] = fs::absolute(run).string();
  std::int64_t params = 0;
  for (const auto& [name, t] : in.tensors) {
    params += t.numel();
    if (t.dtype != safetensors::DType::F32 && t.dtype != safetensors::DType::F64 &&
        t.dtype != safetensors::DType::F16) {
      w.tensors[name] = t;  // integer tensors (if any) are kept as they are
      continue;
    }
    const Mat m = safetensors::to_matrix<float>(t, 1, static_cast<Index>(t.numel()), name);
    NERP_CHECK(m.allFinite(), (run / "model.safetensors").string() + ": tensor '" + name +
                                  "' holds NaN or inf values (a diverged run?)");
    w.tensors[name] = safetensors::from_matrix<float>(m, t.shape, dtype);
  }
  fs::create_directories(out);
  safetensors::write((out / "model.safetensors").string(), w);
  atomic_write((out / "config.yaml").string(), read_file((run / "config.yaml").string()));
  if (fs::exists(run / "run.json"))
    atomic_write((out / "run.json").string(), read_file((run / "run.json").string()));
  std::printf("export: %s -> %s (%lld parameters, %s, %.1f MB)\n", a.run.c_str(), a.out.c_str(),
              static_cast<long long>(params), a.dtype.c_str(),
              static_cast<double>(fs::file_size(out / "model.safetensors")) / 1e6);
}

}  // namespace

void register_export(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "Copy a trained run (nerp train --out RUN) into a compact model folder for inference: "
      "config.yaml, run.json and model.safetensors with the weights in half precision (default) "
      "or float32. `nerp plan --model DIR` and `nerp eval` read such folders as they read runs.");
  cmd->add_option("--run", a->run, "Training run folder")->required();
  cmd->add_option("--out", a->out,
                  "Model folder to write (created; an existing non-empty one needs --force)")
      ->required();
  cmd->add_flag("--force", a->force, "Replace the model in an existing --out folder");
  cmd->add_option("--dtype", a->dtype, "Weight precision on disk")
      ->check(CLI::IsMember({"f16", "f32"}))
      ->capture_default_str();
  cmd->callback([a] { run_export(*a); });
}

}  // namespace nerp::cli

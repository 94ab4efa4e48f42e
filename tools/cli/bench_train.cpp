// STUB: replaced by the real subcommand.
#include "core/error.h"
#include "subcommands.h"

namespace nerp::cli {

void register_bench_train(CLI::App& bench) {
  CLI::App* cmd = bench.add_subcommand("train", "Training throughput on dataset samples (stub)");
  cmd->callback([] { throw Error("nerp train: not implemented yet"); });
}

}  // namespace nerp::cli

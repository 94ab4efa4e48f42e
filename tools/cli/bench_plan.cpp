// STUB: replaced by the real subcommand.
#include "core/error.h"
#include "subcommands.h"

namespace nerp::cli {

void register_bench_plan(CLI::App& bench) {
  CLI::App* cmd = bench.add_subcommand("plan", "Planning time per decision (stub)");
  cmd->callback([] { throw Error("nerp plan: not implemented yet"); });
}

}  // namespace nerp::cli

// STUB: replaced by the real subcommand.
#include "core/error.h"
#include "subcommands.h"

namespace nerp::cli {

void register_bench_align(CLI::App& bench) {
  CLI::App* cmd = bench.add_subcommand("align", "Alignment matching accuracy (stub)");
  cmd->callback([] { throw Error("nerp align: not implemented yet"); });
}

}  // namespace nerp::cli

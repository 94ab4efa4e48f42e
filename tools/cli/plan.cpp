// STUB: replaced by the real subcommand.
#include "core/error.h"
#include "subcommands.h"

namespace nerp::cli {

void register_plan(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("plan", "Plan and carry out one rearrangement (stub)");
  cmd->callback([] { throw Error("nerp plan: not implemented yet"); });
}

}  // namespace nerp::cli

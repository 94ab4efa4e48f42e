// STUB: replaced by the real subcommand.
#include "core/error.h"
#include "subcommands.h"

namespace nerp::cli {

void register_eval(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("eval", "Evaluate planners on problem sets (stub)");
  cmd->callback([] { throw Error("nerp eval: not implemented yet"); });
}

}  // namespace nerp::cli

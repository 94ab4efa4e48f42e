#pragma once
// Each subcommand lives in its own file and registers itself on the root app.
#include <CLI/CLI.hpp>

namespace nerp::cli {

void register_bench(CLI::App& app);

}  // namespace nerp::cli

#pragma once
// Each subcommand lives in its own file and registers itself on the root app.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "core/config.h"

namespace nerp::cli {

void register_bench(CLI::App& app);
void register_datagen(CLI::App& app);
void register_render(CLI::App& app);
// Adds `datagen` under the `bench` subcommand.
void register_bench_datagen(CLI::App& bench);
void register_train(CLI::App& app);
void register_plan(CLI::App& app);
void register_serve(CLI::App& app);  // tools/cli/serve.cpp
void register_eval(CLI::App& app);
void register_export(CLI::App& app);
void register_eval_nets(CLI::App& app);
// Add `plan`, `train` and `align` under the `bench` subcommand.
void register_bench_plan(CLI::App& bench);
void register_bench_train(CLI::App& bench);
void register_bench_align(CLI::App& bench);
// Adds `collision` under the `bench` subcommand (tools/cli/bench_collision.cpp).
void register_bench_collision(CLI::App& bench);
// Adds `mppi` under the `bench` subcommand (tools/cli/bench_mppi.cpp).
void register_bench_mppi(CLI::App& bench);
// Adds `serve` under the `bench` subcommand (tools/cli/bench_serve.cpp).
void register_bench_serve(CLI::App& bench);

}  // namespace nerp::cli

// nerp: one executable, one subcommand per file (tools/cli/*.cpp).
#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>

#include "core/error.h"
#include "core/log.h"
#include "subcommands.h"

int main(int argc, char** argv) {
  CLI::App app{"nerp — Neural Rearrangement Planning for unknown objects (C++ framework)"};
  app.set_version_flag("--version", nerp::version_string());
  app.require_subcommand(1);
  nerp::cli::register_bench(app);
  nerp::cli::register_bench_datagen(*app.get_subcommand("bench"));
  nerp::cli::register_datagen(app);
  nerp::cli::register_render(app);
  nerp::cli::register_train(app);
  nerp::cli::register_plan(app);
  nerp::cli::register_serve(app);
  nerp::cli::register_eval(app);
  nerp::cli::register_export(app);
  nerp::cli::register_eval_nets(app);
  nerp::cli::register_bench_plan(*app.get_subcommand("bench"));
  nerp::cli::register_bench_train(*app.get_subcommand("bench"));
  nerp::cli::register_bench_align(*app.get_subcommand("bench"));
  nerp::cli::register_bench_collision(*app.get_subcommand("bench"));
  nerp::cli::register_bench_mppi(*app.get_subcommand("bench"));
  nerp::cli::register_bench_serve(*app.get_subcommand("bench"));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const nerp::Error& e) {
    std::fprintf(stderr, "nerp: error: %s\n", e.what());
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user gave that cannot be made or written (a file in the way, no permission,
    // a full disk): the user's to fix, so an error, not an internal one. Path first, as ours.
    std::fprintf(stderr, "nerp: error: %s: %s\n", e.path1().string().c_str(),
                 e.code().message().c_str());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "nerp: error: out of memory\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nerp: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}

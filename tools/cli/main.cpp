// nerp: one executable, one subcommand per file (tools/cli/*.cpp).
#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>
#include <string>

#include "core/distributed.h"
#include "core/error.h"
#include "core/log.h"
#include "subcommands.h"

namespace {

// The subcommands that share their work among MPI ranks (docs/design.md §16); any other run under
// mpirun would do the whole job once per rank.
bool runs_distributed(int argc, char** argv) {
  return argc > 1 && std::string(argv[1]) == "datagen";
}

// The job's exit: MPI ends with every rank.
int finish(int code) {
  nerp::dist::finalize();
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  nerp::dist::init(&argc, &argv);
  if (nerp::dist::size() > 1 && !runs_distributed(argc, argv)) {
    if (nerp::dist::is_root())
      std::fprintf(stderr,
                   "nerp: error: %s runs on one process; under mpirun (%d ranks) only datagen "
                   "shares its work (run the others without mpirun)\n",
                   argc > 1 ? argv[1] : "this command", nerp::dist::size());
    return finish(2);
  }
  // Rank 0 speaks for the job; the others only warn.
  if (!nerp::dist::is_root()) nerp::logging::set_level(nerp::logging::Level::kWarn);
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
  const std::string who = nerp::dist::size() > 1
                              ? " (rank " + std::to_string(nerp::dist::rank()) + " of " +
                                    std::to_string(nerp::dist::size()) + ")"
                              : "";
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return finish(app.exit(e));
  } catch (const nerp::Error& e) {
    std::fprintf(stderr, "nerp%s: error: %s\n", who.c_str(), e.what());
    return finish(2);
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user gave that cannot be made or written (a file in the way, no permission,
    // a full disk): the user's to fix, so an error, not an internal one. Path first, as ours.
    std::fprintf(stderr, "nerp%s: error: %s: %s\n", who.c_str(), e.path1().string().c_str(),
                 e.code().message().c_str());
    return finish(2);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "nerp%s: error: out of memory\n", who.c_str());
    return finish(2);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nerp%s: internal error: %s\n", who.c_str(), e.what());
    return finish(3);
  }
  return finish(0);
}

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
// mpirun would do the whole job once per rank. (`train` shares the core trainer's batches; its
// collision trainer refuses to run on several ranks.)
bool runs_distributed(int argc, char** argv) {
  if (argc < 2) return false;
  const std::string command = argv[1];
  return command == "datagen" || command == "eval" || command == "train";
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
                   "nerp: error: %s runs on one process; under mpirun (%d ranks) only datagen, "
                   "eval and train share their work (run the others without mpirun)\n",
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
  // An error every rank holds (dist::error_agreed) ends each rank on its own; any other error of
  // an MPI job ends the whole job, since the other ranks would wait for this one.
  const auto fail = [&who](const std::string& message, int code, const char* kind = "error") {
    if (nerp::dist::size() > 1 && !nerp::dist::error_agreed())
      nerp::dist::abort(
          std::string(kind == std::string("error") ? "" : "internal error: ") + message, code);
    std::fprintf(stderr, "nerp%s: %s: %s\n", who.c_str(), kind, message.c_str());
    return finish(code);
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return finish(app.exit(e));
  } catch (const nerp::Error& e) {
    return fail(e.what(), 2);
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user gave that cannot be made or written (a file in the way, no permission,
    // a full disk): the user's to fix, so an error, not an internal one. Path first, as ours.
    return fail(e.path1().string() + ": " + e.code().message(), 2);
  } catch (const std::bad_alloc&) {
    return fail("out of memory", 2);
  } catch (const std::exception& e) {
    return fail(e.what(), 3, "internal error");
  }
  return finish(0);
}

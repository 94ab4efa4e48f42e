#pragma once
// `nerp plan` as a library function: one NeRP episode on one problem (a dataset's stored
// problem or a scene file), carried out by the teleport or the Panda executor, with its record
// in an output folder: config.yaml, plan.json (plan/plan_log.h), step-NN.png and episode.png
// (plan/plan_pictures.h), and with the Panda frames/step-NN-MMM.png and plan.avi
// (plan/panda_pictures.h). tools/cli/plan.cpp parses the command line and prints the result.
#include <cstdint>
#include <string>

#include "core/config.h"
#include "plan/episode.h"
#include "plan/panda_executor.h"
#include "plan/plan_settings.h"

namespace nerp::plan {

struct PlanRunOptions {
  std::string model;      // core-model run or model folder
  std::string collision;  // collision-net folder; required with planner.collision net
  // The problem: exactly one of data (with problem, 0-based) and scene (sim/scene_file.h).
  std::string data;
  std::int64_t problem = 0;
  std::string scene;
  std::string out;       // created; an existing non-empty folder needs force
  bool force = false;    // replace a previous plan's files in out (they are removed first)
  bool pictures = true;  // step and episode PNGs, the Panda's frames and video
};

struct PlanRunResult {
  EpisodeResult episode;
  std::string log;   // plan.json's path
  PandaStats panda;  // the Panda's counters (zero with the teleport executor)
  bool used_panda = false;
};

// Runs the episode. settings: as PlanSettings::load read them; with options.data the views use
// the dataset's camera as rendered (settings.episode.view is changed to it). resolved: the
// config as read (written to config.yaml and plan.json). With options.data the episode's
// stream is nerp eval's, Rng(seed).split(problem), so that a recorded eval episode replays.
// Prints one line per decision to stdout.
// throws: nerp::Error for bad options or inputs (an existing non-empty out without force), and
//         when the first observation shows no
//         object that matches the target view (after writing plan.json).
PlanRunResult run_plan(const PlanRunOptions& options, PlanSettings& settings,
                       const Config& resolved);

}  // namespace nerp::plan

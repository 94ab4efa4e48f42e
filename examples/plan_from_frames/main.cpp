// One NeRP decision from two camera frame folders, through nerp's installed library:
//   plan_from_frames MODEL COLLISION CONFIG CURRENT_FRAME TARGET_FRAME
// prints action.json's object (the move in the table, camera and base frames) on stdout.
#include <cstdio>
#include <exception>

#include "plan/frame_session.h"
#include "plan/plan_settings.h"
#include "sim/frame_folder.h"

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: %s MODEL COLLISION CONFIG CURRENT_FRAME TARGET_FRAME\n", argv[0]);
    return 2;
  }
  try {
    const nerp::plan::PlanSettings settings = nerp::plan::PlanSettings::load(argv[3], {});
    nerp::plan::FramePlanner planner(argv[1], argv[2], settings);
    const nerp::plan::FrameTarget target =
        planner.perceive_target(nerp::plan::read_frame(argv[5]), argv[5]);
    nerp::plan::SessionState state;
    state.seed = settings.seed;
    const nerp::plan::FrameAction action = planner.decide(
        target, nerp::plan::read_frame(argv[4]), argv[4], state, nerp::plan::LastExecution::kNone);
    std::printf("%s\n",
                nerp::plan::action_to_json(action, target, planner.model_hashes()).dump(2).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}

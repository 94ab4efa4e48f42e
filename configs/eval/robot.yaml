# The paper's real-robot tasks (V-C) in simulation (issue 19): the shipped planner with every
# move teleported and with every move carried out by the simulated Panda (grasp, MPPI, place),
# side by side, on three sets of problems the arm can reach, with the paper's real-robot budget
# |K| + 1 and the simulation budget 2|K|, 3 seeds. results.md adds the failed executions per
# mode (no grasp, no ik, collision, drop, no action).
#   nerp datagen --config configs/datagen-eval-workspace.yaml --out runs/eval/panda-5
#   nerp datagen --config configs/datagen-eval-swap.yaml --out runs/eval/swap
#   nerp datagen --config configs/datagen-eval-sort.yaml --out runs/eval/sort
#   nerp eval --config configs/eval/robot.yaml --out runs/eval-robot --jobs 2
# Tune on the validation sets (configs/datagen-val-{workspace,swap,sort}.yaml) with each
# problem set pointed there: problem_sets.swap.data=runs/val/swap, and so on.
base:
  file: ../plan/nerp.yaml
  sections: [planner, episode, teleport, panda]

table: none
runs: runs
problems: 200
seeds: [1, 2, 3]
primary_threshold: 0.005
only: []

problem_sets:
  workspace:
    data: "{runs}/eval/panda-5"
    datagen: "nerp datagen --config configs/datagen-eval-workspace.yaml --out {runs}/eval/panda-5"
  swap:
    data: "{runs}/eval/swap"
    datagen: "nerp datagen --config configs/datagen-eval-swap.yaml --out {runs}/eval/swap"
  sort:
    data: "{runs}/eval/sort"
    datagen: "nerp datagen --config configs/datagen-eval-sort.yaml --out {runs}/eval/sort"

methods:
  teleport:
    label: NeRP (ours), teleport, budget 2|K|
    policy: nerp
    model: models/default/core
    collision: models/default/collision
  panda:
    label: NeRP (ours), Panda, budget 2|K|
    policy: nerp
    executor: panda
    model: models/default/core
    collision: models/default/collision
  panda_physical:
    label: NeRP (ours), Panda, physical grasp, budget 2|K|
    policy: nerp
    executor: panda
    model: models/default/core
    collision: models/default/collision
    panda_overrides: [physical_grasp=true]   # force-limited fingers, friction; a slip is a drop
  teleport_k1:
    label: NeRP (ours), teleport, budget |K| + 1
    policy: nerp
    model: models/default/core
    collision: models/default/collision
    episode_overrides: [horizon=k+1]
  panda_k1:
    label: NeRP (ours), Panda, budget |K| + 1
    policy: nerp
    executor: panda
    model: models/default/core
    collision: models/default/collision
    episode_overrides: [horizon=k+1]

# --- what this evaluation changes in configs/plan/nerp.yaml (chosen on the validation sets,
# 60 problems each, seed 1; README "The Panda executor, measured") -----------------------------
planner:
  robot_aware: grasp         # objects no grasp takes are skipped and reported, not tried until the
                             # failure budget ends the episode: workspace failed executions 103 -> 66
                             # (no grasp 44 -> 0), 45 -> 46 solved; teleport rows are unaffected
episode:
  # perception.table: estimated, as configs/plan/nerp.yaml (a robot has no true table). Before 063ff49
  # this file kept the simulator's table: the estimate solved 83 of 120 workspace validation problems
  # (seeds 1, 2) against 94, because a tall object's top, tilted by the estimated frame's 1e-4 rad, lost
  # its grasps (the palm test); after that fix 92 against 96 (9 lost, 5 won of the 14 that differ),
  # swap 58 against 59, sort 56 against 56 (60, seed 1)
  failed_moves: keep_until_unblocked  # a success elsewhere leaves a blocked placement blocked:
                             # with guarded_place the same solved, failed executions 17 -> 14
                             # (workspace), 0 -> 0 (swap), 7 -> 6 (sort)
panda:
  undo_turns: true           # the next place of an object this executor turned tries first the yaw that turns
                             # it back (the view registration estimates a translation only): workspace 92 -> 96
                             # of 120 (seeds 1, 2; 4 won, none lost), swap 58 -> 58, sort 56 -> 56 (seed 1)
  guarded_place: true        # the place descent stops at the held object's first contact and
                             # releases it there: workspace solved 46 -> 48, failed executions
                             # 24 -> 17 (collision 16 -> 2); swap 59 -> 59, sort 56 -> 56 (11 -> 7)
  robot:
    base_offset: 0.30        # the 0.60 x 0.45 m table of these sets: 0.15 / 0.20 / 0.25 / 0.30 m
                             # left 59 / 81 / 75 / 49 "no ik" on the workspace set (0.15: 20 problems);
                             # sort set with grasp: 0.20 solved 55 (47 no ik), 0.30 57 (16)
  place_yaws_deg: [0, 20, -20, 40, -40]  # the held object may turn at the place, so that its fingers
                             # clear the goal's neighbours: "no ik" 54 -> 8 (workspace), 16 -> 4 (sort),
                             # solved 46 -> 46, 57 -> 56 ([0, +-45, +-90]: no ik 4 / 3, solved 40 / 53:
                             # the translation-only view registration misjudges turned objects)

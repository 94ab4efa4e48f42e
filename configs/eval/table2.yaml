# Paper Table II (V-A): NeRP, trained on 5 objects, on problems of 2, 3, 4, 6, 7 and 8 objects,
# 500 problems each, 3 evaluation seeds (5 objects is Table I). Make each set with
#   nerp datagen --config configs/datagen-eval.yaml --out runs/eval/objects-K scene.num_objects=K
#   nerp eval --config configs/eval/table2.yaml --out runs/eval-table2 --jobs 2
# The planner, the episode around every decision (perception, camera, horizon, success radii)
# and the executor are configs/plan/nerp.yaml's, inherited (core/config.h `base:`) so that
# each setting has one source of truth; its `seed` and `executor` are `nerp plan`'s own. NeRP
# methods change the planner with planner_overrides, any method its episode with
# episode_overrides; a key below changes it for every method.
base:
  file: ../plan/nerp.yaml
  sections: [planner, episode, teleport]

table: table2
runs: runs                   # substituted for {runs} below: runs=/work/runs on the command line
problems: 500                # the first N problems of every set; problems=50 for a quick run
seeds: [1, 2, 3]             # evaluation seeds: episode = Rng(seed).split(problem)
primary_threshold: 0.005     # steps and final error over the episodes successful at this radius
only: []                     # method names to run (empty: all), e.g. only=[expert,heuristic]

problem_sets:
  objects-2:
    label: 2 objects
    paper: "2"
    data: "{runs}/eval/objects-2"
    datagen: "nerp datagen --config configs/datagen-eval.yaml --out {runs}/eval/objects-2 scene.num_objects=2"
  objects-3:
    label: 3 objects
    paper: "3"
    data: "{runs}/eval/objects-3"
    datagen: "nerp datagen --config configs/datagen-eval.yaml --out {runs}/eval/objects-3 scene.num_objects=3"
  objects-4:
    label: 4 objects
    paper: "4"
    data: "{runs}/eval/objects-4"
    datagen: "nerp datagen --config configs/datagen-eval.yaml --out {runs}/eval/objects-4 scene.num_objects=4"
  objects-6:
    label: 6 objects
    paper: "6"
    data: "{runs}/eval/objects-6"
    datagen: "nerp datagen --config configs/datagen-eval.yaml --out {runs}/eval/objects-6 scene.num_objects=6"
  objects-7:
    label: 7 objects
    paper: "7"
    data: "{runs}/eval/objects-7"
    datagen: "nerp datagen --config configs/datagen-eval.yaml --out {runs}/eval/objects-7 scene.num_objects=7"
  objects-8:
    label: 8 objects
    paper: "8"
    data: "{runs}/eval/objects-8"
    datagen: "nerp datagen --config configs/datagen-eval.yaml --out {runs}/eval/objects-8 scene.num_objects=8"

methods:
  nerp:
    label: NeRP (ours)
    policy: nerp
    paper: nerp
    model: models/default/core            # core-model folder: nerp train run or nerp export (the shipped one)
    collision: models/default/collision   # collision-net run/export folder | geometric | none

# --- what this evaluation changes in configs/plan/nerp.yaml --------------------------------
planner:
  threads: 0                 # ignored (with --jobs > 1 every worker runs its GEMMs on one thread);
                             # 0 as before the inheritance, so recorded evaluations still resume

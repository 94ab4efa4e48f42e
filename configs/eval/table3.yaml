# Paper Table III (V-B): ablations of NeRP on the 5-object problems of Table I. w/o dropout:
# the model trained without dropout (configs/train/nerp-no-dropout.yaml); without that run,
# use the default model with deterministic proposals (planner_overrides: [proposals=
# deterministic]). w/o object selector: a random node not at its goal. w/o goal net: a random
# collision-free proposal.
#   nerp eval --config configs/eval/table3.yaml --out runs/eval-table3 --jobs 2
# The planner, the episode around every decision (perception, camera, horizon, success radii)
# and the executor are configs/plan/nerp.yaml's, inherited (core/config.h `base:`) so that
# each setting has one source of truth; its `seed` and `executor` are `nerp plan`'s own. NeRP
# methods change the planner with planner_overrides, any method its episode with
# episode_overrides; a key below changes it for every method.
base:
  file: ../plan/nerp.yaml
  sections: [planner, episode, teleport]

table: table3
runs: runs                   # substituted for {runs} below: runs=/work/runs on the command line
problems: 500                # the first N problems of every set; problems=50 for a quick run
seeds: [1, 2, 3]             # evaluation seeds: episode = Rng(seed).split(problem)
primary_threshold: 0.005     # steps and final error over the episodes successful at this radius
only: []                     # method names to run (empty: all), e.g. only=[expert,heuristic]

problem_sets:
  objects-5:
    data: "{runs}/eval/objects-5"
    datagen: "nerp datagen --config configs/datagen-eval.yaml --out {runs}/eval/objects-5"

methods:
  nerp:
    label: NeRP (ours)
    policy: nerp
    paper: nerp
    model: models/default/core            # core-model folder: nerp train run or nerp export (the shipped one)
    collision: models/default/collision   # collision-net run/export folder | geometric | none
  no_dropout:
    label: w/o Dropout
    policy: nerp
    paper: no_dropout
    model: "{runs}/nerp-no-dropout"         # or {runs}/nerp-default with the override below
    collision: models/default/collision
    planner_overrides: [proposals=deterministic]
  no_selector:
    label: w/o OS h_Φ
    policy: nerp
    paper: no_selector
    model: models/default/core
    collision: models/default/collision
    planner_overrides: [selector=random]
  no_goal:
    label: w/o GS r_Ψ
    policy: nerp
    paper: no_goal
    model: models/default/core
    collision: models/default/collision
    planner_overrides: [goal=random]

# --- what this evaluation changes in configs/plan/nerp.yaml --------------------------------
planner:
  threads: 0                 # ignored (with --jobs > 1 every worker runs its GEMMs on one thread);
                             # 0 as before the inheritance, so recorded evaluations still resume

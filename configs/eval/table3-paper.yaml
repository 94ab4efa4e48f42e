# Paper Table III (V-B) in both modes: NeRP and its ablations (w/o dropout, w/o object selector,
# w/o goal net) with Algorithm 1 as the paper gives it ("paper" rows) and with the shipped
# planner of configs/plan/nerp.yaml ("shipped" rows), on the 5-object problems of Table I.
#   nerp datagen --config configs/datagen-eval.yaml --out runs/eval/objects-5
#   nerp train --config configs/train/nerp-no-dropout.yaml --data runs/data --out runs/nerp-no-dropout
#   nerp train --config configs/train/nerp-occupancy-no-dropout.yaml --data runs/data \
#     --out runs/nerp-occupancy-no-dropout
#   nerp eval --config configs/eval/table3-paper.yaml --out runs/eval-table3-paper --jobs 2
# (tune on the validation set first: problem_sets.objects-5.data=runs/val/objects-5, made with
# configs/datagen-val.yaml).
#
# Paper mode (`mode: paper`, plan/planner_config.h PaperMode): the six switches of
# configs/plan/nerp.yaml that are not in the paper are off, as if the row had planner_overrides
# [goal_snap_radius=0, skip_nodes_at_goal=false, failed_move_radius=0, storage_fallback=false]
# and episode_overrides [perception.node_position=centroid, perception.registration.enabled=
# false] before its own. Rules that remain and are not lines of Algorithm 1:
# - stop_tolerance 3 mm: the planner stops when every node's observed ||p_t - p_T|| is below it.
#   The algorithm only ends when h = 0; without a stop a solved scene would spend the rest of the
#   budget on moves (the paper's "without r_Psi ... without terminating" implies a stop).
# - resample_tries 3: when every proposal of a rollout step is rejected, the node and the
#   proposals are drawn again (Algorithm 1 leaves B' empty with no rule for it); then the step
#   gives no action, which the runner counts as a failed step that costs no budget (IV-C).
# - table_margin: a proposal whose moved cloud leaves the table is rejected like a colliding one.
# - collision_margin and collision_check best_first: pairs whose cloud boxes are apart skip
#   u_xi, and the proposals go to u_xi best goal score first; both choose the same delta as
#   checking every pair (up to u_xi's random input subsample), they only check fewer.
#
# The w/o dropout rows use a model trained without dropout (configs/train/nerp-no-dropout.yaml,
# as the paper's ablation). The dropout model with deterministic proposals (dropout off at
# planning time) is a different ablation and has rows of its own ("deterministic").
base:
  file: ../plan/nerp.yaml
  sections: [planner, episode, teleport]

table: table3
title: "Ablations of NeRP's components in paper and shipped mode (paper Table III)"
runs: runs                   # substituted for {runs} below: runs=/work/runs on the command line
problems: 200                # the first N problems of every set (issue 15: >= 200 x 3 seeds)
seeds: [1, 2, 3]             # evaluation seeds: episode = Rng(seed).split(problem)
primary_threshold: 0.005     # steps and final error over the episodes successful at this radius
only: []                     # method names to run (empty: all), e.g. only=[nerp_paper,no_goal_paper]

problem_sets:
  objects-5:
    data: "{runs}/eval/objects-5"
    datagen: "nerp datagen --config configs/datagen-eval.yaml --out {runs}/eval/objects-5"

methods:
  # Paper-mode rows: the core nets of models/paper-mode/core (configs/train/nerp-occupancy.yaml,
  # centroid nodes as the paper's perception gives them); shipped rows: models/default/core.
  # --- paper mode: Algorithm 1 as the paper gives it ------------------------------------------
  nerp_paper:
    label: NeRP (paper mode)
    policy: nerp
    paper: nerp
    model: models/paper-mode/core
    collision: models/default/collision
    mode: paper
  no_dropout_paper:
    label: w/o Dropout (paper mode)
    policy: nerp
    paper: no_dropout
    model: "{runs}/nerp-occupancy-no-dropout"
    train: "nerp train --config configs/train/nerp-occupancy-no-dropout.yaml --data {runs}/data --out {runs}/nerp-occupancy-no-dropout"
    collision: models/default/collision
    mode: paper
    planner_overrides: [proposals=deterministic]
  deterministic_paper:
    label: Dropout model, deterministic proposals (paper mode)
    policy: nerp
    model: models/paper-mode/core
    collision: models/default/collision
    mode: paper
    planner_overrides: [proposals=deterministic]
  no_selector_paper:
    label: w/o OS h_Φ (paper mode)
    policy: nerp
    paper: no_selector
    model: models/paper-mode/core
    collision: models/default/collision
    mode: paper
    planner_overrides: [selector=random]
  no_goal_paper:
    label: w/o GS r_Ψ (paper mode)
    policy: nerp
    paper: no_goal
    model: models/paper-mode/core
    collision: models/default/collision
    mode: paper
    planner_overrides: [goal=random]
  # --- shipped mode: configs/plan/nerp.yaml as it is ------------------------------------------
  nerp:
    label: NeRP (shipped)
    policy: nerp
    paper: nerp
    model: models/default/core
    collision: models/default/collision
  no_dropout:
    label: w/o Dropout (shipped)
    policy: nerp
    paper: no_dropout
    model: "{runs}/nerp-no-dropout"
    train: "nerp train --config configs/train/nerp-no-dropout.yaml --data {runs}/data --out {runs}/nerp-no-dropout"
    collision: models/default/collision
    planner_overrides: [proposals=deterministic]
  deterministic:
    label: Dropout model, deterministic proposals (shipped)
    policy: nerp
    model: models/default/core
    collision: models/default/collision
    planner_overrides: [proposals=deterministic]
  no_selector:
    label: w/o OS h_Φ (shipped)
    policy: nerp
    paper: no_selector
    model: models/default/core
    collision: models/default/collision
    planner_overrides: [selector=random]
  no_goal:
    label: w/o GS r_Ψ (shipped)
    policy: nerp
    paper: no_goal
    model: models/default/core
    collision: models/default/collision
    planner_overrides: [goal=random]

planner:
  threads: 0                 # ignored (with --jobs > 1 every worker runs its GEMMs on one thread)

# Paper Table II (V-A): NeRP, trained on 5 objects, on problems of 2, 3, 4, 6, 7 and 8 objects,
# 500 problems each, 3 evaluation seeds (5 objects is Table I). Make each set with
#   nerp datagen --config configs/datagen-eval.yaml --out runs/eval/objects-K scene.num_objects=K
#   nerp eval --config configs/eval/table2.yaml --out runs/eval-table2 --jobs 2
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

# --- shared by every method -------------------------------------------------------------
# NeRP's planner (as configs/plan/nerp.yaml; NeRP methods change it with planner_overrides).
# `threads` is ignored: with --jobs > 1 every worker runs its GEMMs on one thread.
planner:
  n_rollouts: 16
  num_proposals: 16
  stop_tolerance: 0.003
  selector: model            # model | random
  goal: model                # model | random
  proposals: stochastic      # stochastic | deterministic
  collision: net             # net | none
  collision_check: best_first
  collision_chunk: 2
  collision_threshold: 0.15
  collision_margin: 0.02
  collision_points: 0
  table_margin: 0.005
  resample_tries: 3
  placement_k: 8
  placement_radius: 0.05
  goal_snap_radius: 0.10     # not in the paper (configs/plan/nerp.yaml); 0 = the paper's planner
  skip_nodes_at_goal: true   # not in the paper (configs/plan/nerp.yaml); false = the paper's planner
  failed_move_radius: 0.03   # not in the paper (configs/plan/nerp.yaml); 0 = the paper's planner
  storage_fallback: true     # not in the paper (configs/plan/nerp.yaml); false = the paper's planner
  storage_candidates: 32
  storage_rounds: 4
  threads: 0

# The simulated episode around every decision (plan/episode.h), as configs/plan/nerp.yaml.
episode:
  horizon: 2k                # 2k (simulation) | k+1 (the paper's real-robot budget)
  max_failed_executions: 3
  thresholds: [0.005, 0.01, 0.02]
  new_pose_per_observation: false
  render_scale: 0.5          # as the datasets were rendered (configs/datagen-eval.yaml)
  perception:
    segmentation:
      method: pcl            # pcl | oracle
      oracle_min_points: 1
    alignment: features      # features | oracle
    node_position: top       # not in the paper (configs/plan/nerp.yaml); centroid = its ComputeMean
    registration:            # not in the paper (configs/plan/nerp.yaml): p_T - p_t as both views agree
      enabled: true
    features:
      max_cost: 0.5
  camera:
    width: 640
    height: 480
    fx: 600
    fy: 600
    cx: 319.5
    cy: 239.5
    distance: [0.7, 1.1]
    elevation_deg: [40, 75]
    azimuth_deg: [-180, 180]
    look_at_jitter: 0.05
    noise:
      sigma_const: 0.0
      sigma_quad: 0.0
      dropout: 0.0

# The executor, as configs/plan/nerp.yaml: released 2 mm above its resting height. Dropped from
# 3 cm, objects bounce, walk and tip: the model-based expert then solved 50% instead of 100% of
# 50 five-object problems at 5 mm (configs/eval/table1.yaml, only=[expert]).
teleport:
  drop_height: 0.002
  max_time: 2.0
  max_rest_height: 0.005

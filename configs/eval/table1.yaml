# Paper Table I (V-A): NeRP against the model-based expert and the classical heuristic and
# random baselines on 500 unseen 5-object problems, 3 evaluation seeds.
#   nerp datagen --config configs/datagen-eval.yaml --out runs/eval/objects-5
#   nerp eval --config configs/eval/table1.yaml --out runs/eval-table1 --jobs 2
table: table1
runs: runs                   # substituted for {runs} below: runs=/work/runs on the command line
problems: 500                # the first N problems of every set; problems=50 for a quick run
seeds: [1, 2, 3]             # evaluation seeds: episode = Rng(seed).split(problem)
primary_threshold: 0.005     # steps and final error over the episodes successful at this radius
only: []                     # method names to run (empty: all), e.g. only=[expert,heuristic]

problem_sets:
  objects-5:
    data: "{runs}/eval/objects-5"
    datagen: "nerp datagen --config configs/datagen-eval.yaml --out {runs}/eval/objects-5"

# Every method gets the same budget, h = 2|K| decisions (episode.horizon; the expert "with
# the same step length limit as NeRP", paper V-A). The paper's step counts for the classical
# baselines (13.6 and 42.8 on average) exceed 2|K| = 10, so it apparently did not cap them;
# methods.<name>.episode_overrides changes one method's episode settings.
methods:
  expert:
    label: Model-based expert
    policy: expert
    paper: expert
    settings:                  # as configs/datagen.yaml's expert, plus its goal test
      storage_gap: 0.01
      edge_margin: 0.01
      storage_attempts: 200
      reselect_each_step: false
      goal_tolerance: 0.001    # true base centre this close to the goal (metres): at the goal
  nerp:
    label: NeRP (ours)
    policy: nerp
    paper: nerp
    model: models/default/core            # core-model folder: nerp train run or nerp export (the shipped one)
    collision: models/default/collision   # collision-net run/export folder | geometric | none
  nerp_panda:                # the same planner, every move carried out by the simulated Panda
    label: NeRP (ours), Panda executor
    policy: nerp
    paper: nerp
    executor: panda          # teleport (default) | panda: grasp, MPPI, place (section panda)
    model: models/default/core
    collision: models/default/collision   # the planner's u_xi, also the Panda's held-object check
  heuristic:
    label: Classical (heuristic, parallelized)
    policy: heuristic
    paper: heuristic
    collision: models/default/collision   # a collision-net run/export folder | geometric | none
    settings:
      goal_tolerance: 0.003    # as the planner's stop_tolerance
      storage_candidates: 32   # storage placements checked in one batched collision query
      storage_rounds: 4
      collision_threshold: 0.5
      collision_margin: 0.02
      table_margin: 0.005
  random:
    label: Classical (random, parallelized)
    policy: random
    paper: random
    collision: models/default/collision
    settings:
      n_rollouts: 4            # the planner uses 16 (configs/plan/nerp.yaml); measured with 4
      goal_tolerance: 0.003
      storage_candidates: 16
      storage_rounds: 4
      collision_threshold: 0.5
      collision_margin: 0.02
      table_margin: 0.005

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

# The Panda executor of the methods with executor: panda (plan/panda_executor.h), as
# configs/plan/nerp.yaml. Failures (no grasp, no ik, collision, timeout, placement) give
# the horizon back; results.md counts them per method ("Execution failures").
panda:
  robot:                     # base_x, base_y, base_yaw_deg fix the base (table frame); without
    base_offset: 0.2         # them it stands this far outside the middle of a long table edge
                           # (80 random moves: 0.05 m 34 ok / 27 no ik, 0.2 m 59 ok / 4 no ik)
  grasp:                     # plan/grasp.h GraspParams
    margin: 0.005            # opening = object width + 2 margin <= 0.08 (0.01: most objects too wide)
    rim_grasps: true         # hollow objects (bowls, mugs) by the rim when no ordinary grasp fits
  approach_height: 0.1       # pre-grasp / pre-place this far above
  lift_height: 0.15          # carry the object with its bottom this high above the table
  waypoint_tolerance: 0.005  # MPPI reached a waypoint (TCP position, metres)
  max_control_steps: 400     # per motion segment; more is a timeout
  arm_clearance: 0.01        # the arm closer than this to the scene costs / fails
  collision_threshold: 0.5   # u_xi probability above which the held object collides
  collision_margin: 0.02     # bounding spheres farther apart skip the net
  max_placements: 8          # placement points (Algorithm 1 lines 34-38) tried, cheapest first
  mppi:
    samples: 64              # K
    horizon: 16              # T

# Paper Table I (V-A): NeRP against the model-based expert and the classical heuristic and
# random baselines on 500 unseen 5-object problems, 3 evaluation seeds.
#   nerp datagen --config configs/datagen-eval.yaml --out runs/eval/objects-5
#   nerp eval --config configs/eval/table1.yaml --out runs/eval-table1 --jobs 2
# The planner, the episode around every decision (perception, camera, horizon, success radii)
# and the executors are configs/plan/nerp.yaml's, inherited (core/config.h `base:`) so that
# each setting has one source of truth; its `seed` and `executor` are `nerp plan`'s own. NeRP
# methods change the planner with planner_overrides, any method its episode with
# episode_overrides; a key below changes it for every method.
base:
  file: ../plan/nerp.yaml
  sections: [planner, episode, teleport, panda]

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
  # Algorithm 1 as the paper gives it: the six switches of configs/plan/nerp.yaml that are not
  # in the paper, off (configs/eval/table3-paper.yaml lists the rules that remain, and why).
  # Its core nets are models/paper-mode/core (configs/train/nerp-occupancy.yaml: trained on
  # centroid nodes, the paper's perception), chosen on validation (README "The networks").
  nerp_paper:
    label: NeRP, the paper's Algorithm 1
    policy: nerp
    paper: nerp
    model: models/paper-mode/core
    collision: models/default/collision
    mode: paper              # plan/planner_config.h PaperMode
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
  # The baselines matched to what NeRP's planner gets that is not its learned part (issue 15):
  # match_planner reads from the planner section its collision test (eps = collision_threshold,
  # collision_margin, table_margin), stop_tolerance as the goal tolerance, its storage search
  # (storage_candidates, storage_rounds), its failed-move memory (failed_move_radius), and no
  # action instead of giving up when nothing can be moved (the runner asks again, up to
  # episode.max_failed_executions in a row, as for the planner); the random one also its
  # n_rollouts.
  heuristic_matched:
    label: Classical (heuristic), matched to NeRP's planner
    policy: heuristic
    collision: models/default/collision
    settings: {match_planner: true}
  random_matched:
    label: Classical (random), matched to NeRP's planner
    policy: random
    collision: models/default/collision
    settings: {match_planner: true}
  nerp_table_true:           # the simulator's true table instead of the one perceived in the target
    label: NeRP (ours), the simulator's table   # view (the default since issue 18)
    policy: nerp
    paper: nerp
    model: models/default/core
    collision: models/default/collision
    episode_overrides: [perception.table=true]
  nerp_depth_noise:          # an L515-like depth image: sigma = 1 mm + 2 mm/m^2, 0.25 mm steps (issue 18)
    label: NeRP (ours), depth noise 1 mm + 2 mm/m², 0.25 mm steps
    policy: nerp
    paper: nerp
    model: models/default/core
    collision: models/default/collision
    episode_overrides: [camera.noise.sigma_const=0.001, camera.noise.sigma_quad=0.002,
                        camera.noise.quantisation=0.00025]

# --- what this evaluation changes in configs/plan/nerp.yaml --------------------------------
planner:
  threads: 0                 # ignored (with --jobs > 1 every worker runs its GEMMs on one thread);
                             # 0 as before the inheritance, so recorded evaluations still resume

# Unseen objects: NeRP and the baselines on 5-object problems whose objects all come from the
# held-out families (cone, bottle, irregular) that training never saw. The paper shows this
# only on the real robot (V-C); there is no paper table to compare with.
#   nerp datagen --config configs/datagen-eval-unseen.yaml --out runs/eval/unseen-5
#   nerp eval --config configs/eval/unseen.yaml --out runs/eval-unseen --jobs 2
# The planner, the episode around every decision (perception, camera, horizon, success radii)
# and the executor are configs/plan/nerp.yaml's, inherited (core/config.h `base:`) so that
# each setting has one source of truth; its `seed` and `executor` are `nerp plan`'s own. NeRP
# methods change the planner with planner_overrides, any method its episode with
# episode_overrides; a key below changes it for every method.
base:
  file: ../plan/nerp.yaml
  sections: [planner, episode, teleport]

table: unseen
runs: runs                   # substituted for {runs} below: runs=/work/runs on the command line
problems: 500                # the first N problems of every set; problems=50 for a quick run
seeds: [1, 2, 3]             # evaluation seeds: episode = Rng(seed).split(problem)
primary_threshold: 0.005     # steps and final error over the episodes successful at this radius
only: []                     # method names to run (empty: all), e.g. only=[expert,heuristic]

problem_sets:
  unseen-5:
    data: "{runs}/eval/unseen-5"
    datagen: "nerp datagen --config configs/datagen-eval-unseen.yaml --out {runs}/eval/unseen-5"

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

# --- what this evaluation changes in configs/plan/nerp.yaml --------------------------------
planner:
  threads: 0                 # ignored (with --jobs > 1 every worker runs its GEMMs on one thread);
                             # 0 as before the inheritance, so recorded evaluations still resume

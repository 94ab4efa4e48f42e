# NeRP planning (Algorithm 1, paper IV-C) and the simulated episode around it: used by
# `nerp plan` and `nerp bench plan` (and the evaluation harness). Lengths in metres, angles in
# degrees. Override any key on the command line: planner.n_rollouts=8 episode.horizon=k+1.
seed: 0                      # the episode's random stream (rollouts, dropout masks, camera noise)
executor: teleport           # teleport (section teleport) | panda (section panda); --executor

# Defaults measured on the first 20 problems of the 5-object evaluation set (nerp eval, seed 1,
# runs/nerp-default + runs/collision-default, pcl + features perception); time per decision from
# `nerp bench plan` (one process, one thread, 5 objects):
#   n_rollouts  B   eps   success 1 cm / 2 cm   failed executions   median time
#    4          16  0.5    0% / 45%                 38               0.10 s
#    8          16  0.5   15% / 65%                 35               0.15 s
#   16          16  0.5   25% / 75%                 25               0.22 s
#    8          32  0.5   10% / 65%                 40                 -
#   16          16  0.3   15% / 60%                 13                 -
#   16          16  0.15  25% / 90%                  1               0.17-0.19 s (8 objects: 0.45 s)
# (5 mm: 0-5% everywhere; the core model's goal moves are off by ~5 cm before replanning, and
# the 2k budget runs out in corrections.) collision_check all instead of best_first: the same
# decisions, 206 instead of 126 net pairs per decision, +0.02 s.
# More rollouts is what buys precision (the executed first step is the best of n_rollouts
# imagined sequences); more proposals did not help. Measured at 1c9f6bc, with the paper's planner
# and perception: the keys marked NOT in the paper below did not exist yet (all off). The numbers
# at the current settings are in the README ("Planning, measured").
planner:
  n_rollouts: 16             # imagined action sequences per decision
  num_proposals: 16          # B: delta proposals per imagined step (replicas of z_i)
  stop_tolerance: 0.003      # stop when every node's observed ||p_t - p_T|| is below this
  # Ablations (Table III): selector random = a random node not yet at its goal; goal random =
  # a random collision-free proposal; proposals deterministic = dropout off at planning time
  # (all B proposals identical). collision none skips u_xi (tests only).
  selector: model            # model | random
  goal: model                # model | random
  proposals: stochastic      # stochastic | deterministic
  collision: net             # net | none
  # Which proposals go to the collision net: all (Algorithm 1 as written) or best_first (the
  # highest goal score first, collision_chunk per rollout per round, until one is free). Both
  # choose the same delta (up to the net's random input subsample); best_first scores fewer.
  collision_check: best_first
  collision_chunk: 2
  collision_threshold: 0.15  # epsilon: reject when u_xi's collision probability exceeds it; low
                             # because clouds are partial (0.5 let placements hit unseen sides)
  collision_margin: 0.02     # pairs whose cloud boxes are farther apart skip the net
  collision_points: 0        # points per net input; 0 = the collision net's training value
  table_margin: 0.005        # a moved cloud's footprint stays this far inside the table edge
  resample_tries: 3          # draws of node and proposals when every proposal is rejected
  placement_k: 8             # Algorithm 1 line 37: k nearest placements to p_best ...
  placement_radius: 0.05     # ... within this ball
  goal_snap_radius: 0.10     # NOT in the paper (0 = the paper's planner): a proposed delta within this of the
                             # node's imagined p_T - p_t becomes p_T - p_t, in every rollout step, before the checks
  skip_nodes_at_goal: true   # NOT in the paper: the selector's Mult(rho) leaves out nodes already within stop_tolerance
  failed_move_radius: 0.03   # NOT in the paper: a move that failed in execution is not proposed again (its object to
                             # within this radius of the same place) until the scene changes; 0 = off (500 problems,
                             # seed 1: 37 of NeRP's 44 failures were the same failed placement tried three times)
  storage_fallback: true     # NOT in the paper: when every proposal of every rollout is rejected, store a node (selector's
                             # order) at a free spot clear of the other targets instead of no action (false = paper)
  storage_candidates: 32     # storage_fallback: spots per batched collision query ...
  storage_rounds: 4          # ... and queries per node
  robot_aware: false         # NOT in the paper (issue 19), with the Panda executor: off (false) | grasp: skip and
                             # report objects no grasp of their observed cloud takes, stop when only they are left |
                             # full: also reject moves the arm cannot make (pick or place out of reach, the hand's
                             # descent blocked). full cut the Panda's failed executions 55 -> 29 on 30 validation
                             # workspace problems but solved 16, not 22 (README "The Panda executor"); the robot
                             # tasks (configs/eval/robot.yaml) use grasp
  threads: 1                 # GEMM threads (0 = all): the GEMMs are small, a 2nd core barely helps

episode:
  horizon: 2k                # 2k (simulation) | k+1 (the paper's real-robot budget)
  max_failed_executions: 3   # in a row (each gives the horizon back); then the episode ends
  thresholds: [0.005, 0.01, 0.02]  # success radii: every object's true centroid within it
  new_pose_per_observation: false  # false: one camera pose per problem (a fixed camera)
  render_scale: 0.5          # views rendered at camera.width/height times this (as datagen)
  perception:
    segmentation:
      method: pcl            # pcl (RANSAC table, Euclidean + colour clusters) | oracle (ids)
      oracle_min_points: 1
    alignment: features      # features (descriptors + Hungarian) | oracle (instance ids)
    table: estimated         # estimated: perceived in the target view (RANSAC plane, its rectangle grown under the
                             # objects on it, x along the base's x; graph/table_estimate.h), the planner working in
                             # that frame, as a robot must | true: the simulator's table (configs/eval/table1.yaml's
                             # nerp_table_true row). Frames (nerp plan --current, serve, Python) always estimate.
                             # 600 validation episodes (200 x 3 seeds): true 95.67%, estimated 95.00% at 5 mm
                             # (93.83% with the inliers' rectangle alone, minAreaRect's axes; README "Use it on your robot").
    # table_estimate: {plane_distance: 0.006, plane_iterations: 500, max_tilt_deg: 30, min_inliers: 500,
    #                  cover_objects: true, cover_margin: 0.01, rest_height: 0.02}
    node_position: top       # NOT in the paper (centroid = its ComputeMean): node xy = mean of the points within
                             # top_band of the highest; the top is seen from every camera, so p_T - p_t does not carry
                             # the partial view's bias (30 eval problems: 5 mm success 70% -> 80%, steps 10.0 -> 7.9)
    top_band: 0.01
    registration:            # NOT in the paper: p_T moved so that p_T - p_t is the translation both views agree on
      enabled: true          # (plan/view_registration.h): points the other camera could not see (cut by the image
                             # border, hidden by a neighbour) do not vote, so the border/occlusion bias of the two
                             # partial views is gone (50 eval problems, seed 1: 5 mm success 76% -> 98%)
      window: 0.04           # search p_T - p_t +- this (metres) in x and y
      coarse_step: 0.004     # first grid step; two finer grids follow (1 mm, 0.25 mm)
      depth_tolerance: 0.005 # a moved point this close to the depth the other camera measured agrees
      unknown_cost: 0.2      # cost of a point the other view cannot show (a contradiction costs 1)
      max_points: 300        # per cloud
      min_votes: 30          # fewer points seen by both cameras: keep p_T - p_t
    features:
      max_cost: 0.5          # descriptor distance above which two segments never match
  camera:                    # as configs/datagen.yaml (the views the model was trained on)
    width: 640
    height: 480
    fx: 600
    fy: 600
    cx: 319.5
    cy: 239.5
    distance: [0.7, 1.1]     # random poses (--scene without a camera pose, new poses per view)
    elevation_deg: [40, 75]
    azimuth_deg: [-180, 180]
    look_at_jitter: 0.05
    noise:
      sigma_const: 0.0
      sigma_quad: 0.0
      dropout: 0.0

teleport:                    # the executor: move by delta, drop and settle (Bullet)
  drop_height: 0.002        # released this far above its resting height (3 cm makes cylinders walk ~4 mm)
  max_time: 2.0
  max_rest_height: 0.005     # lowest point higher than this above the table: it rests on an object

panda:                       # the executor `panda` (plan/panda_executor.h): grasp, MPPI, place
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
  # place_yaws_deg: [0]      # turns of the held object tried in order at each placement point
  # physical_grasp: false    # true: force-limited fingers hold the object by friction, a slip
                             # is a "drop" (grip.force 70 N, grip.friction 0.8; docs/design.md §9)
  mppi:                      # plan/mppi.h; `nerp bench mppi` times a control step at these
    samples: 64              # K
    horizon: 16              # T

# Evaluation problems for `nerp eval` (configs/eval/table1.yaml, table2.yaml, table3.yaml):
# configs/datagen.yaml with a seed disjoint from training (training data uses seed 0, whose
# problem i is Rng(0).split(i); these are Rng(1000).split(i)) and 500 problems, as the paper's
# evaluation. Make the sets with (the object count per set as an override):
#   nerp datagen --config configs/datagen-eval.yaml --out runs/eval/objects-5
#   nerp datagen --config configs/datagen-eval.yaml --out runs/eval/objects-3 scene.num_objects=3
# These are TEST problems: run only to report, after every choice was made on the validation
# problems of configs/datagen-val.yaml (this generator, another seed).
seed: 1000            # problem i's randomness is Rng(seed).split(i)
problems: 500         # generator indices 0..problems-1 (scenes the sampler cannot make are skipped)

datagen:
  problems_per_shard: 250   # shard-NNNNN.h5 files; a shard is the unit of resume
  points_per_object: 256    # each segmented object cloud resampled to this many points
  render_scale: 0.5         # views rendered at camera.width/height times this (320x240)
  new_pose_per_observation: false  # false: one random camera pose per problem (a fixed camera)
  families: train           # train | held_out (unseen-object evaluation data)

objects:
  # Families drawn for training scenes; the held-out ones are for unseen-object evaluation.
  train_families: [box, cylinder, ellipsoid, bowl, mug]
  held_out_families: [cone, bottle, irregular]
  scale: 1.0            # multiplies every length of the built-in shape ranges

scene:
  num_objects: 5        # 2..8
  table_size_x: [0.6, 0.9]
  table_size_y: [0.45, 0.7]
  table_thickness: 0.04
  min_gap: 0.01         # clearance between objects, initial and target arrangements
  edge_margin: 0.01     # clearance from the table edge
  random_target_yaw: false  # false: objects keep their yaw, moves are translations (delta in R^3)
  placement_attempts: 200
  layout_attempts: 20
  target_attempts: 50

expert:
  max_steps: 0          # 0: 2N, NeRP's horizon in simulation
  storage_gap: 0.01
  edge_margin: 0.01
  storage_attempts: 200
  reselect_each_step: false

camera:
  width: 640            # RealSense L515-like; datagen may scale down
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

task: collision
model:
  num_points: 128
  max_neighbours: 64
  sa1_ratio: 0.5
  sa1_radius: 0.4
  sa1_hidden: [32, 32, 64]
  sa2_ratio: 0.25
  sa2_radius: 0.6
  sa2_hidden: [128, 128]
  global_hidden: [256, 512]
  head_hidden: [256, 128]
optim:
  lr: 0.01
  lr_decay: 0.0
  weight_decay: 0.0
  initial_accumulator_value: 0.0
  eps: 1.0e-10
train:
  seed: 0
  batch: 32
  epochs: 2
  threads: 1
  augment_yaw: true
  log_every: 100
  val_every: 2000
  checkpoint_every: 1000
  keep_checkpoints: 3
metrics:
  threshold: 0.5
pairs:
  pairs_per_problem: 20
  views_per_problem: 3
  pairs_per_contact: 2
  near_fraction: 0.7
  far_fraction: 0.15
  near_scale: 0.01
  near_max: 0.05
  far_min: 0.02
  far_max: 0.10
  deep_min: 0.02
  deep_max: 0.06
  z_jitter: 0.0
  tolerance: 1.0e-4
data:
  val_fraction: 0.1
  max_val_pairs: 0
  path: "/work/runs/data7000"

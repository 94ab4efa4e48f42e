model:
  occupancy_features: true
  coordinate_scale: 0.25
  relative_delta: true
  storage_delta_weight: 4
  hidden: 512
  selector_hidden: [512, 256]
  delta_hidden: [512, 384, 256, 128]
  goal_hidden: [512, 256]
  delta_dropout: 0.5
data:
  storage_target: nearest_free
  storage_gap: 0.01
  storage_edge_margin: 0.01
  goal_negatives: 4
  goal_negative_scale: 0.02
  goal_positive_radius: 0.004
  alignment: oracle
  features:
    max_cost: 0.5
    hue_bins: 18
    sat_bins: 4
    value_bins: 8
    weight_hue_sat: 1.0
    weight_value: 0.25
    weight_shape: 1.0
  val_fraction: 0.1
  path: "/work/runs/data"
  node_position: "centroid"
  top_band: 0.01
train:
  threads: 1
  epochs: 6
  seed: 0
  batch: 64
  log_every: 50
  val_every: 500
  checkpoint_every: 500
  keep_checkpoints: 3
optim:
  lr: 0.01
  lr_decay: 0.0
  weight_decay: 0.0
  initial_accumulator_value: 0.0
  eps: 1.0e-10
task: "core"

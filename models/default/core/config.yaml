model:
  hidden: 512
  selector_hidden: [512, 256]
  delta_hidden: [512, 384, 256, 128]
  goal_hidden: [512, 256]
  delta_dropout: 0.5
optim:
  lr: 0.01
  lr_decay: 0.0
  weight_decay: 0.0
  initial_accumulator_value: 0.0
  eps: 1.0e-10
train:
  seed: 0
  batch: 64
  epochs: 30
  threads: 0
  log_every: 50
  val_every: 500
  checkpoint_every: 500
  keep_checkpoints: 3
data:
  alignment: oracle
  val_fraction: 0.1
  path: "/work/runs/data7000"

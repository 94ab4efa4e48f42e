# The collision net u_ξ (paper IV-E, docs/design.md §6.6): PointNet++ on a sample of the union of two
# observed object clouds with a mask feature (0 moved, 1 other), trained on its own with BCE.
# Labels come from the true shapes (Bullet's exact signed distance). Run with:
#   nerp train --config configs/train/collision.yaml --data DATA --out RUN [key.sub=value ...]
task: collision
model:
  num_points: 128             # points of the union the net sees (the planner uses the same);
                              # 128 costs about half of 256 per pair (see the README numbers)
  max_neighbours: 64          # ball query cap
  sa1_ratio: 0.5              # SA(0.5, 0.4, MLP[1+3, 32, 32, 64])
  sa1_radius: 0.4
  sa1_hidden: [32, 32, 64]
  sa2_ratio: 0.25             # SA(0.25, 0.6, MLP[64+3, 128, 128])
  sa2_radius: 0.6
  sa2_hidden: [128, 128]
  global_hidden: [256, 512]   # GlobalSA(MLP[128+3, 256, 512])
  head_hidden: [256, 128]     # FC(512,256)-ReLU-FC(256,128)-ReLU-FC(128,1)
  gap_feature: false          # true: each point also carries its distance to the other cloud
                              # (not in the paper; configs/train/collision-gap.yaml)
optim:                        # torch.optim.Adagrad, the paper's IV-F values
  lr: 0.01
  lr_decay: 0.0
  weight_decay: 0.0
  initial_accumulator_value: 0.0
  eps: 1.0e-10
train:
  seed: 0                     # init, pair sampling, split, shuffles, input subsamples
  batch: 32                   # pairs per step
  epochs: 2
  threads: 0                  # 0 = all cores (pair generation and GEMMs)
  augment_yaw: true           # rotate each training pair about z at random (labels unchanged)
  log_every: 100              # steps between metrics.csv rows
  val_every: 2000             # steps between validations (also at every epoch end)
  checkpoint_every: 1000
  keep_checkpoints: 3
metrics:
  threshold: 0.5              # ε: "collides" when sigmoid(logit) > threshold (the planner's)
pairs:                        # how training pairs are drawn (stored in RUN/pairs.safetensors)
  pairs_per_problem: 20
  views_per_problem: 3        # distinct views per problem the pairs come from (bounds memory)
  pairs_per_contact: 2        # poses per approach ray (finding its contact is the costly part)
  near_fraction: 0.7          # offset from contact along the approach ~ Laplace(0, near_scale):
                              # half colliding, half free, |distance| <= |offset|
  far_fraction: 0.15          # signed distance ~ U(far_min, far_max): free
                              # the rest (0.15) deep: U(deep_min, deep_max) past contact
  near_scale: 0.01            # metres
  near_max: 0.05              # near offsets clipped to +-near_max
  far_min: 0.02
  far_max: 0.10
  deep_min: 0.02
  deep_max: 0.06
  z_jitter: 0.0               # metres: the moved object is lifted by U(0, z_jitter)
  tolerance: 1.0e-4           # metres: far pairs' distances are within this of their targets
data:
  val_fraction: 0.1           # of the problems: the split is by problem, as for the core nets
  max_val_pairs: 0            # 0 = validate on every held-out pair

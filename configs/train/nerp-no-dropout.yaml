# Table III ablation "w/o Dropout": the δ-proposal net without dropout, so its proposals are
# deterministic. The other two ablations (no object selector, no goal net) are planner-time
# switches of the same trained model (configs/eval/table3.yaml), not separate trainings.
# Identical to configs/train/nerp.yaml except model.delta_dropout.
model:
  hidden: 512
  selector_hidden: [512, 256]
  delta_hidden: [512, 384, 256, 128]
  goal_hidden: [512, 256]
  delta_dropout: 0.0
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
  # Object correspondence current <-> target when building samples: oracle (the renderer's
  # instance ids) or features (descriptor + Hungarian on the stored object clouds, as the
  # planner's perception does; steps whose moved object is mispaired are skipped and counted).
  alignment: oracle
  features:                            # used by alignment: features (graph/alignment.h)
    max_cost: 0.5                      # pairs with a larger descriptor distance stay unmatched
  val_fraction: 0.1                    # of the problems: the split is by problem, not by step
  # Extra goal-net rows per goal-move sample (docs/design.md §6.4): δ̄ + ε, ε ~ N(0, scale²) in
  # x and y, labelled 1 if ||ε|| <= goal_positive_radius else 0, in eq. 8's mean. 0 = off, the
  # paper's setup (storage moves are the only negatives).
  goal_negatives: 0
  goal_negative_scale: 0.03            # metres
  goal_positive_radius: 0.01           # metres

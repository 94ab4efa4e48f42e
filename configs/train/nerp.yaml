# NeRP core nets (encoder f_Θ, selector h_Φ, δ-proposal π_Ω, goal net r_Ψ), trained jointly on
# eq. 9 — the paper's sections IV-B, IV-E and IV-F. Run with:
#   nerp train --config configs/train/nerp.yaml --data DATA --out RUN [key.sub=value ...]
model:
  hidden: 512                          # k-GNN width and node embedding size
  selector_hidden: [512, 256]          # FC(512,512)-ReLU-FC(512,256)-ReLU-FC(256,1)
  delta_hidden: [512, 384, 256, 128]   # dropout after the first three (paper IV-E)
  goal_hidden: [512, 256]              # input concat(z_i, δ): 515
  delta_dropout: 0.5                   # also on at planning time: the source of diverse proposals
optim:                                 # torch.optim.Adagrad, the paper's IV-F values
  lr: 0.01
  lr_decay: 0.0
  weight_decay: 0.0
  initial_accumulator_value: 0.0
  eps: 1.0e-10
train:
  seed: 0
  batch: 64                            # graphs (expert steps) per step
  epochs: 30
  threads: 0                           # 0 = all cores
  log_every: 50                        # steps between metrics.csv rows
  val_every: 500                       # steps between validations (also at every epoch end)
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

# NeRP core nets with three changes that are not in the paper (docs/design.md §6.7), chosen on
# validation (README "The networks, measured"): everything else is configs/train/nerp.yaml.
#   nerp train --config configs/train/nerp-relative.yaml --data DATA --out RUN
base: nerp.yaml
model:
  coordinate_scale: 0.25    # scene-centred inputs in units of 25 cm (0 = the paper's metres)
  relative_delta: true      # δ = (p_T - p_t)_i + s π_Ω(z_i); r_Ψ sees the residual
  storage_delta_weight: 4   # storage moves' weight in eq. 6's mean (1: the residual head
                            # learned to output nothing, storage moves included)
train:
  threads: 1                # one GEMM thread: on 2 shared cores OpenMP's barriers cost 10x
  epochs: 5                 # 3 epochs: better goal moves, worse storage ones (README)
data:
  goal_negatives: 4         # r_Ψ also sees δ̄ + ε, ε ~ N(0, 2 cm²) in x, y ...
  goal_negative_scale: 0.02
  goal_positive_radius: 0.004  # ... labelled 1 within 4 mm (the planner stops at 3 mm)

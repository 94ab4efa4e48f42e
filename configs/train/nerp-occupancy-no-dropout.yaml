# Table III's "w/o Dropout" ablation for configs/train/nerp-occupancy.yaml: the same nets and
# training, the δ-proposal head without dropout (deterministic proposals).
#   nerp train --config configs/train/nerp-occupancy-no-dropout.yaml --data DATA --out RUN
base: nerp-occupancy.yaml
model:
  delta_dropout: 0.0

# nerp-occupancy.yaml with each node's observed footprint radius as a seventh input column
# (model.size_features, docs/design.md §6.7): a storage spot is free when it is r_i + r_j from
# every other object j, which positions alone do not tell.
#   nerp train --config configs/train/nerp-sizes.yaml --data DATA --out RUN
base: nerp-occupancy.yaml
model:
  size_features: true

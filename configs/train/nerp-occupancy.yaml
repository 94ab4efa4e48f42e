# configs/train/nerp-free-storage.yaml with the occupancy columns (model.occupancy_features,
# docs/design.md §6.7): the encoder sees how close each goal is to another object.
#   nerp train --config configs/train/nerp-occupancy.yaml --data DATA --out RUN
base: nerp-free-storage.yaml
model:
  occupancy_features: true

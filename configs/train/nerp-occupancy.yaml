# The core nets as nerp trains them for the paper's planner (centroid nodes): nerp-relative.yaml
# (scene-centred inputs, residual δ head, storage weight 4, goal negatives), storage moves
# scored against the free spots (nerp-free-storage.yaml), and the occupancy columns
# (model.occupancy_features, docs/design.md §6.7). Every choice was made on validation
# problems (README "The networks, measured"). 6 epochs: 8.5 min on one thread here.
#   nerp train --config configs/train/nerp-occupancy.yaml --data DATA --out RUN
# For the shipped planner's perception add data.node_position=top (the samples' nodes as it
# sees them).
base: nerp-free-storage.yaml
model:
  occupancy_features: true
train:
  epochs: 6                 # 3: goal moves 5.5 mm median, storage 52.5% valid; 6: 5.0 mm, 57.2%

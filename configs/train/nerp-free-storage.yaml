# configs/train/nerp-relative.yaml with storage moves scored against the free spots, not the
# expert's one random draw (data.storage_target; docs/design.md §6.7).
#   nerp train --config configs/train/nerp-free-storage.yaml --data DATA --out RUN
base: nerp-relative.yaml
data:
  storage_target: nearest_free  # δ̄ of a storage move: the free spot nearest to δ̂
  storage_gap: 0.01             # as the expert's storage_gap and edge_margin
  storage_edge_margin: 0.01

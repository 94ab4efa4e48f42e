# The collision net u_ξ with the gap column (model.gap_feature, docs/design.md §6.6): every input
# point carries min(d, 5 cm) / 5 cm, d its distance to the nearest point of the other object's
# observed cloud. NormalizeScale maps each pair to the unit sphere, so the positions alone lose
# the millimetre scale on which contact is decided; this column keeps it. Not in the paper.
#   nerp train --config configs/train/collision-gap.yaml --data DATA --out RUN
base: collision.yaml
model:
  gap_feature: true

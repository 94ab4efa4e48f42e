# THE SWAP TEST SET (issue 19; the paper's real-robot task V-C: a mug and a bowl swap places).
# Two objects of the kinds the paper's robot moved, mugs and bowls, at 0.7 scale as in the Panda
# workspace set, on a table inside the arm's reach (0.60 x 0.45 m). Boxes were dropped on
# validation: at 0.7 scale a box is up to 8.4 cm on both sides, wider than the hand's 8 cm
# stroke whichever way it is held (validation problems 2 and 17: every Panda failure "no
# grasp"); a mug is held across its body, a bowl by its rim. With two objects the generator's
# derangement is a swap: each goal is occupied by the other object at the start, so a solution
# needs a storage move (3 moves; the paper's real-robot budget |K| + 1 = 3 leaves no slack).
# Test problems: run only to report, after choices are frozen on configs/datagen-val-swap.yaml.
#   nerp datagen --config configs/datagen-eval-swap.yaml --out runs/eval/swap
base: datagen-eval.yaml
seed: 4000            # problem i's randomness is Rng(4000).split(i)
problems: 200

objects:
  train_families: [mug, bowl]
  scale: 0.7

scene:
  num_objects: 2
  table_size_x: [0.6, 0.6]
  table_size_y: [0.45, 0.45]

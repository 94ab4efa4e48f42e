# THE SWAP TEST SET (issue 19; the paper's real-robot task V-C: a mug and a bowl swap places).
# Two objects of the kinds the paper's robot moved (mugs and bowls, and boxes), at 0.7 scale as
# in the Panda workspace set, on a table inside the arm's reach (0.60 x 0.45 m; README "The
# Panda executor, measured" says which grasps the executor has for each). With two objects the generator's
# derangement is a swap: each goal is occupied by the other object at the start, so a solution
# needs a storage move (3 moves; the paper's real-robot budget |K| + 1 = 3 leaves no slack).
# Test problems: run only to report, after choices are frozen on configs/datagen-val-swap.yaml.
#   nerp datagen --config configs/datagen-eval-swap.yaml --out runs/eval/swap
base: datagen-eval.yaml
seed: 4000            # problem i's randomness is Rng(4000).split(i)
problems: 200

objects:
  train_families: [mug, bowl, box]
  scale: 0.7

scene:
  num_objects: 2
  table_size_x: [0.6, 0.6]
  table_size_y: [0.45, 0.45]

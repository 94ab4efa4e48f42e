# THE SORTING TEST SET (issue 19; the paper's real-robot task V-C: bowls and mugs sorted to where
# the target image shows them). Five objects, bowls and mugs in turn (3 + 2), at 0.7 scale on
# the Panda's workspace table (0.60 x 0.45 m). scene.target_layout: sort cuts the table along x
# into one strip per family (bowls left, mugs right) and gives each object a random spot in its
# family's strip, at least 2 cm from where it starts (sim/scene_sampler.h TargetLayout). Goals
# need not be other objects' spots, but they often overlap objects still standing there. 4 and
# 6 objects by override: scene.num_objects=4 | 6.
# Test problems: run only to report, after choices are frozen on configs/datagen-val-sort.yaml.
#   nerp datagen --config configs/datagen-eval-sort.yaml --out runs/eval/sort
base: datagen-eval.yaml
seed: 5000            # problem i's randomness is Rng(5000).split(i)
problems: 200

objects:
  train_families: [bowl, mug]
  scale: 0.7

scene:
  num_objects: 5
  table_size_x: [0.6, 0.6]
  table_size_y: [0.45, 0.45]
  target_layout: sort

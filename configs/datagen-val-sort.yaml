# The validation problems of the sorting set (configs/datagen-eval-sort.yaml's generator,
# another seed): every choice for the robot tasks is made here, never on the test set.
#   nerp datagen --config configs/datagen-val-sort.yaml --out runs/val/sort
base: datagen-eval-sort.yaml
split: validation
seed: 5300

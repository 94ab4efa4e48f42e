# The validation problems of the swap set (configs/datagen-eval-swap.yaml's generator, another
# seed): every choice for the robot tasks is made here, never on the test set.
#   nerp datagen --config configs/datagen-val-swap.yaml --out runs/val/swap
base: datagen-eval-swap.yaml
split: validation
seed: 4300

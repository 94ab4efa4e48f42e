# The validation problems of the Panda workspace set (configs/datagen-eval-workspace.yaml's
# generator with configs/datagen-val.yaml's seed): every choice for the robot is made here.
#   nerp datagen --config configs/datagen-val-workspace.yaml --out runs/val/panda-5
base: datagen-eval-workspace.yaml
split: validation
seed: 3000

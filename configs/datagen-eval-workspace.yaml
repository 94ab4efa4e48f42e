# THE PANDA WORKSPACE TEST SET (issue 19): configs/datagen-eval.yaml's 5-object problems with
# every length at 0.7 scale on a 0.60 x 0.45 m table inside the arm's reach (README "The Panda
# executor, measured"; the same problems as its override form `objects.scale=0.7
# scene.table_size_x=[0.6,0.6] scene.table_size_y=[0.45,0.45]`).
# Test problems: run only to report, after choices are frozen on
# configs/datagen-val-workspace.yaml.
#   nerp datagen --config configs/datagen-eval-workspace.yaml --out runs/eval/panda-5
base: datagen-eval.yaml
problems: 200

objects:
  scale: 0.7

scene:
  table_size_x: [0.6, 0.6]
  table_size_y: [0.45, 0.45]

# THE VALIDATION PROBLEMS: every tuning decision (thresholds, planner/perception switches,
# epochs, learning rates, any other choice) is made on this set and only on it. The test sets
# (configs/datagen-eval.yaml, seed 1000; configs/datagen-eval-unseen.yaml, seed 2000) are run
# only to report, at a recorded commit, after the choices are frozen (issue 15, section 1).
#
# The generator of configs/datagen-eval.yaml (this file inherits it through `base:`) with
# another seed: problem i is Rng(3000).split(i), disjoint from training (seed 0), the test
# set (1000) and the unseen-object test set (2000). `split: validation` is recorded in the
# dataset's manifest.json; `nerp eval` refuses an evaluation whose validation and test sets
# were drawn with the same seed. 5 objects; the 2- and 8-object variants by override:
#   nerp datagen --config configs/datagen-val.yaml --out runs/val/objects-5
#   nerp datagen --config configs/datagen-val.yaml --out runs/val/objects-2 scene.num_objects=2
#   nerp datagen --config configs/datagen-val.yaml --out runs/val/objects-8 scene.num_objects=8
# and evaluate on it with an eval config's problem set pointed there, e.g.
#   nerp eval --config configs/eval/table1.yaml --out runs/val-table1 problems=100 \
#     problem_sets.objects-5.data=runs/val/objects-5
base: datagen-eval.yaml
split: validation
seed: 3000            # problem i's randomness is Rng(3000).split(i)

#!/usr/bin/env bash
# The main job on the sealed benchmark, and the validation figures its recipe rests on: the commands that made
# this folder. Run from the repository root with the project installed (`make setup`); about 25 minutes on 2 cores.
set -euo pipefail
D=${D:-outputs/main_job}
OUT=docs/results/main_job
# The main job on its defaults (= `make run`), into a directory of its own.
graspal +backend=pybullet motivator=hybrid hydra.run.dir=$D/make-run
graspal report $D/make-run --out $OUT/make-run
cp $D/make-run/train/summary.json $OUT/make-run/train_summary.json
cp $D/make-run/train/*_objects.md $D/make-run/query/curve.csv $OUT/make-run/
cp $D/make-run/query/summary.json $OUT/make-run/query_summary.json  # the episode's last network per trial
# A large validation collection: 399 trials on the validation objects (seed 10's scenes), for choosing.
OMP_NUM_THREADS=1 graspal +backend=pybullet stages=[collect,label] seed=10 collect.trials=404 collect.novel_fraction=0.99 \
    'collect.novel_splits=[val]' collect.workers=2 hydra.run.dir=$D/val400
# Recipes on the main job's own 225 training trials, each scored on it (one 1-thread process per core).
for recipe in "train.patience=0" "train.patience=0 train.class_balance=true" "train.mirror=true" \
    "train.patience=0 train.mirror=true" "train.patience=0 train.mirror=true train.class_balance=true"; do
  run=$D/recipes/$(echo "$recipe" | tr ' =' '_-')
  OMP_NUM_THREADS=1 graspal stages=[train] from_run=$D/make-run $recipe hydra.run.dir=$run
done
# More training trials: 450 of a 600-trial collection, and the first 225 of it.
OMP_NUM_THREADS=1 graspal +backend=pybullet stages=[collect,label] collect.trials=600 collect.novel_fraction=0.25 \
    collect.workers=2 hydra.run.dir=$D/big600
for recipe in "train.trials=225" "train.trials=450" "train.trials=450 train.patience=0 trainer.max_epochs=20" \
    "train.trials=450 train.patience=0 trainer.max_epochs=20 train.mirror=true"; do
  run=$D/sizes/$(echo "$recipe" | tr ' =' '_-')
  OMP_NUM_THREADS=1 graspal stages=[train] from_run=$D/big600 $recipe hydra.run.dir=$run
done
for run in $D/make-run $D/recipes/* $D/sizes/*; do
  OMP_NUM_THREADS=1 graspal evaluate $run $D/val400 --split val --out $run/val400
done

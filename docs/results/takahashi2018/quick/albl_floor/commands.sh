#!/usr/bin/env bash
# ALBL's floor p_min chosen on the validation objects (query.test_set=val): the commands that made this folder.
# Run from the repository root with the project installed (`make setup`); about 45 minutes on one core.
set -euo pipefail
D=${D:-outputs/t18q}
OUT=docs/results/takahashi2018/quick/albl_floor
graspal +backend=pybullet +experiment=takahashi2018_quick stages=[collect,label,train] hydra.run.dir=$D/data
OMP_NUM_THREADS=1 graspal -m +experiment=takahashi2018_quick from_run=$PWD/$D/data hydra.sweep.dir=$D/val_albl \
    motivator=albl motivator.query_time=1 'motivator.p_min=0.02,0.05,0.1,0.2' query.test_set=val
graspal report $D/val_albl --out $OUT

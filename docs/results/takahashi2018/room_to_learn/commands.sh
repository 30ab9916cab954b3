#!/usr/bin/env bash
# Room to learn on the sealed benchmark: Random's learning curve on the takahashi2018 dataset, measured on the
# validation objects (query.test_set=val: a measurement that informs choices never reads the sealed test set).
# Run from the repository root with the project installed (`make setup`).
set -euo pipefail
D=${D:-outputs/takahashi2018}
OUT=docs/results/takahashi2018/room_to_learn
# The dataset (385 training trials, 127 on each set of novel objects) and the whole-training-set network
# (the asymptote: its validation-object accuracy per sample).
OMP_NUM_THREADS=1 graspal +backend=pybullet +experiment=takahashi2018 stages=[collect,label,train] collect.workers=0 \
    hydra.run.dir=$D/data
# Random, three episodes, two 1-thread jobs at a time (DESIGN §12), until |L| = BUDGET.
BUDGET=${BUDGET:-1000}
OMP_NUM_THREADS=1 graspal -m hydra/launcher=joblib hydra.launcher.n_jobs=2 +experiment=takahashi2018 from_run=$D/data \
    motivator=random seed=0,1,2 query.test_set=val query.budget=$BUDGET hydra.sweep.dir=$D/random-val
graspal report $D/random-val --out $OUT
# One alternative update recipe, on the same validation objects: 30 steps after each query (seed 0 to |L| = 1000,
# seed 1 to |L| = 600, one process per core), compared with the default's same seeds on a common horizon. The
# committed steps30/ was made on the dataset's earlier build (64dbe524…) and is compared with that build's default
# curves (earlier_build/); on this build, compare with curve-seed0.csv and curve-seed1.csv.
OMP_NUM_THREADS=1 taskset -c 1 graspal +experiment=takahashi2018 stages=[query] from_run=$D/data motivator=random \
    seed=0 query.test_set=val query.budget=1000 query.steps=30 hydra.run.dir=$D/random-val-steps30 &
OMP_NUM_THREADS=1 taskset -c 0 graspal +experiment=takahashi2018 stages=[query] from_run=$D/data motivator=random \
    seed=1 query.test_set=val query.budget=600 query.steps=30 hydra.run.dir=$D/random-val-steps30-seed1
wait
mkdir -p $OUT/steps30
cp $D/random-val-steps30/query/curve.csv $OUT/steps30/curve-seed0.csv
cp $D/random-val-steps30-seed1/query/curve.csv $OUT/steps30/curve-seed1.csv
python $OUT/compare.py steps30  # against the default curves of the build it ran on (earlier_build/)

#!/usr/bin/env bash
# The query's update recipe, measured on the validation objects (query.test_set=val; the sealed test objects are
# not read): Random, seed 0, from |L| = 10 to 600, with 1 and 3 steps of 128 after each query against the
# default 10 (Takahashi et al. 2018 §IV-B's sizes; its curve is ../lr/curve-lr1e-4.csv, the same run), on the
# dataset the whole sweep runs on (../../full/sweep.py builds it into outputs/takahashi2018/data). Two 1-thread
# processes on one core, about 17 min. Run from the repository root.
set -euo pipefail
D=${D:-outputs/takahashi2018/data}
OUT=docs/results/takahashi2018/room_to_learn/steps
for steps in 1 3; do
    OMP_NUM_THREADS=1 taskset -c 0 graspal +experiment=takahashi2018 stages=[query] from_run=$D motivator=random \
        seed=0 query.test_set=val query.budget=600 query.steps=$steps hydra.run.dir=outputs/takahashi2018/recipe/steps$steps &
done
wait
for steps in 1 3; do cp outputs/takahashi2018/recipe/steps$steps/query/curve.csv $OUT/curve-steps$steps.csv; done
python $OUT/../compare.py steps

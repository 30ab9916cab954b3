#!/usr/bin/env bash
# The query's update recipe, measured on the validation objects (query.test_set=val; the sealed test objects are
# not read): Random, seed 0, from |L| = 10 to 600, at the learning rate α = 1e-4 (the default, Takahashi et al.
# 2018 §IV-B) and at 3e-5, on the dataset the whole sweep runs on (../../full/sweep.py builds it into
# outputs/takahashi2018/data). Two 1-thread processes on one core, about 35 min. Run from the repository root.
set -euo pipefail
D=${D:-outputs/takahashi2018/data}
OUT=docs/results/takahashi2018/room_to_learn/lr
for lr in 1e-4 3e-5; do
    OMP_NUM_THREADS=1 taskset -c 0 graspal +experiment=takahashi2018 stages=[query] from_run=$D motivator=random \
        seed=0 query.test_set=val query.budget=600 query.lr=$lr hydra.run.dir=outputs/takahashi2018/recipe/lr$lr &
done
wait
for lr in 1e-4 3e-5; do cp outputs/takahashi2018/recipe/lr$lr/query/curve.csv $OUT/curve-lr$lr.csv; done
python $OUT/../compare.py lr

#!/usr/bin/env bash
# Wong, Takahashi & Grupen (001) on graspal's simulated robot: the commands that made this folder.
# Run from the repository root with the project installed (`make setup`); about 35 minutes on 2 cores.
set -euo pipefail
D=${D:-outputs/wong2016}
OUT=docs/results/wong2016
# The data: 1200 training-object and 75 novel-object trials (seed 0); 001's 150 + 75 on a second set of
# scenes (seed 1). One fixed GRASP goal (001 §II-B); the preset's header gives its settings.
graspal +backend=pybullet +experiment=wong2016 stages=[collect,label] collect.trials=1275 \
    collect.test_fraction=0.0588236 hydra.run.dir=$D/data-seed0
graspal +backend=pybullet +experiment=wong2016 stages=[collect,label] seed=1 hydra.run.dir=$D/data-seed1
# 001's sizes (the first 150 training trials, the 75 novel ones): conv1, conv3, conv5 (Fig. 9, Table I), each
# trained with seeds 0, 1 and 2 (other initial weights, held-out trials and batches; the report gives mean ± sd).
graspal -m +experiment=wong2016 from_run=$D/data-seed0 train.trials=150 seed=0,1,2 hydra.sweep.dir=$D/size150
graspal -m +experiment=wong2016 from_run=$D/data-seed1 seed=0,1,2 hydra.sweep.dir=$D/seed1
# How many trials it takes: conv1 and conv3 on 150 to 1196 training trials (all those labelled: 4 of the 1200
# end UNDEFINED: a ball knocked by a distractor rolled out of the workspace), the same 75 novel ones.
graspal -m +experiment=wong2016 from_run=$D/data-seed0 network=conv1,conv3 train.trials=300,600,1196 \
    hydra.sweep.dir=$D/sizes
# The labels' own limits: repeatability under replay, and the privileged classifier at each size.
graspal learnability $D/data-seed0 --sizes 150 300 600 1196 --replays 3 --replay-trials 60 --out $OUT/learnability
graspal learnability $D/data-seed1 --replays 0 --out $OUT/learnability-seed1
graspal report $D/size150 --out $OUT/size150
graspal report $D/seed1 --out $OUT/seed1
graspal report $D/size150 $D/sizes --out $OUT/sizes

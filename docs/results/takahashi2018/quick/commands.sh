#!/usr/bin/env bash
# Takahashi et al. 2018's protocol in miniature (+experiment=takahashi2018_quick): the commands that made this
# folder. Run from the repository root with the project installed (`make setup`); about 50 minutes on 2 cores.
#   1. the dataset (120 trials, 1,640 training-object and 290 novel-object samples) and its asymptote;
#   2. six motivators x six episodes (seeds 0-5: each seed's episodes share their initial L and draws);
#   3. ALBL (motivator=albl) at t = 1 s and t = 30 s, six episodes each;
#   4. the report over both sweeps, with 000's unpaired test and with the paired sign-flip test.
set -euo pipefail
D=${D:-outputs/t18q}
OUT=docs/results/takahashi2018/quick
graspal +backend=pybullet +experiment=takahashi2018_quick stages=[collect,label,train] hydra.run.dir=$D/data
graspal -m +experiment=takahashi2018_quick from_run=$PWD/$D/data hydra.sweep.dir=$D/sweep
graspal -m +experiment=takahashi2018_quick from_run=$PWD/$D/data hydra.sweep.dir=$D/albl \
    motivator=albl motivator.query_time=1,30
graspal report $D/sweep $D/albl --out $OUT/unpaired
graspal report $D/sweep $D/albl --out $OUT/paired --test paired

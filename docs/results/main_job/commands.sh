#!/usr/bin/env bash
# The main job's collect → label → train on four sets of scenes, with the default 0.3 s settling and with
# scenes settled until still; then, on one larger collection, its network on more training trials.
# Run from the repository root with the project installed (`make setup`); about 30 minutes on 2 cores.
set -euo pipefail
D=${D:-outputs/main_job}
OUT=docs/results/main_job
for seed in 0 1 2 3; do
  for settle in 0.3 2.0; do
    graspal +backend=pybullet stages=[collect,label,train] seed=$seed backend.settle_max_s=$settle \
        hydra.run.dir=$D/s$seed-m$settle
  done
done
graspal report $D/s{0,1,2,3}-m0.3 --out $OUT/settle-0.3s
graspal report $D/s{0,1,2,3}-m2.0 --out $OUT/settle-until-still
# The labels' ceiling on the same trials: a classifier on the simulator's geometry (no replays).
for seed in 0 1 2 3; do
  graspal learnability $D/s$seed-m0.3 --replays 0 --out $OUT/learnability-seed$seed
done
# 900 training-object and 75 novel-object trials on the seed-1 scenes; the network on the first 225, 450, 900.
graspal +backend=pybullet stages=[collect,label] seed=1 collect.trials=975 collect.test_fraction=0.0769231 \
    hydra.run.dir=$D/big1
graspal -m from_run=$D/big1 stages=[train] seed=1 train.trials=225,450,900 hydra.sweep.dir=$D/big1sizes
graspal report $D/big1sizes --out $OUT/sizes-seed1

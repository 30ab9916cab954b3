#!/usr/bin/env bash
# The main job's collect → label → train on four sets of scenes, with the default 0.3 s settling and with
# scenes settled until still; then, on one larger collection, its network on more training trials; then the
# goal probes (network.probes, the main job's default since they were measured here), with and without, three
# training seeds on each of the four collections, each network scored on 399 novel-object trials of other
# scenes; then the new training targets (the distractors among them, the default since); last, the main job
# itself. The runs before each part were made without what it adds, as written.
# Run from the repository root with the project installed (`make setup`); about 60 minutes on 2 cores.
set -euo pipefail
D=${D:-outputs/main_job}
OUT=docs/results/main_job
# The training targets before the distractors joined them (the runs up to the new targets' part were made so).
OLD=backend.scenes.train_objects=[box,crate,jenga_tower,lego_brick,duck,teddy,mug,shape_sorter,blob_a,blob_b,ball,tray]
for seed in 0 1 2 3; do
  for settle in 0.3 2.0; do
    graspal +backend=pybullet stages=[collect,label,train] seed=$seed backend.settle_max_s=$settle \
        network.probes.enabled=false $OLD hydra.run.dir=$D/s$seed-m$settle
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
    $OLD hydra.run.dir=$D/big1
graspal -m from_run=$D/big1 stages=[train] seed=1 train.trials=225,450,900 network.probes.enabled=false \
    hydra.sweep.dir=$D/big1sizes
graspal report $D/big1sizes --out $OUT/sizes-seed1
# Goal probes: 404 trials on the seed-10 scenes, 399 of them on the novel objects, as the larger novel-object test;
# each collection's network without and with probes, training seeds s, s + 10, s + 20, scored on it.
graspal +backend=pybullet stages=[collect,label] seed=10 collect.trials=404 collect.test_fraction=0.99 \
    $OLD hydra.run.dir=$D/novel400
for seed in 0 1 2 3; do
  for train in $seed $((seed + 10)) $((seed + 20)); do
    for probes in false true; do
      run=$D/probes-$probes/s$seed-t$train
      graspal from_run=$D/s$seed-m0.3 stages=[train] seed=$train network.probes.enabled=$probes hydra.run.dir=$run
      graspal evaluate $run $D/novel400 --out $run/evaluate
    done
  done
done
python $OUT/probes/table.py $D > $OUT/probes/networks.csv
# The new training targets (the defaults now: the distractors are training targets too), with and without probes.
for seed in 0 1 2 3; do
  graspal +backend=pybullet stages=[collect,label,train] seed=$seed hydra.run.dir=$D/targets/s$seed-t$seed
  graspal from_run=$D/targets/s$seed-t$seed stages=[train] seed=$seed network.probes.enabled=false \
      hydra.run.dir=$D/targets-noprobes/s$seed-t$seed
  for run in $D/targets/s$seed-t$seed $D/targets-noprobes/s$seed-t$seed; do
    graspal evaluate $run $D/novel400 --out $run/evaluate
  done
done
python $OUT/probes/table.py $D "targets*/s*-t*" > $OUT/probes/targets.csv
# The main job on its defaults (`make run`), and its network on the larger novel-object test.
graspal +backend=pybullet motivator=hybrid hydra.run.dir=$D/make-run
cp $D/make-run/report/{report.md,curves_Q_A.png,curves.csv,val_accuracy.png,accuracy.csv,novel_objects.csv} $OUT/make-run/
graspal evaluate $D/make-run $D/novel400 --out $OUT/make-run/large-novel

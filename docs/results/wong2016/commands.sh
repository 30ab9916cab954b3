#!/usr/bin/env bash
# Wong, Takahashi & Grupen (2016) on graspal's simulated robot, measured on the sealed benchmark: the commands
# that made this folder. Run from the repository root with the project installed (`make setup`); about
# 10 minutes on 2 cores.
set -euo pipefail
D=${D:-outputs/wong2016}
OUT=docs/results/wong2016
# The data: 150 training-object trials and 75 on each set of novel objects (validation, sealed test, near
# twins), one fixed GRASP goal (Wong et al. 2016 §II-B); the preset's header gives its settings.
OMP_NUM_THREADS=1 graspal +backend=pybullet +experiment=wong2016 stages=[collect,label] hydra.run.dir=$D/data
# conv1, conv3, conv5 (Fig. 9, Table I), each trained with seeds 0, 1 and 2 (other initial weights, held-out
# trials and batches), each epoch chosen on the validation objects; two 1-thread jobs at a time (DESIGN §12).
OMP_NUM_THREADS=1 graspal -m hydra/launcher=joblib hydra.launcher.n_jobs=2 +experiment=wong2016 from_run=$D/data \
    seed=0,1,2 hydra.sweep.dir=$D/networks
# The report: the validation curves, the held-out training trials, the sealed test objects' Table I with 95%
# intervals, the near twins beside them.
graspal report $D/networks --out $OUT/sealed
python $OUT/table.py $D/networks > $OUT/sealed/per_run.md

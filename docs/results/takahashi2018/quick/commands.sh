#!/usr/bin/env bash
# Takahashi et al. 2018's protocol in miniature (+experiment=takahashi2018_quick): the commands that made this
# folder. Run from the repository root with the project installed (`make setup`); about 40 minutes on one
# core (PAR="hydra/launcher=joblib hydra.launcher.n_jobs=2": two 1-thread jobs at a time, one per core).
#   1. the dataset (120 trials: 1,220 training-object samples, 200 pre-grasp frames per novel set) and its asymptote;
#   2. six motivators x six episodes (seeds 0-5: each seed's episodes share their initial L and draws);
#   3. ALBL (motivator=albl) at t = 1 s and t = 30 s, six episodes each, its floor p_min as chosen on the
#      validation objects (albl_floor/: 0.05, its default);
#   4. the report over both sweeps, with Takahashi et al.'s unpaired test and with the paired sign-flip test.
set -euo pipefail
D=${D:-outputs/t18q}
OUT=docs/results/takahashi2018/quick
PAR=${PAR:-}
graspal +backend=pybullet +experiment=takahashi2018_quick stages=[collect,label,train] hydra.run.dir=$D/data
export OMP_NUM_THREADS=1  # one torch thread a job (DESIGN §12)
graspal -m +experiment=takahashi2018_quick from_run=$PWD/$D/data hydra.sweep.dir=$D/sweep $PAR
graspal -m +experiment=takahashi2018_quick from_run=$PWD/$D/data hydra.sweep.dir=$D/albl $PAR \
    motivator=albl motivator.query_time=1,30 motivator.p_min=0.05
graspal report $D/sweep $D/albl --out $OUT/unpaired
graspal report $D/sweep $D/albl --out $OUT/paired --test paired
# Every episode's per-query curve, named by its motivator (with its options) and seed, so that the ALCs
# recompute from raw data.
python - "$D" "$OUT/curves" <<'PY'
import json, shutil, sys
from pathlib import Path
runs, out = Path(sys.argv[1]), Path(sys.argv[2])
out.mkdir(parents=True, exist_ok=True)
for summary in sorted(runs.glob("*/*/query/summary.json")):
    record = json.loads((summary.parents[1] / "manifest.json").read_text())["stages"]["query"]
    options = [o.split(".", 1)[1] for o in record["overrides"] if o.startswith("motivator.")]
    name = "_".join([json.loads(summary.read_text())["motivator"], *options, f"seed{record['config']['seed']}"])
    shutil.copy(summary.parent / "curve.csv", out / f"{name.replace('=', '')}.csv")
PY

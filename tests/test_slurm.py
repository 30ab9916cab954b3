"""A sweep through Hydra's submitit_slurm launcher on a real one-node Slurm cluster, reported as the local one.

The cluster (tests/slurm_cluster.py) is started once for the session and stopped afterwards. Without
Slurm the test is skipped with the reason, unless GRASPAL_REQUIRE_SLURM is set (as .ci/run does),
where it fails.
"""

from __future__ import annotations

import csv
import os
import re
from collections.abc import Iterator
from pathlib import Path

import pytest
from conftest import run_graspal
from slurm_cluster import Cluster, slurm_missing

from graspal.app.report import expand_multirun

MISSING = slurm_missing()
# Two jobs whose curves move (the network learns a little): equal reports then say something.
# 000's network without goal probes: with them it is right on every one of the 40 test frames from query 0,
# and curves that never move could not tell the cluster's runs from others.
SWEEP = ["stages=[query]", "query.subset_size=6", "query.evaluation_size=4", "query.batch_size=16", "query.budget=14",
         "query.initial_steps=20", "query.steps=2", "motivator=random,me", "seed=3", "network.probes.enabled=false"]
TIMED = re.compile(r"_s$|Q_\d")  # what the clock measured: seconds, and the Q_t settings (Q_1, Q_30, …)
SACCT = "Bypassing sacct error"  # submitit's warning where accounting is off (no slurmdbd): expected here


@pytest.fixture(scope="session")
def slurm(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Cluster]:
    """munged, slurmctld and slurmd for the whole session, stopped by pid at its end."""
    if MISSING:  # CI installs Slurm and sets GRASPAL_REQUIRE_SLURM: there a missing one fails the test
        (pytest.fail if os.environ.get("GRASPAL_REQUIRE_SLURM") else pytest.skip)(f"needs Slurm: {MISSING}")
    with Cluster(tmp_path_factory.mktemp("slurm")) as cluster:
        yield cluster


def clock_free(report: Path) -> dict[str, list[dict[str, str]]]:
    """Every CSV of a report, less what the clock measured: Q_t settings' rows and time columns."""
    tables = {}
    for path in sorted(report.glob("*.csv")):
        with path.open(newline="") as f:
            rows = list(csv.DictReader(f))
        tables[path.name] = [{k: v for k, v in row.items() if not TIMED.search(k)} for row in rows
                             if not TIMED.search(row.get("setting", ""))]
    return tables


def test_a_sweep_on_a_real_slurm_cluster_reports_what_the_same_sweep_reports_locally(
        tmp_path: Path, collected: Path, slurm: Cluster) -> None:
    on_slurm, local = tmp_path / "slurm", tmp_path / "local"
    out = run_graspal("-m", "hydra/launcher=submitit_slurm", f"hydra.launcher.partition={Cluster.PARTITION}",
                      "hydra.launcher.timeout_min=10", "hydra.launcher.cpus_per_task=1", f"hydra.sweep.dir={on_slurm}",
                      f"from_run={collected}", *SWEEP, cwd=tmp_path, env=slurm.env)
    assert out.returncode == 0, out.stderr[-3000:]
    warnings = [line for line in (out.stdout + out.stderr).splitlines() if "WARNING" in line]
    assert all(SACCT in line for line in warnings), warnings  # the only warning: sacct, with accounting off
    # The jobs ran on the cluster: one submitit job array, and slurmctld saw each of its tasks finish.
    slurm.drain()
    tasks = {p.name for p in (on_slurm / ".submitit").glob("*_*") if (p / f"{p.name}_0_result.pkl").exists()}
    log = (slurm.root / "slurmctld.log").read_text()
    assert len(tasks) == 2 and set(re.findall(r"_job_complete: JobId=(\d+_\d+)\(\d+\) done", log)) == tasks

    out = run_graspal("-m", f"hydra.sweep.dir={local}", f"from_run={collected}", *SWEEP, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    for sweep in (on_slurm, local):
        assert len(expand_multirun(sweep)) == 2
        rep = run_graspal("report", str(sweep), "--query-time", "1", cwd=tmp_path)
        assert rep.returncode == 0, rep.stderr
    slurm_tables, local_tables = clock_free(on_slurm / "report"), clock_free(local / "report")
    assert {"curves.csv", "table2.csv", "episodes.csv"} <= set(slurm_tables)
    assert all(slurm_tables[name] for name in ("curves.csv", "table2.csv", "episodes.csv"))
    assert len({row["mean_accuracy"] for row in slurm_tables["curves.csv"]}) >= 2  # curves that move (25 test samples)
    assert "alc_Q_A" in slurm_tables["episodes.csv"][0] and "alc_Q_A_mean" in slurm_tables["table2.csv"][0]
    assert slurm_tables == local_tables

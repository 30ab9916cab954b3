"""Sweeps as users run them: Hydra's joblib and submitit launchers, a failed job, and the report over it."""

from __future__ import annotations

from pathlib import Path

from conftest import SMALL_QUERY, run_graspal

from graspal.app.report import expand_multirun

QUERY_ONLY = ["stages=[query]", *[o for o in SMALL_QUERY if not o.startswith("query.budget")]]


def test_joblib_sweep_keeps_every_finished_job_when_one_fails_and_reports_it(tmp_path: Path,
                                                                             collected: Path) -> None:
    sweep = tmp_path / "sweep"
    out = run_graspal("-m", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2", f"hydra.sweep.dir={sweep}",
                      f"from_run={collected}", *QUERY_ONLY, "motivator=random,me", "query.budget=13,5", cwd=tmp_path)
    assert out.returncode != 0 and "query.budget=5" in out.stderr  # the sweep says which job failed
    jobs = expand_multirun(sweep)
    assert len(jobs) == 4
    finished = sorted(j.name for j in jobs if (j / "query" / "curve.csv").exists())
    assert len(finished) == 2
    rep = run_graspal("report", str(sweep), "--query-time", "1", cwd=tmp_path)
    assert rep.returncode == 0, rep.stderr
    text = (sweep / "report" / "report.md").read_text()
    assert "Missing or failed runs" in text and "Table II" in text and "Q_1" in text
    for job in jobs:
        if job.name not in finished:
            assert job.name in text


def test_submitit_local_launcher_runs_the_jobs(tmp_path: Path, collected: Path) -> None:
    sweep = tmp_path / "sweep"
    out = run_graspal("-m", "hydra/launcher=submitit_local", "hydra.launcher.timeout_min=10",
                      f"hydra.sweep.dir={sweep}", f"from_run={collected}", *QUERY_ONLY, "query.budget=12",
                      "seed=0,1", cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-2000:]
    curves = sorted(sweep.glob("*/query/curve.csv"))
    assert len(curves) == 2 and curves[0].read_text() != curves[1].read_text()  # two episodes, two initial L's


def test_quick_presets_run_end_to_end_and_report_every_table(tmp_path: Path, collected: Path) -> None:
    """A slice of takahashi2018_quick (all six motivators, two episodes) and of wong2016_quick (all networks)."""
    queries, trains = tmp_path / "queries", tmp_path / "trains"
    out = run_graspal("-m", "+experiment=takahashi2018_quick", f"from_run={collected}", f"hydra.sweep.dir={queries}",
                      "seed=0,1", "network=conv1", *QUERY_ONLY, "query.budget=12",
                      cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-2000:]
    out = run_graspal("-m", "+experiment=wong2016_quick", f"from_run={collected}", f"hydra.sweep.dir={trains}",
                      "trainer.max_epochs=2", "train.batch_size=32", cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-2000:]
    assert len(expand_multirun(queries)) == 12 and len(expand_multirun(trains)) == 3
    rep = run_graspal("report", str(queries), str(trains), "--out", str(tmp_path / "report"), cwd=tmp_path)
    assert rep.returncode == 0, rep.stderr
    text = (tmp_path / "report" / "report.md").read_text()
    for heading in ("Table II", "Table I", "Q_A", "Q_30", "Q_1", "Wong et al. 2016, Fig. 9", "Wong et al. 2016, Table I"):
        assert heading in text, heading
    for name in ("ME", "MEDO", "MEIN", "EE", "H", "R"):
        assert f"| {name} |" in text, name
    for image in ("curves_Q_A.png", "curves_Q_30.png", "curves_Q_1.png", "val_accuracy.png"):
        assert (tmp_path / "report" / image).stat().st_size > 1000
    html = (tmp_path / "report" / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 4

"""The report, written from small synthetic sweeps laid out as real Hydra job dirs."""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from graspal.app.report import expand_multirun, load_sweep, write_report
from graspal.app.rundir import RunDir, StageRecord
from graspal.core import artifacts
from graspal.core.artifacts import CurveRow, ObjectRow

BUDGET = 12
# (motivator option, seed, base accuracy, selection_s, update_s) of the query sweep's episodes
ME = [("me", s, a, 0.5, 0.75) for s, a in enumerate([0.8, 0.9, 0.7, 0.8])]  # constant curves
RANDOM = [("random", s, a, 0.25, 0.75) for s, a in enumerate([0.5, 0.55, 0.45, 0.5])]  # constant
EE = [("ee", s, a, 2.0, 0.1) for s, a in enumerate([0.5, 0.52, 0.54])]  # a_k = base + 0.02 k
ROBOT_S = 3.0  # every query's robot time: on no axis


def _record(job: Path, stage: str, seed: int, config: dict, overrides: tuple[str, ...] = (),
            inputs: dict[str, str] | None = None) -> None:
    """A Hydra job dir whose manifest says ``stage`` finished with ``config`` and the command's ``overrides``."""
    (job / ".hydra").mkdir(parents=True, exist_ok=True)
    RunDir(job).write(stage, StageRecord("done", "0", {"seed": seed, **config}, inputs or {},
                                         overrides=list(overrides)))


def _dataset(root: Path) -> Path:
    """The run an episode's asymptote comes from: its train stage's summary (000 §V)."""
    train = root / "dataset" / "train"
    if not train.is_dir():
        train.mkdir(parents=True)
        _summary(train, "conv3", {k: (0.856, 0.5) for k in artifacts.TRAIN_SCORES}, [])
    return train


def _summary(train: Path, network: str, blocks: dict[str, tuple[float, float]], warnings: list[str]) -> None:
    artifacts.write_train_summary(train, {"network": network, "asymptote": blocks["novel_objects_per_sample"][0],
                                          "warnings": warnings,
                                          **{k: {"accuracy": a, "majority_accuracy": m} for k, (a, m) in blocks.items()}})


def _query_job(job: Path, motivator: str, seed: int, base: float, sel: float, upd: float, queries: int = BUDGET,
               overrides: tuple[str, ...] = (), options: dict | None = None) -> None:
    node = {"_target_": "graspal.motivators.Thing", **(options or {})}
    _record(job, "query", seed, {"motivator": node}, (f"motivator={motivator}", f"seed={seed}", *overrides),
            {"train": str(_dataset(job.parent.parent))})
    slope = 0.02 if motivator == "ee" else 0.0
    (job / "query").mkdir(parents=True)
    artifacts.write_curve(job / "query", [
        CurveRow(k, 10 + k, base + slope * k, *((0.0, 0.0, 0.0) if k == 0 else (sel, ROBOT_S, upd)),
                 None if k == 0 else 100 + k, None if k == 0 else k % 2) for k in range(queries + 1)])
    artifacts.write_query_summary(job / "query", {"motivator": motivator, "seed": seed, "queries": queries})


def _train_job(job: Path, network: str, seed: int, level: float, blocks: dict | None = None,
               warnings: list[str] | None = None) -> None:
    _record(job, "train", seed, {"train": {}}, (f"network={network}", f"seed={seed}"))
    (job / "train").mkdir()
    artifacts.write_metrics(job / "train", [{"epoch": e, "train_loss": 1.0 / (e + 1), "val_loss": 1.1 / (e + 1),
                                             "val_accuracy": level * (1 - 0.5 ** (e + 1))} for e in range(6)])
    artifacts.write_object_table(job / "train", [ObjectRow("Trash can", 5, 5, 4, 5, "graspable"),
                                                  ObjectRow("Small ball", 0, 0, 5, 5, "too small"),
                                                  ObjectRow("Total", 5, 5, 9, 10)])
    _summary(job / "train", network, blocks or {k: (level, 0.5) for k in artifacts.TRAIN_SCORES}, warnings or [])


@pytest.fixture()
def sweep(tmp_path: Path) -> dict[str, Path]:
    """A query multirun (complete, missing, partial and failed jobs), a train multirun, a stray dir."""
    multirun = tmp_path / "multirun" / "sweep"
    jobs = ME + RANDOM + EE
    for i, job in enumerate(jobs):
        _query_job(multirun / str(i), *job)
    n = len(jobs)
    (multirun / str(n) / ".hydra").mkdir(parents=True)  # died before the query stage: no query/
    (multirun / str(n + 1) / ".hydra").mkdir(parents=True)
    (multirun / str(n + 1) / "query").mkdir()  # killed inside it: query/ but no curve.csv
    _query_job(multirun / str(n + 2), "ee", 5, 0.5, 1.5, 0.5, queries=5)  # partial
    _query_job(multirun / str(n + 3), "me", 9, 0.8, 0.25, 0.25)
    text = (multirun / str(n + 3) / "query" / "curve.csv").read_text().replace("0.8", "abc", 1)
    (multirun / str(n + 3) / "query" / "curve.csv").write_text(text)  # failed: unreadable accuracy
    (multirun / "multirun.yaml").write_text("hydra: {}\n")
    (multirun / ".submitit").mkdir()
    train = tmp_path / "multirun" / "train"
    for i, (net, level) in enumerate([("conv1", 0.8), ("conv3", 0.92), ("conv3", 0.9), ("conv5", 0.93)]):
        _train_job(train / str(i), net, i, level)
    stray = tmp_path / "not-a-run"
    stray.mkdir()
    return {"query": multirun, "train": train, "stray": stray, "n": n}


def _read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def test_expand_multirun_finds_job_dirs_in_natural_order(sweep):
    jobs = expand_multirun(sweep["query"])
    assert [j.name for j in jobs] == [str(i) for i in range(sweep["n"] + 4)]  # 2 before 10, no .submitit
    assert expand_multirun(jobs[3]) == [jobs[3]]
    assert expand_multirun(sweep["stray"]) == []
    assert len(expand_multirun(sweep["query"].parent)) == sweep["n"] + 4 + 4


def test_job_dirs_named_with_numbers_inside_sort_by_their_numbers(tmp_path: Path) -> None:
    for name in ("albl_t30", "albl_t5", "seed=10", "seed=9", "ee"):
        (tmp_path / name / ".hydra").mkdir(parents=True)
    assert [j.name for j in expand_multirun(tmp_path)] == ["albl_t5", "albl_t30", "ee", "seed=9", "seed=10"]


def test_load_sweep_sorts_runs_into_used_missing_partial_failed(sweep):
    s = load_sweep(expand_multirun(sweep["query"]))
    n = sweep["n"]
    assert s.budget == BUDGET and len(s.query) == n and not s.train
    got = {(p.path.name, p.status) for p in s.problems}
    assert got == {(str(n), "missing"), (str(n + 1), "missing"), (str(n + 2), "partial"), (str(n + 3), "failed")}
    failed = next(p for p in s.problems if p.status == "failed")
    assert "curve.csv" in failed.reason and "accuracy='abc'" in failed.reason


@pytest.fixture()
def report(sweep, tmp_path: Path) -> Path:
    return write_report([sweep["query"], sweep["train"], sweep["stray"]], tmp_path / "out1")


def test_report_has_every_figure_and_table(report):
    out = report.parent
    md = report.read_text()
    html = (out / "report.html").read_text()
    figures = ["curves_Q_A.png", "curves_Q_30.png", "curves_Q_1.png", "val_accuracy.png"]
    for fig in figures:
        assert (out / fig).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"]({fig})" in md
    assert html.count('src="data:image/png;base64,') == len(figures) and ".png\"" not in html
    for heading in ("Table II", "Table I:", "Learning curves", "Wong et al. 2016, Fig. 9", "Wong et al. 2016, Table I", "Horizon rule"):
        assert heading in md and heading in html
    for file in ("table1.csv", "table2.csv", "episodes.csv", "curves.csv", "horizons.csv", "problems.csv",
                 "val_accuracy.csv", "novel_objects.csv"):
        assert _read_csv(out / file), file


def test_table_two_matches_hand_computed_alcs(report):
    md = report.read_text()
    # ME: constant 0.8, 0.9, 0.7, 0.8 -> ALC equals them in every setting; CT 0.5, update and robot beside it
    assert "| ME | 4 | 0.800 ± 0.082 | 0.800 ± 0.082 | 0.800 ± 0.082 | 0.5 | 0.75 | 3 |" in md
    assert "| R | 4 | 0.500 ± 0.041 | 0.500 ± 0.041 | 0.500 ± 0.041 | 0.25 | 0.75 | 3 |" in md
    # EE: a_k = b + 0.02k, b = 0.50, 0.52, 0.54; 3 s / 32 s per query under Q_1 / Q_30.
    # Q_A (horizon 12): b + 0.11.  Q_1 (horizon 15 = R's 12 · 1.25): 3·Σ_{k<5} a_k / 15 = b + 0.04.
    # Q_30 (horizon 363 = R's 12 · 30.25): (32·Σ_{k<=10} a_k + 11·a_11) / 363 = b + 37.62/363.
    assert f"| EE | 3 | 0.630 ± 0.020 | {0.52 + 37.62 / 363:.3f} ± 0.020 | 0.560 ± 0.020 | 2 | 0.1 | 3 |" in md
    rows = {r["motivator"]: r for r in _read_csv(report.parent / "table2.csv")}
    assert float(rows["ee"]["alc_Q_30_mean"]) == pytest.approx(0.52 + 37.62 / 363)
    assert float(rows["me"]["alc_Q_A_std"]) == pytest.approx(np.std([0.8, 0.9, 0.7, 0.8], ddof=1))


def test_each_episodes_alc_sits_in_its_seeds_row(report, sweep, tmp_path: Path):
    md = report.read_text()
    assert "### ALC per episode" in md and "| seed | ME | EE | R |" in md
    assert "| 0 | 0.800 | 0.610 | 0.500 |" in md and "| 1 | 0.900 | 0.630 | 0.550 |" in md  # Q_A: EE b + 0.11
    assert "| 0 | 0.800 | 0.540 | 0.500 |" in md  # Q_1: EE b + 0.04
    assert md.count("| 3 | 0.800 | - | 0.500 |") == 3  # EE ran no seed 3: in each setting's table
    _query_job(sweep["query"].parent / "again" / "0", "me", 1, 0.6, 0.5, 0.75)  # ME seed 1 a second time
    again = write_report([sweep["query"], sweep["query"].parent / "again"], tmp_path / "again").read_text()
    assert "| 1 | 0.900, 0.600 | 0.630 | 0.550 |" in again


def test_horizons_follow_the_shortest_run(report):
    rows = {r["setting"]: r for r in _read_csv(report.parent / "horizons.csv")}
    assert float(rows["Q_A"]["horizon"]) == BUDGET
    assert float(rows["Q_30"]["horizon"]) == pytest.approx(BUDGET * 30.25)
    assert float(rows["Q_1"]["horizon"]) == pytest.approx(BUDGET * 1.25)
    assert rows["Q_1"]["set_by_run"] == "multirun/sweep/4"  # the first R episode (all R runs end together)


def test_table_one_marks_only_significant_directional_pairs(report):
    md = report.read_text()
    # every ME episode beats every R episode: exact two-sided p = 2/70 in each setting
    # ME (0.7-0.9) over EE (4 vs 3, C(7, 3) = 35 splits) in Q_1 only: there EE's ALCs are 0.54-0.58,
    # the observed split alone is as extreme in |difference| (p = 1/35); in Q_A (EE 0.61-0.65) the
    # mirror split {0.61, 0.63, 0.65, 0.7} is more extreme, so p = 2/35 > 0.05
    assert "| ME | - | Q_1 | Q_A, Q_30, Q_1 |" in md
    assert "| R |   |   | - |" in md
    rows = [r for r in _read_csv(report.parent / "table1.csv") if (r["row"], r["column"]) == ("me", "random")]
    assert len(rows) == 3 and all(float(r["p_two_sided"]) == pytest.approx(2 / 70) for r in rows)
    back = [r for r in _read_csv(report.parent / "table1.csv") if (r["row"], r["column"]) == ("random", "me")]
    assert all(r["row_better"] == "0" for r in back)
    assert {(r["test"], r["episodes_row"], r["episodes_column"]) for r in rows} == {("unpaired", "4", "4")}
    assert all(float(r["smallest_p"]) == pytest.approx(2 / 70) for r in rows)
    assert ("Test: unpaired. The smallest two-sided p a comparison can reach at these episode counts" in md
            and "3 vs 4 episodes: 0.0286; 4 vs 4 episodes: 0.0286. Every comparison can reach p < 0.05." in md)
    assert "(exact, n vs m episodes: 2/C(n+m, n) when n = m, else 1/C(n+m, n))" in md


def test_the_paired_test_says_what_its_pairs_allow(sweep, tmp_path: Path):
    md = write_report([sweep["query"]], tmp_path / "out", test="paired").read_text()
    assert "paired sign-flip test" in md and "Test: paired." in md
    # ME beats R on each of its 4 seeds, but 4 pairs allow p >= 2/16; ME and R against EE: 3 pairs, 2/8
    assert "3 pairs: 0.25; 4 pairs: 0.125. None can fall below 0.05: this table is empty by construction" in md
    rows = [r for r in _read_csv(tmp_path / "out" / "table1.csv") if (r["row"], r["column"]) == ("me", "random")]
    assert all(float(r["p_two_sided"]) == pytest.approx(2 / 16) and r["row_better"] == "0" for r in rows)
    with pytest.raises(ValueError, match="test='sign'"):
        write_report([sweep["query"]], tmp_path / "bad", test="sign")


def test_the_update_goes_on_the_time_axis_only_when_asked(sweep, tmp_path: Path):
    out = write_report([sweep["query"]], tmp_path / "out", query_times=[1.0], count_update=True)
    rows = {r["setting"]: r for r in _read_csv(out.parent / "horizons.csv")}
    assert float(rows["Q_1+update"]["horizon"]) == pytest.approx(BUDGET * (1 + 0.25 + 0.75))  # R: t + CT + update
    md = out.read_text()
    assert "ALC(Q_1+update)" in md and "named Q_t+update (not Takahashi et al. 2018's Q_t)" in md
    assert (out.parent / "curves_Q_1+update.png").is_file()


def test_report_lists_missing_partial_and_failed_runs(report, sweep):
    n = sweep["n"]
    problems = {(r["run"], r["status"]) for r in _read_csv(report.parent / "problems.csv")}
    sweep_dir = "multirun/sweep"  # runs are named relative to their common parent
    assert problems == {(f"{sweep_dir}/{n}", "missing"), (f"{sweep_dir}/{n + 1}", "missing"),
                        (f"{sweep_dir}/{n + 2}", "partial"), (f"{sweep_dir}/{n + 3}", "failed"), ("not-a-run", "failed")}
    md = report.read_text()
    assert f"| {sweep_dir}/{n + 2} | partial | query/curve.csv has 5 of the sweep's 12 queries |" in md
    assert f"| {sweep_dir}/{n + 3} | failed | {sweep_dir}/{n + 3}/query/curve.csv: row 1, column accuracy" in md
    assert str(sweep["query"]) not in md


def test_training_results_of_001(report):
    md = report.read_text()
    assert "| Trash can | graspable | 5/5 | 4/5 | 90.00% |" in md
    assert "| Small ball | too small | - | 5/5 | 100.00% |" in md
    assert "| Total |   | 10/10 | 18/20 | 93.33% (95% 78.7–98.2%) |" in md  # conv3: two runs summed, Wilson
    val = [r for r in _read_csv(report.parent / "val_accuracy.csv") if r["network"] == "conv3"]
    assert len(val) == 6 and float(val[-1]["mean_val_accuracy"]) == pytest.approx(0.91 * (1 - 0.5**6))
    assert {r["network"] for r in _read_csv(report.parent / "novel_objects.csv")} == {"conv1", "conv3", "conv5"}


def test_same_runs_give_byte_identical_reports(report, sweep, tmp_path: Path):
    again = write_report([sweep["query"], sweep["train"], sweep["stray"]], tmp_path / "elsewhere" / "out2")
    first = {p.name: p.read_bytes() for p in report.parent.iterdir()}
    second = {p.name: p.read_bytes() for p in again.parent.iterdir()}
    assert first.keys() == second.keys() and len(first) >= 14
    assert [name for name in first if first[name] != second[name]] == []


def test_any_query_time_and_bad_ones(sweep, tmp_path: Path):
    out = write_report([sweep["query"], sweep["query"] / "0"], tmp_path / "out", query_times=[5.0])
    md = out.read_text()
    assert "| ME | me | 4 | 0, 1, 2, 3 |" in md  # a job named twice counts once
    assert (out.parent / "curves_Q_5.png").is_file() and not (out.parent / "curves_Q_30.png").exists()
    assert "ALC(Q_5)" in md and "Wong et al. 2016, Fig. 9" not in md
    with pytest.raises(ValueError, match="query_times"):
        write_report([sweep["query"]], tmp_path / "bad", query_times=[-1.0])
    with pytest.raises(ValueError, match="run_dirs"):
        write_report([], tmp_path / "none")


def test_report_over_a_sweep_where_everything_failed(tmp_path: Path):
    job = tmp_path / "sweep" / "0"
    (job / ".hydra").mkdir(parents=True)
    (job / "query").mkdir()
    md = write_report([tmp_path / "sweep"], tmp_path / "out").read_text()
    assert "| 0 | missing | no query/curve.csv |" in md and "Table II" not in md


def test_a_sweep_over_a_motivator_option_reports_each_value(tmp_path: Path):
    """``-m motivator=ee motivator.lookahead=full,head``: a row of Table II per value, not one of mixed episodes.
    The label shows the values the job ran with, one per key, sorted, whatever the overrides' order."""
    jobs = [("full", 2.0, ("motivator.lookahead=full", "motivator.passes=3")),
            ("head", 0.1, ("motivator.passes=3", "+motivator.lookahead=x", "motivator.lookahead=head")),
            ("full", 2.0, ("motivator.passes=3", "motivator.lookahead=full")),
            ("head", 0.1, ("motivator.lookahead=head", "motivator.passes=3", "query.steps=2"))]
    for i, (lookahead, sel, overrides) in enumerate(jobs):
        _query_job(tmp_path / "sweep" / str(i), "ee", i // 2, 0.5, sel, 0.5, overrides=overrides,
                   options={"lookahead": lookahead, "passes": 3})
    sweep = load_sweep(expand_multirun(tmp_path / "sweep"))
    assert sorted({r.job.motivator for r in sweep.query}) == ["ee lookahead=full passes=3", "ee lookahead=head passes=3"]
    md = write_report([tmp_path / "sweep"], tmp_path / "out").read_text()
    assert "| EE lookahead=full passes=3 | 2 |" in md and "| EE lookahead=head passes=3 | 2 |" in md


def test_arm_shares_give_a_sample_sd_over_episodes_and_none_for_one(tmp_path: Path):
    """ALBL's arms (curve.csv's arm column): each arm's share of an episode's queries, mean ± sd (ddof = 1) over
    episodes, as Table II's ALCs; one episode has no spread (n/a, an empty cell), not a spread of 0."""
    for i, (t, seed, me) in enumerate(((1, 0, 9), (30, 0, 9), (30, 1, 6))):  # queries of BUDGET = 12 ME chose
        job = tmp_path / "sweep" / str(i)
        _query_job(job, "albl", seed, 0.6, 0.1, 0.1, overrides=(f"motivator.query_time={t}",), options={"query_time": t})
        rows = artifacts.read_curve(job / "query")
        arms = ["me"] * me + ["random"] * (BUDGET - me)
        artifacts.write_curve(job / "query", [rows[0], *(dataclasses.replace(r, notes={"arm": a})
                                                         for r, a in zip(rows[1:], arms))])
    md = write_report([tmp_path / "sweep"], tmp_path / "out").read_text()
    shares = {(r["motivator"], r["arm"]): r for r in _read_csv(tmp_path / "out" / "arms.csv")}
    one, two = shares["albl query_time=1", "me"], shares["albl query_time=30", "me"]
    assert (one["episodes"], float(one["share"]), one["share_sd"]) == ("1", 0.75, "")
    assert (two["episodes"], float(two["share"])) == ("2", 0.625)
    assert float(two["share_sd"]) == pytest.approx(np.std([0.75, 0.5], ddof=1))
    assert "| albl query_time=1 | me | 0.750 ± n/a |" in md and "| albl query_time=30 | me | 0.625 ± 0.177 |" in md


def test_train_section_puts_each_accuracy_beside_the_majority_and_says_when_nothing_was_learned(tmp_path: Path):
    for i, (network, warnings) in enumerate([("conv1", ["novel objects, per trial (K = 5): the network predicts "
                                                        "γ = 0 for every trial, so it has learned nothing"]),
                                             ("conv3", [])]):
        blocks = {"heldout_training_objects": (0.9, 0.55), "novel_objects_per_sample": (0.8, 0.6),
                  "novel_objects_per_trial": (0.85 if warnings == [] else 0.68, 0.68)}
        _train_job(tmp_path / "sweep" / str(i), network, 0, 0.9, blocks, warnings)
    md = write_report([tmp_path / "sweep"], tmp_path / "out").read_text()
    assert "## Training: validation-object accuracy (Wong et al. 2016, Fig. 9)" in md
    assert "| conv1 | 1 | 0.900 (0.550) | 0.800 (0.600) | 0.680 (0.680) |" in md
    assert "| conv3 | 1 | 0.900 (0.550) | 0.800 (0.600) | 0.850 (0.680) |" in md
    assert "- conv1 (0): novel objects, per trial (K = 5): the network predicts γ = 0 for every trial" in md
    rows = _read_csv(tmp_path / "out" / "accuracy.csv")
    assert [r["novel_objects_per_trial_accuracy"] for r in rows] == ["0.68", "0.85"]


def test_a_network_trained_with_several_seeds_shows_the_spread_of_its_runs(tmp_path: Path):
    for i, trial in enumerate((0.85, 0.75)):
        blocks = {"heldout_training_objects": (0.9, 0.55), "novel_objects_per_sample": (0.8, 0.6),
                  "novel_objects_per_trial": (trial, 0.68)}
        _train_job(tmp_path / "sweep" / str(i), "conv3", i, 0.9, blocks, [])
    md = write_report([tmp_path / "sweep"], tmp_path / "out").read_text()
    assert "| conv3 | 2 | 0.900 ± 0.000 (0.550) | 0.800 ± 0.000 (0.600) | 0.800 ± 0.071 (0.680) |" in md
    (row,) = _read_csv(tmp_path / "out" / "accuracy.csv")
    assert float(row["novel_objects_per_trial_accuracy_sd"]) == pytest.approx(0.1 / 2 ** 0.5)


def test_the_report_names_the_torch_thread_counts_kernels_and_cpus_its_runs_ran_on(tmp_path: Path):
    # 0 and "": a manifest from before the count, the kernels or the CPU were recorded
    for i, (threads, kernels, cpu) in enumerate(((2, "AVX512", "B (avx2 avx512f)"), (1, "AVX2", "A (avx2)"),
                                                 (2, "", ""), (0, "AVX2", "A (avx2)"))):
        job = tmp_path / "sweep" / str(i)
        _train_job(job, "conv3", i, 0.9)
        record = RunDir(job).done("train")
        record.torch_threads, record.torch_kernels, record.cpu = threads, kernels, cpu
        RunDir(job).write("train", record)
    md = write_report([tmp_path / "sweep"], tmp_path / "out").read_text()
    assert ("problem(s) listed under Runs. Torch threads: 1, 2 (results depend on the count); not recorded for 1 of 4"
            " run(s). Torch kernels: AVX2, AVX512 (results depend on them); not recorded for 1 of 4 run(s). CPU: A (avx2),"
            " B (avx2 avx512f) (times depend on it); not recorded for 1 of 4 run(s).\n") in md
    alone = write_report([tmp_path / "sweep" / "2"], tmp_path / "alone").read_text()  # none records its kernels
    assert "Torch threads: 2 (results depend on the count).\n" in alone and "Torch kernels" not in alone
    assert "CPU:" not in alone

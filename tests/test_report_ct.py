"""`graspal report --ct FILE`: the Q_t axes and Table II with each motivator's reference CT on every query, over
episodes recorded by a real sweep, checked against a recomputation by hand from their curve.csv."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from conftest import SMALL_QUERY, run_graspal
from graspal.app.report import write_report
from graspal.app.report.ct import write_ct
from test_report import _query_job  # the synthetic recorded episodes of the report's own tests

# One episode each of ME and Random, 14 queries, with updates that can move the curves on 25 test samples.
SWEEP = ["stages=[query]", *[o for o in SMALL_QUERY if not o.startswith(("query.budget", "query.initial_steps",
                                                                          "query.steps"))],
         "query.budget=24", "query.initial_steps=20", "query.steps=2", "query.lr=1e-3", "motivator=me,random", "seed=1"]
CT = {"me": 0.75, "random": 2.5e-5}  # seconds per query, as benchmarks/bench_motivators.py --csv writes them
LABELS = {"me": "ME", "random": "R"}
SETTINGS = {"Q_A": None, "Q_30": 30.0, "Q_1": 1.0}


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def ct_file(path: Path, seconds: dict[str, float], cpu: str = "Test CPU (2 cores; flags avx2)") -> Path:
    """A CT file as benchmarks/bench_motivators.py --csv writes it, at 000's sizes on one thread."""
    sizes = {"subset": 200, "evaluation": 64, "batch": 128, "passes": 30, "samples": 30, "height": 120, "width": 160,
             "dropout": 0.5, "threads": 1, "cpu": cpu, "torch": "2.13.0"}
    return write_ct(path, [{"motivator": m, "reference_s": s, "fast_s": 0.01, "reference_repeats": 5,
                            "fast_repeats": 5, **sizes} for m, s in seconds.items()])


@pytest.fixture(scope="module")
def sweep(collected: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("ct")
    out = run_graspal("-m", f"from_run={collected}", f"hydra.sweep.dir={root / 'sweep'}", *SWEEP, cwd=root)
    assert out.returncode == 0, out.stderr[-3000:]
    return root / "sweep"


def _alc_by_hand(accuracy: list[float], per_query: float, horizon: float) -> float:
    """Accuracy a_k holds from k·per_query to (k+1)·per_query (the last to the horizon), cut at the horizon."""
    area = 0.0
    for k, a in enumerate(accuracy):
        end = horizon if k == len(accuracy) - 1 else (k + 1) * per_query
        area += a * max(0.0, min(end, horizon) - k * per_query)
    return area / horizon


def test_the_ct_file_s_ct_can_turn_the_q_t_ranking_and_leaves_q_a_as_it_was(tmp_path: Path) -> None:
    """ME holds 0.60/0.62; EE climbs from 0.52/0.54 by 0.02 a query (12 queries). Measured CT 0.1 and 0.3 s (ME),
    0.2 s (EE); the file's 0 s (ME) and 11 s (EE). With the file, Q_1's horizon is ME's 12 s, where EE has
    made no query yet (ALC = its base); Q_30's is 360 s, EE's queries 41 s each: 41·Σ_{k<8} a_k + 32·a_8 over
    360 = base + 28.08/360."""
    for i, (motivator, seed, base, sel) in enumerate([("me", 0, 0.60, 0.1), ("me", 1, 0.62, 0.3),
                                                      ("ee", 0, 0.52, 0.2), ("ee", 1, 0.54, 0.2)]):
        _query_job(tmp_path / "sweep" / str(i), motivator, seed, base, sel, 0.75)
    plain = write_report([tmp_path / "sweep"], tmp_path / "fast").read_text()
    ct = ct_file(tmp_path / "ct.csv", {"me": 0.0, "ee": 11.0, "random": 1e-4})  # a row the sweep lacks: unused
    md = write_report([tmp_path / "sweep"], tmp_path / "reference", ct=ct).read_text()
    # measured: Q_1's horizon ME's 13.2 s, EE's a_0..a_10 at 1.2 s each (base + 0.1); Q_30: base + 39.6/361.2
    assert "| ME | 2 | 0.610 ± 0.014 | 0.610 ± 0.014 | 0.610 ± 0.014 | 0.2 | 0.75 | 3 |" in plain
    assert f"| EE | 2 | 0.640 ± 0.014 | {0.53 + 39.6 / 361.2:.3f} ± 0.014 | 0.630 ± 0.014 | 0.2 | 0.75 | 3 |" in plain
    assert "| ME | 2 | 0.610 ± 0.014 | 0.610 ± 0.014 | 0.610 ± 0.014 | 0 | 0.75 | 3 |" in md
    assert f"| EE | 2 | 0.640 ± 0.014 | {0.53 + 28.08 / 360:.3f} ± 0.014 | 0.530 ± 0.014 | 11 | 0.75 | 3 |" in md
    assert "with CT measured in each episode: Q_A: EE > ME; Q_30: EE > ME; Q_1: EE > ME." in plain
    assert f"with the reference implementations' CT from {ct}: Q_A: EE > ME; Q_30: ME > EE; Q_1: ME > EE." in md


def test_the_reference_ct_replaces_every_query_s_ct_on_the_q_t_axes_and_in_table_two(sweep: Path,
                                                                                    tmp_path: Path) -> None:
    ct = ct_file(tmp_path / "ct.csv", CT)
    for out, extra in (("fast", ()), ("reference", ("--ct", str(ct)))):
        done = run_graspal("report", str(sweep), "--out", str(tmp_path / out), *extra, cwd=tmp_path)
        assert done.returncode == 0, done.stderr
    fast, ref = tmp_path / "fast", tmp_path / "reference"
    curves = {r["motivator"]: [float(q["accuracy"]) for q in _rows(sweep / r["run"] / "query" / "curve.csv")]
              for r in _rows(fast / "episodes.csv")}  # runs named relative to the sweep
    queries = {len(a) - 1 for a in curves.values()}
    assert queries == {14} and set(curves) == set(CT)

    # by hand: x_k = t·k + k·CT, every run cut at the shortest run's end
    ends = {name: {m: 14 * (1.0 if t is None else t + CT[m]) for m in CT} for name, t in SETTINGS.items()}
    by_hand = {name: {m: _alc_by_hand(a, 1.0 if t is None else t + CT[m], min(ends[name].values()))
                      for m, a in curves.items()} for name, t in SETTINGS.items()}
    episodes = {r["motivator"]: r for r in _rows(ref / "episodes.csv")}
    measured = {r["motivator"]: r for r in _rows(fast / "episodes.csv")}
    for name in SETTINGS:
        for m in CT:
            assert float(episodes[m][f"alc_{name}"]) == pytest.approx(by_hand[name][m], rel=1e-12, abs=1e-15)
    for m in CT:  # Q_A unchanged; CT the file's; the update and the robot's time as each episode measured them
        assert episodes[m]["alc_Q_A"] == measured[m]["alc_Q_A"]
        assert float(episodes[m]["mean_selection_s"]) == pytest.approx(CT[m])
        assert float(measured[m]["mean_selection_s"]) != pytest.approx(CT[m])
        assert (episodes[m]["mean_update_s"], episodes[m]["mean_robot_s"]) == (measured[m]["mean_update_s"],
                                                                               measured[m]["mean_robot_s"])
        assert (episodes[m]["ct"], measured[m]["ct"]) == ("reference", "measured")
    horizons = {r["setting"]: r for r in _rows(ref / "horizons.csv")}
    assert float(horizons["Q_1"]["horizon"]) == pytest.approx(min(ends["Q_1"].values()))
    table2 = {r["motivator"]: r for r in _rows(ref / "table2.csv")}
    assert {m: float(r["ct_mean_s"]) for m, r in table2.items()} == pytest.approx(CT)
    assert all(r["ct"] == "reference" for f in ("table1.csv", "curves.csv", "table2.csv") for r in _rows(ref / f))

    md, plain = (ref / "report.md").read_text(), (fast / "report.md").read_text()
    assert md.startswith(f"# graspal report, CT of the reference implementations\n\nCT: the reference implementations' "
                         f"CT from {ct}, measured on Test CPU (2 cores; flags avx2), 1 torch thread(s), |U_s| = 200, "
                         "|U_e| = 64, B = 128, N = 30, N_ε = 30, 120×160 depth, applied to every query.\n")
    assert plain.startswith("# graspal report\n\nCT: measured in each episode (implementation=fast).\n")
    assert "<title>graspal report, CT of the reference implementations</title>" in (ref / "report.html").read_text()
    ranked = sorted(CT, key=lambda m: -by_hand["Q_1"][m])
    sep = " = " if by_hand["Q_1"]["me"] == by_hand["Q_1"]["random"] else " > "
    assert f"; Q_1: {sep.join(LABELS[m] for m in ranked)}." in md.split("Ranking by mean ALC, best to worst, with the "
                                                                         f"reference implementations' CT from {ct}: ")[1]


def test_a_motivator_the_ct_file_lacks_is_refused_naming_it_and_the_file(sweep: Path, tmp_path: Path) -> None:
    ct = ct_file(tmp_path / "ct.csv", {"me": 0.5, "ee lookahead=head": 3.0})
    out = run_graspal("report", str(sweep), "--out", str(tmp_path / "out"), "--ct", str(ct), cwd=tmp_path)
    assert out.returncode == 2 and len(out.stderr.splitlines()) == 1, out.stderr
    assert out.stderr.startswith(f"graspal report: {ct}: no CT for motivator 'random' (its rows: me, "
                                 "ee lookahead=head)")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("damage", "expected"), [
    (lambda text: text.replace("reference_s,", "", 1), "missing column(s) reference_s"),
    (lambda text: text.replace("0.75", "fast", 1), "row 1, column reference_s='fast': expected a number"),
    (lambda text: text.replace("0.75", "-0.75", 1), "row 1, column reference_s='-0.75': expected seconds >= 0"),
    (lambda text: text.replace("random", "me", 1), "row 2, column motivator='me': expected a motivator option not "
                                                   "named in an earlier row"),
    (lambda text: text[:-10], "cut short mid-row"),
], ids=["missing column", "not a number", "negative", "repeated motivator", "cut short"])
def test_a_malformed_ct_file_is_refused_naming_it(sweep: Path, tmp_path: Path, damage, expected: str) -> None:
    ct = ct_file(tmp_path / "ct.csv", CT)
    ct.write_text(damage(ct.read_text()))
    out = run_graspal("report", str(sweep), "--out", str(tmp_path / "out"), "--ct", str(ct), cwd=tmp_path)
    assert out.returncode == 2 and len(out.stderr.splitlines()) == 1, out.stderr
    assert out.stderr.startswith(f"graspal report: {ct}: ") and expected in out.stderr
    assert not (tmp_path / "out").exists()

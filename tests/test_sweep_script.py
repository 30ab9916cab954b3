"""The whole sweep's scripts (docs/results/takahashi2018/full/): what sweep.py runs next, in which order, on which
kernels, and how it tells a rerun that repeats a committed episode from one that does not, on the episodes committed
here, and which CPUs they ran on; and
compare.py's comparison with Takahashi et al. 2018's tables, rebuilt from the committed reports."""

from __future__ import annotations

import csv
import importlib.util
import math
import re
from pathlib import Path
from types import ModuleType

from conftest import REPO

FULL = REPO / "docs" / "results" / "takahashi2018" / "full"


def script(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, FULL / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def sweep() -> ModuleType:
    return script("sweep")


def test_the_queue_runs_ct_reruns_then_the_sixty_then_albl_then_the_other_reruns() -> None:
    s = sweep()
    queue = [(name, seed) for name, seed, _ in s.queue_of_work()]
    assert len(queue) == len(set(queue))
    committed = {(n, k) for n, k, _ in s.episodes() if s.committed(n, k)}
    reruns = {e for e in queue if e in committed}
    assert reruns <= set(s.RETIME) and all(not s.retimed(*e) for e in reruns)
    assert {(n, k) for n, k, _ in s.episodes()} - committed <= set(queue)  # every missing episode is queued
    kind = ["ct rerun" if e in reruns and s.RETIME[e][0] else "rerun" if e in reruns
            else "core" if e[0] in s.MOTIVATORS else "albl" for e in queue]
    order = ["ct rerun", "core", "albl", "rerun"]
    assert kind == sorted(kind, key=order.index)


def test_a_rerun_must_repeat_every_column_but_the_times(tmp_path: Path) -> None:
    s = sweep()
    committed = sorted(s.EPISODES.glob("*/*/query/curve.csv"))[0]
    rerun = tmp_path / "curve.csv"
    lines = committed.read_text().splitlines()
    header = lines[0].split(",")
    times = [header.index(c) for c in ("selection_s", "robot_s", "update_s")]
    retimed = [lines[0]] + [",".join("1.5" if i in times else v for i, v in enumerate(line.split(",")))
                            for line in lines[1:]]
    rerun.write_text("\n".join(retimed) + "\n")
    assert s.columns(rerun) == s.columns(committed)  # other times: the same episode
    row = retimed[5].split(",")
    accuracy = header.index("accuracy")
    row[accuracy] = repr(math.nextafter(float(row[accuracy]), 1.0))
    differs = tmp_path / "differs.csv"
    differs.write_text("\n".join([*retimed[:5], ",".join(row), *retimed[6:]]) + "\n")
    assert s.columns(differs) != s.columns(committed)  # one accuracy's last bit: another episode


def test_the_committed_comparison_is_the_one_the_committed_reports_give() -> None:
    c = script("compare")
    text = c.comparison()
    assert (c.REPORT / "comparison.md").read_text() == text  # rebuilt with every report
    count = (c.REPORT / "paired" / "report.md").read_text().split(" of 60 episodes")[0]
    assert text.splitlines()[2].startswith(f"{count} of 60 episodes in")
    table1 = text.split("## Table I:")[1].split("graspal's significant results")[0]
    claims = sum(len(settings) for settings in c.PAPER_BETTER.values())
    assert claims == 27 and table1.count("\n| ") == 1 + claims  # the header and each of 000's results
    drawn = c.alc_figure(c.table2("unpaired"), c.table2("reference_ct"))
    assert drawn[:8] == b"\x89PNG\r\n\x1a\n" and f"]({c.FIGURE})" in text and (c.REPORT / c.FIGURE).is_file()


def test_a_failed_report_rebuild_is_said_and_the_episodes_go_on(monkeypatch, capsys) -> None:
    s = sweep()

    def fails() -> None:
        raise s.subprocess.CalledProcessError(1, [s.sys.executable, str(FULL / "compare.py")])

    monkeypatch.setattr(s, "report", fails)
    assert s.reported() is False
    assert capsys.readouterr().out == ("sweep: the report's rebuild failed (compare.py exited 1); the episodes go on: "
                                       "fix it, then run sweep.py --report-only\n")
    monkeypatch.setattr(s, "report", lambda: None)
    assert s.reported() is True


def test_each_report_opens_with_the_episodes_it_holds() -> None:
    """The reference-CT report holds only the six motivators' episodes: its first line must not count ALBL's in."""
    s = sweep()
    done = [("me", 0), ("albl_t1", 0), ("albl_t1", 1)]
    both = s.opening(done, with_albl=True)
    assert both.startswith("1 of 60 episodes (and 2 of 20 ALBL episodes) of Takahashi et al. 2018's whole sweep are in.")
    assert "albl_t1" in both.split("\n")[2]  # the CPUs table has ALBL's column
    six = s.opening(done, with_albl=False)
    assert six.startswith("1 of 60 episodes of Takahashi et al. 2018's whole sweep are in; this report leaves ALBL's 2"
                          " out")
    assert "albl" not in six.split("\n")[2] and " me " in six.split("\n")[2]
    for name, albl in (("unpaired", True), ("paired", True), ("reference_ct", False)):
        first = (FULL / "report" / name / "report.md").read_text().splitlines()[0]
        assert ("ALBL episodes)" in first) is albl and ("leaves ALBL's" in first) is not albl, (name, first)


def test_the_readmes_count_the_episodes_the_report_counts() -> None:
    """The READMEs' account of the sweep is written by hand at each stop: it must speak of the episodes that are in."""
    count = (FULL / "report" / "unpaired" / "report.md").read_text().split(" of 60 episodes")[0]
    for readme in (REPO / "README.md", FULL / "README.md"):
        stated = set(re.findall(r"(\d+) of 60 episodes (?:are )?in", readme.read_text()))
        assert stated == {count}, (readme, stated, count)


def test_the_readmes_count_the_albl_episodes_and_give_each_one_s_alc() -> None:
    """Written by hand at each stop too: ALBL's count in both READMEs, and full/README's table of its episodes, a row
    per seed begun, each cell its ALC (3 decimals) as episodes.csv holds it (empty: not in yet)."""
    first = (FULL / "report" / "unpaired" / "report.md").read_text().splitlines()[0]
    (count,) = re.findall(r"and (\d+) of 20 ALBL episodes", first)
    for readme in (REPO / "README.md", FULL / "README.md"):
        assert set(re.findall(r"(\d+) of 20 (?:are )?in", readme.read_text())) == {count}, readme
    with (FULL / "report" / "unpaired" / "episodes.csv").open(newline="") as f:
        alc = {r["run"]: r for r in csv.DictReader(f)}
    (table,) = re.findall(r"^\| seed \| ALBL t = 1 s.*\n\|---.*\n((?:\|.*\n)+)", (FULL / "README.md").read_text(), re.M)
    seeds = []
    for line in table.splitlines():
        seed, *cells = (c.strip() for c in line.strip().strip("|").split("|"))
        assert len(cells) == 5, line
        seeds.append(int(seed))
        for run, shown in ((f"albl_t1/{seed}", cells[0:2]), (f"albl_t30/{seed}", cells[2:4]), (f"random/{seed}", cells[4:])):
            columns = ("alc_Q_A", "alc_Q_1")[: len(shown)]
            assert shown == ([f"{float(alc[run][c]):.3f}" for c in columns] if run in alc else [""] * len(shown)), line
    albl = [run for run in alc if run.startswith("albl_")]
    assert len(albl) == int(count) and seeds == sorted({int(run.split("/")[1]) for run in albl})


def test_the_papers_tables_agree_with_each_other() -> None:
    c = script("compare")  # each result of 000's Table I: the row's mean ALC above the column's in its Table II
    for (row, column), settings in c.PAPER_BETTER.items():
        for setting in settings:
            i = c.SETTINGS.index(setting)
            assert c.PAPER_ALC[row][i][0] > c.PAPER_ALC[column][i][0], (row, column, setting)


def test_agreement_counts_the_pairs_two_rankings_order_alike() -> None:
    c = script("compare")
    means = {n: float(i) for i, n in enumerate(c.ORDER)}
    assert c.agreement(means, means) == "15 of 15"
    assert c.agreement(means, {n: -v for n, v in means.items()}) == "0 of 15"
    assert c.agreement(means, {**means, "me": 1.0, "medo": 0.0}) == "14 of 15"
    assert c.agreement(means, {**means, "medo": 0.0}) == "14 of 15"  # a tie orders neither way


def test_a_verdict_says_which_way_a_difference_is_significant() -> None:
    c = script("compare")

    def row(better: str, difference: float, p: float) -> dict[str, str]:
        return {"row_better": better, "difference": str(difference), "p_two_sided": str(p)}

    tests = {("me", "random", "Q_A"): row("1", 0.05, 0.01), ("random", "me", "Q_A"): row("0", -0.05, 0.01),
             ("ee", "random", "Q_1"): row("0", 0.01, 0.4), ("random", "ee", "Q_1"): row("0", -0.01, 0.4)}
    assert c.verdict(tests, "me", "random", "Q_A") == "yes (Δ +0.050, p 0.01)"
    assert c.verdict(tests, "random", "me", "Q_A") == "**the other way** (Δ -0.050, p 0.01)"
    assert c.verdict(tests, "ee", "random", "Q_1") == "no (Δ +0.010, p 0.4)"


def test_an_episode_records_every_commit_it_ran_under(tmp_path: Path) -> None:
    s = sweep()
    out = tmp_path / "me" / "4"
    assert s.ran_under(out, "a1") == ["a1"]
    assert s.ran_under(out, "a1") == ["a1"]  # restarted at the same commit
    assert s.ran_under(out, "b2+changes") == ["a1", "b2+changes"]  # resumed at another
    assert (tmp_path / "me" / "4.commits").read_text() == "a1\nb2+changes\n" and not out.exists()


def test_every_process_of_the_sweep_runs_torch_on_the_kernels_it_asks_for() -> None:
    s = sweep()
    widest = s.dispatched(None)
    assert widest in s.KERNELS  # an x86 CPU with AVX2 at least, as every CI machine and the sweep's have had
    for kernels in list(s.KERNELS)[: list(s.KERNELS).index(widest) + 1]:
        assert s.dispatched(kernels) == kernels
    env = s.episode_env(s.FIRST)
    assert env["OMP_NUM_THREADS"] == "1" and all(env[k] == v for k, v in s.KERNELS[s.FIRST].items())


def test_a_rerun_runs_on_the_committed_episodes_kernels_and_a_new_episode_on_the_widest() -> None:
    s = sweep()
    done = [(n, k) for n, k, _ in s.episodes() if s.committed(n, k)]
    missing = [(n, k) for n, k, _ in s.episodes() if not s.committed(n, k)]
    assert s.kernels_for(*done[0], "AVX512") == s.kernels_of(json_of(s, *done[0]))
    assert s.kernels_for(*missing[0], "AVX512") == "AVX512"
    assert s.kernels_of({"cpu": "AMD EPYC (fma avx2)"}) == s.FIRST == "AVX2"  # recorded since 2026-12-24
    assert s.kernels_of({"cpu": "AMD EPYC (fma avx2 avx512f)", "kernels": "AVX512"}) == "AVX512"


def test_an_avx512_cpu_runs_new_episodes_on_avx512_and_reruns_on_avx2_and_an_avx2_cpu_all_on_avx2() -> None:
    s = sweep()
    queue = [e[:2] for e in s.queue_of_work()]
    for widest in ("AVX2", "AVX512"):
        plan = s.plan(widest)
        assert [e[:2] for e in plan] == queue  # every committed episode ran on AVX2, which both have
        assert all(k == ("AVX2" if s.committed(n, seed) else widest) for n, seed, _, k in plan)
    assert s.plan("DEFAULT") == [] and s.usable("AVX512") == ["AVX2", "AVX512"] and s.usable("AVX2") == ["AVX2"]


def test_an_episode_begun_on_other_kernels_starts_afresh(tmp_path: Path) -> None:
    s = sweep()
    out = tmp_path / "me" / "7"
    assert s.hold(out, "AVX2") is None  # a new run
    (out / "query").mkdir(parents=True)
    (out / "query" / "state.pt").write_bytes(b"state")
    s.ran_under(out, "a1")
    assert s.hold(out, "AVX2") is None and (out / "query" / "state.pt").is_file()  # resumed on the same kernels
    aside = s.hold(out, "AVX512")
    assert aside is not None and not out.exists() and (aside / "query" / "state.pt").read_bytes() == b"state"
    assert s.commits_file(aside).read_text() == "a1\n" and not s.commits_file(out).exists()
    assert (tmp_path / "me" / "7.kernels").read_text() == "AVX512\n"


def test_the_machines_table_counts_every_committed_episode_once() -> None:
    s = sweep()
    done = [(n, k) for n, k, _ in s.episodes() if s.committed(n, k)]
    table = s.machines(done).split("\n\n")[0].splitlines()
    names = table[0].strip("| ").split(" | ")[2:]
    counts = [[int(cell.split(":")[0]) if cell != "-" else 0 for cell in row.strip("| ").split(" | ")[2:]]
              for row in table[2:]]
    assert names == [n for n in [*s.MOTIVATORS, *s.ALBL] if (s.EPISODES / n).is_dir()]
    assert [sum(column) for column in zip(*counts)] == [sum(n == m for m, _ in done) for n in names]
    unrecorded = [json_of(s, n, k) for n, k in done if "kernels" not in json_of(s, n, k)]
    assert all("avx512f" not in p["cpu"] for p in unrecorded)  # so FIRST is what they ran on


def json_of(s: ModuleType, name: str, seed: int) -> dict:
    return s.json.loads((s.EPISODES / name / str(seed) / "manifest.json").read_text())["provenance"]

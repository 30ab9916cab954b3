"""Fault suite, damage read as damage and no code from data (issue 30): a checkpoint naming a class that is
no registered network plugin, a run copied or its shards changed, a full disk during train, query and a
figure's write, a CSV cut mid-row, a resume state that disagrees with itself. Each is one line naming the file
(no traceback, no exit >= 128), and nothing already recorded is lost."""

from __future__ import annotations

import json
import logging
import shutil
import sys
from pathlib import Path
from typing import Any, Callable

import pytest
import torch
from conftest import SMALL_QUERY, SMALL_TRAIN, compose_run, run_graspal
from fault_helpers import ENV, GRASPAL, copy_run, one_line, refused
from test_faults_processes import in_namespace

from graspal.app.cli import STAGES
from graspal.app.orchestrator import run_pipeline
from graspal.app.report.runs import load_sweep
from graspal.core import artifacts
from graspal.query.state import STATE, load_batch, load_state, read_state, save_batch
from graspal.training.checkpoint import FORMAT, load_checkpoint, network_from_checkpoint

LABEL = ["+backend=pybullet", "stages=[label]", "label.train_frames=6"]
QUERY = ["stages=[query]", *SMALL_QUERY]
TRAIN = ["stages=[train]", *SMALL_TRAIN, "train.checkpoint_every=1"]  # last.ckpt after each of the 2 epochs
PAGE = 4096


# --- no code from a checkpoint ------------------------------------------------------------------------------

def checkpoint_naming(path: Path, target: Any, config: dict | None = None) -> Path:
    """A checkpoint graspal's loader accepts as to its form, recording network ``target``."""
    torch.save({"graspal": {"format": FORMAT, "network": {"target": target, "config": config or {}, "signature": {}}},
                "state_dict": {}}, path)
    return path


def module_beside(directory: Path) -> Path:
    """A module ``beside_net`` that leaves a marker file when it is imported; the marker's path."""
    marker = directory / "beside_net.ran"
    (directory / "beside_net.py").write_text(f"open({str(marker)!r}, 'w').write('code ran')\nclass Net: pass\n")
    return marker


@pytest.mark.parametrize("target", ["this.Anything", "os.system", "beside_net.Net", 42])
def test_a_checkpoint_naming_no_registered_network_is_refused_before_any_import(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, target: Any) -> None:
    marker = module_beside(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    module = str(target).partition(".")[0]
    assert module == "os" or module not in sys.modules
    path = checkpoint_naming(tmp_path / "best.ckpt", target)
    refused(lambda: network_from_checkpoint(path), str(path), repr(target), "not a registered network plugin",
            "graspal.networks.conv.ConvNet")
    assert module == "os" or module not in sys.modules  # `this` would print the Zen of Python
    assert not marker.exists()


def test_graspal_evaluate_on_a_checkpoint_naming_a_module_beside_it_runs_no_code(tmp_path: Path,
                                                                                 collected: Path) -> None:
    marker = module_beside(tmp_path)
    path = checkpoint_naming(tmp_path / "best.ckpt", "beside_net.Net")
    out = run_graspal("evaluate", str(path), str(collected), cwd=tmp_path, env={"PYTHONPATH": str(tmp_path)})
    one_line(out, 2, str(path), "'beside_net.Net'", "not a registered network plugin")
    assert not marker.exists() and not (tmp_path / "evaluate").exists()


def test_a_registered_network_with_a_foreign_config_is_one_line(tmp_path: Path) -> None:
    path = checkpoint_naming(tmp_path / "best.ckpt", "graspal.networks.conv.ConvNet", {"no_such_option": 1})
    refused(lambda: network_from_checkpoint(path), str(path), "graspal.networks.conv.ConvNet", "cannot be rebuilt",
            "no_such_option")


@pytest.mark.parametrize("config", [{"depth_min": float("nan")}, {"goal_scale": [0.1] * 6 + [float("inf")]}],
                         ids=["NaN depth_min", "inf in goal_scale"])
def test_a_checkpoint_s_recorded_config_has_its_numbers_checked_as_options_are(tmp_path: Path, config: dict) -> None:
    path = checkpoint_naming(tmp_path / "best.ckpt", "graspal.networks.conv.ConvNet", config)
    name = next(iter(config))
    refused(lambda: network_from_checkpoint(path), str(path), f"{name}=", "finite number")


# --- sources.json: relative, hashed, checked ----------------------------------------------------------------

def sources_of(run: Path) -> dict:
    return json.loads(artifacts.SOURCES.of_run(run).read_text())


def test_collect_lists_its_shards_relative_to_the_run_with_their_digests(collected: Path) -> None:
    (entry,) = sources_of(collected)["shards"]
    shard = collected / "collect" / "shard-0.mcap"
    assert entry == {"path": "collect/shard-0.mcap", **artifacts.file_digest(shard)}
    assert entry["size"] == shard.stat().st_size and len(entry["sha256"]) == 64
    assert artifacts.read_sources(collected / "collect") == [shard]


def folders(root: Path, *names: str) -> list[Path]:
    """New folders ``root/<name>``: mount points and a command's outputs."""
    made = [root / name for name in names]
    for folder in made:
        folder.mkdir()
    return made


@pytest.fixture(scope="module")
def copied(collected: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A run A (a copy of the collected run) and B = `cp -a A B`; then A's shard is collected anew (here: cut
    to half its trials, a shard of other trials under the same name)."""
    tmp = tmp_path_factory.mktemp("copied")
    a = copy_run(collected, tmp / "A")
    b = tmp / "B"
    shutil.copytree(a, b, symlinks=True)  # as `cp -a A B`
    shard = a / "collect" / "shard-0.mcap"
    shard.write_bytes(shard.read_bytes()[: shard.stat().st_size // 2])
    return a, b


def test_a_copied_run_labels_its_own_shards_after_the_original_is_collected_anew(
        tmp_path: Path, collected: Path, copied: tuple[Path, Path]) -> None:
    _, b = copied
    assert artifacts.read_sources(b / "collect") == [b / "collect" / "shard-0.mcap"]
    run_pipeline(compose_run([*LABEL, f"from_run={b}"]), tmp_path / "run", STAGES)
    assert artifacts.samples_digest(tmp_path / "run" / "label") == artifacts.samples_digest(collected / "label")


def test_a_changed_shard_is_refused_naming_it(tmp_path: Path, copied: tuple[Path, Path]) -> None:
    a, _ = copied
    shard = a / "collect" / "shard-0.mcap"
    refused(lambda: run_pipeline(compose_run([*LABEL, f"from_run={a}"]), tmp_path / "run", STAGES), str(shard),
            f"changed since {a / 'collect' / 'sources.json'} listed it", "collect again")
    assert not list((tmp_path / "run").glob("label/*.npz"))


def listing(tmp_path: Path, collected: Path, entries: Callable[[dict], object]) -> Path:
    """A collect directory beside a copy of the collected shard, its sources.json made by ``entries`` from one
    entry naming that copy."""
    collect = tmp_path / "run" / "collect"
    collect.mkdir(parents=True)
    shutil.copy(collected / "collect" / "shard-0.mcap", collect / "shard-0.mcap")
    artifacts.write_sources(collect, [collect / "shard-0.mcap"])
    (entry,) = sources_of(tmp_path / "run")["shards"]
    artifacts.write_json(collect / "sources.json", entries(entry))
    return collect


BAD_LISTINGS: dict[str, tuple[Callable[[dict], object], str]] = {  # sources.json from its one entry, and the words
    "a shard twice": (lambda e: {"format": 2, "shards": [e, e]}, "twice"),
    "a shard twice by two names": (lambda e: {"format": 2, "shards": [e, {**e, "path": "collect/../collect/"
                                                                                        "shard-0.mcap"}]}, "twice"),
    "an old list naming a shard twice": (lambda e: [e["path"], e["path"]], "twice"),
    "an entry without its digest": (lambda e: {"format": 2, "shards": [{"path": e["path"]}]}, "size and sha256"),
    "format 3": (lambda e: {"format": 3, "shards": [e]}, "of format 2"),
}


@pytest.mark.parametrize("case", list(BAD_LISTINGS))
def test_a_bad_listing_is_refused_in_one_line_naming_it(tmp_path: Path, collected: Path, case: str,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    make, words = BAD_LISTINGS[case]
    collect = listing(tmp_path, collected, make)
    monkeypatch.chdir(collect.parent)  # the old format's paths are as written: here relative to the run
    refused(lambda: artifacts.read_sources(collect), str(collect / "sources.json"), words)


def test_a_missing_shard_is_refused_naming_it(tmp_path: Path, collected: Path) -> None:
    collect = listing(tmp_path, collected, lambda e: {"format": 2, "shards": [e]})
    (collect / "shard-0.mcap").unlink()
    refused(lambda: artifacts.read_sources(collect), str(collect / "shard-0.mcap"), "cannot be read", "collect again")


def test_a_shard_listed_twice_is_refused_before_it_is_written(tmp_path: Path, collected: Path) -> None:
    shard = collected / "collect" / "shard-0.mcap"
    refused(lambda: artifacts.write_sources(tmp_path, [shard, shard]), str(shard), "twice")
    assert not (tmp_path / "sources.json").exists()


def test_an_old_list_of_absolute_paths_is_still_read_with_a_warning(tmp_path: Path, collected: Path,
                                                                     caplog: pytest.LogCaptureFixture) -> None:
    shard = collected / "collect" / "shard-0.mcap"
    (tmp_path / "sources.json").write_text(json.dumps([str(shard)]))
    with caplog.at_level(logging.WARNING, logger="graspal.core.artifacts"):
        assert artifacts.read_sources(tmp_path) == [shard]
    assert any("collect again" in r.getMessage() for r in caplog.records)


def test_adopted_recordings_outside_the_run_are_listed_by_absolute_path(tmp_path: Path, collected: Path) -> None:
    run_pipeline(compose_run(["+backend=dataset", f"backend.path={collected}", "stages=[collect]"]), tmp_path,
                 STAGES)
    (entry,) = sources_of(tmp_path)["shards"]
    assert entry["path"] == str(collected / "collect" / "shard-0.mcap")
    assert artifacts.read_sources(tmp_path / "collect") == [collected / "collect" / "shard-0.mcap"]


# --- a full disk: train, query, a figure ----------------------------------------------------------------------

def pages(run: Path) -> int:
    """The bytes ``run``'s files take on a tmpfs (whole pages)."""
    return sum(-(-p.stat().st_size // PAGE) * PAGE for p in run.rglob("*") if p.is_file())


@pytest.fixture(scope="module")
def trained(collected: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 2-epoch train run, uninterrupted: by the command, with the environment (one torch thread) of the runs it is
    compared with, since the reduction order, and so the last bits, may change with the thread count (they do on
    AVX-512 kernels)."""
    reference = tmp_path_factory.mktemp("trained")
    done = run_graspal(*TRAIN, f"from_run={collected}", f"hydra.run.dir={reference}", cwd=reference, env=ENV)
    assert done.returncode == 0, done.stderr[-3000:]
    return reference


@pytest.fixture(scope="module")
def full_train(collected: Path, trained: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The same train run by the command on a disk that fills up at its second epoch's checkpoint; then space is
    freed (the filler removed) and the command run again, with ``$TMPDIR`` on a full file system."""
    tmp, reference = tmp_path_factory.mktemp("full_train"), trained
    last = (reference / "train" / "last.ckpt").stat().st_size
    free = pages(reference) + 64 * PAGE + last // 2  # the first epoch fits, the second's last.ckpt does not
    disk, temp, out = folders(tmp, "disk", "temp", "out")
    command = f"{GRASPAL} {' '.join(TRAIN)} from_run={collected} hydra.run.dir={disk}/run"
    script = (f"mount -t tmpfs -o size=64m tmpfs {disk} && mount -t tmpfs -o size=64k tmpfs {temp} || exit 99\n"
              f"head -c {64 * 2**20 - free} /dev/zero > {disk}/filler; head -c 1m /dev/zero > {temp}/filler\n"
              f"{command} 2> {out}/first.err; echo $? > {out}/first.rc\n"
              f"ls -a {disk}/run/train > {out}/first.ls; cp {disk}/run/train/last.ckpt {out}/first-last.ckpt\n"
              f"rm {disk}/filler\n"
              f"TMPDIR={temp} {command} 2> {out}/second.err; echo $? > {out}/second.rc\n"
              f"cp -a {disk}/run {out}/run\n")
    rc, err = in_namespace(script, tmp)
    assert rc == 0, err[-3000:]
    return {"disk": disk, "out": out, "reference": reference}


def test_a_full_disk_during_train_is_one_line_naming_the_checkpoint_and_its_file_system(full_train: dict) -> None:
    out, disk = full_train["out"], full_train["disk"]
    rc = int((out / "first.rc").read_text())
    line = one_line((rc, (out / "first.err").read_text()), 2, f"{disk}/run/train/", "No space left on device",
                    f"on the file system at {disk} ")
    assert ".ckpt" in line


def test_a_full_disk_during_train_leaves_the_last_checkpoint_whole(full_train: dict) -> None:
    out = full_train["out"]
    assert not [n for n in (out / "first.ls").read_text().split() if n.endswith(".tmp")]  # no temporary left
    assert len(load_checkpoint(out / "first-last.ckpt")["graspal"]["history"]) == 1  # the first epoch's, whole


def test_after_space_is_freed_the_rerun_resumes_to_the_uninterrupted_result_with_a_full_tmpdir(
        full_train: dict) -> None:
    out, reference = full_train["out"], full_train["reference"]
    assert int((out / "second.rc").read_text()) == 0, (out / "second.err").read_text()[-3000:]
    for name in ("epochs.csv", "novel_objects.csv", "val_objects.csv"):
        assert (out / "run" / "train" / name).read_text() == (reference / "train" / name).read_text(), name
    assert json.loads((out / "run" / "manifest.json").read_text())["stages"]["train"]["status"] == "done"


PNG_SCRIPT = """
import sys
from pathlib import Path
from graspal.core.atomic import DiskError
from graspal.training.plot import plot_val_accuracy
try:
    plot_val_accuracy({"conv3": [{"epoch": 1, "val_accuracy": 0.5}, {"epoch": 2, "val_accuracy": 0.75}]},
                      Path(sys.argv[1]))
except DiskError as err:
    print(err, file=sys.stderr)
    sys.exit(2)
"""


@pytest.fixture(scope="module")
def full_query(collected: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """A query on a 1 MiB disk (its state does not fit), then a figure written on that disk filled up."""
    tmp = tmp_path_factory.mktemp("full_query")
    disk, out = folders(tmp, "disk", "out")
    script = (f"mount -t tmpfs -o size=1m tmpfs {disk} || exit 99\n"
              f"{GRASPAL} {' '.join(QUERY)} from_run={collected} hydra.run.dir={disk}/run 2> {out}/query.err;"
              f" echo $? > {out}/query.rc\n"
              f"ls -a {disk}/run/query > {out}/query.ls\n"
              f"head -c 2m /dev/zero > {disk}/filler 2> /dev/null\n"
              f"{sys.executable} -c '{PNG_SCRIPT}' {disk}/val_accuracy.png 2> {out}/png.err; echo $? > {out}/png.rc\n"
              f"ls -a {disk} > {out}/png.ls\n")
    rc, err = in_namespace(script, tmp)
    assert rc == 0, err[-3000:]
    return {"disk": disk, "out": out}


def test_a_full_disk_during_query_is_one_line_naming_the_state_and_its_file_system(full_query: dict) -> None:
    out, disk = full_query["out"], full_query["disk"]
    one_line((int((out / "query.rc").read_text()), (out / "query.err").read_text()), 2,
             f"{disk}/run/query/{STATE}: No space left on device on the file system at {disk} ")
    assert not [n for n in (out / "query.ls").read_text().split() if n.endswith(".tmp") or n == STATE]


def test_a_figure_on_a_full_disk_is_one_line_and_leaves_no_empty_png(full_query: dict) -> None:
    out, disk = full_query["out"], full_query["disk"]
    one_line((int((out / "png.rc").read_text()), (out / "png.err").read_text()), 2,
             f"{disk}/val_accuracy.png: No space left on device on the file system at {disk} ")
    assert not [n for n in (out / "png.ls").read_text().split() if "val_accuracy" in n]


# --- damage read as damage: a CSV cut mid-row, a resume state that disagrees with itself ------------------------

@pytest.fixture(scope="module")
def queried(collected: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("queried")
    run_pipeline(compose_run([*QUERY, f"from_run={collected}"]), root, STAGES)
    return root


CUT_CSV: dict[str, Callable[[str], str]] = {  # the text of a whole CSV file -> the damaged text
    "cut mid-number": lambda text: text[:-3],
    "cut after a comma": lambda text: text[: text.rstrip("\n").rindex(",") + 1],
    "a row of fewer fields": lambda text: text[: text.rstrip("\n").rindex(",")] + "\n",
    "a row of more fields": lambda text: text.rstrip("\n") + ",7\n",
}


@pytest.mark.parametrize("case", list(CUT_CSV))
def test_a_damaged_curve_csv_is_refused_naming_it(tmp_path: Path, queried: Path, case: str) -> None:
    curve = artifacts.CURVE.at(tmp_path)
    curve.write_text(CUT_CSV[case](artifacts.CURVE.of_run(queried).read_text()))
    refused(lambda: artifacts.read_curve(tmp_path), str(curve), "expected the query stage's learning curve")


@pytest.mark.parametrize("case", list(CUT_CSV))
def test_a_damaged_epochs_csv_is_refused_naming_it(tmp_path: Path, trained: Path, case: str) -> None:
    metrics = artifacts.METRICS.at(tmp_path)
    metrics.write_text(CUT_CSV[case](artifacts.METRICS.of_run(trained).read_text()))
    refused(lambda: artifacts.read_metrics(tmp_path), str(metrics), "expected the train stage's metrics")


def test_a_curve_cut_mid_row_is_a_failed_run_in_the_report(tmp_path: Path, queried: Path) -> None:
    run = copy_run(queried, tmp_path / "run")
    curve = artifacts.CURVE.of_run(run)
    curve.write_text(curve.read_text()[:-3])
    (problem,) = load_sweep([run]).problems
    assert problem.status == "failed" and str(curve) in problem.reason and "cut short" in problem.reason


def damaged(state: dict, change: Callable[[dict], None]) -> dict:
    change(state)
    return state


def set_curve(key: str, value: Any, row: int = -1) -> Callable[[dict], None]:
    return lambda s: s["curve"][row].update({key: value})


def set_labelled(change: Callable[[list, int], list]) -> Callable[[dict], None]:
    return lambda s: s.update(labelled=change(s["labelled"], s["settings"]["pool"]))


BAD_STATES: dict[str, tuple[Callable[[dict], None], str]] = {  # damage to a state, and the words refusing it
    "a curve accuracy of 7.5": (set_curve("accuracy", 7.5), "accuracy=7.5: expected an accuracy in [0, 1]"),
    "L naming a row past the pool": (set_labelled(lambda l, n: [*l[:-1], n + 3]), "not one of the pool's"),
    "L naming a negative row": (set_labelled(lambda l, n: [-1, *l[1:]]), "not one of the pool's"),
    "L naming a row twice": (set_labelled(lambda l, n: [*l[:-1], l[0]]), "a row twice"),
    "L of text": (set_labelled(lambda l, n: [str(i) for i in l]), "not one of the pool's"),
    "a curve one query short of L": (lambda s: s["curve"].pop(), "the curve ends at |L|"),
    "a query naming a row past the pool": (set_curve("index", 10**6), "names a row outside the pool's"),
    "queries out of order": (set_curve("query", 0), "expected 3 (queries 0, 1, 2, ...)"),
    "a label of 2": (set_curve("label", 2), "its label γ ∈ {0, 1}"),
    "a negative time": (set_curve("update_s", -1.0), "a negative time"),
    "a curve of text": (lambda s: s.update(curve="0,10,0.5"), "curve"),
}


@pytest.mark.parametrize("case", list(BAD_STATES))
def test_a_state_that_disagrees_with_itself_is_refused_naming_it(tmp_path: Path, queried: Path, case: str) -> None:
    change, words = BAD_STATES[case]
    state = read_state(queried / "query" / STATE)
    torch.save(damaged(state, change), tmp_path / STATE)
    refused(lambda: load_state(tmp_path, state["settings"]), str(tmp_path / STATE), words)


def test_a_lockstep_batch_naming_a_row_past_the_pool_is_refused_naming_it(tmp_path: Path, queried: Path) -> None:
    state = read_state(queried / "query" / STATE)
    good = {k: v for k, v in state.items() if k != "version"}
    bad = damaged(dict(good, labelled=list(good["labelled"])), set_labelled(lambda l, n: [*l[:-1], n]))
    save_batch(tmp_path / "batch.pt", [good, bad])
    refused(lambda: load_batch(tmp_path / "batch.pt", [state["settings"]] * 2), str(tmp_path / "batch.pt"),
            "not one of the pool's")


def test_a_query_resumed_from_a_state_of_accuracy_7_5_is_refused_and_the_state_kept(
        tmp_path: Path, collected: Path, queried: Path) -> None:
    run = copy_run(queried, tmp_path / "run")
    state = run / "query" / STATE
    torch.save(damaged(read_state(state), set_curve("accuracy", 7.5)), state)
    manifest = json.loads((run / "manifest.json").read_text())
    manifest["stages"]["query"]["status"] = "failed"  # as a query killed mid-episode leaves it: resumed on a rerun
    (run / "manifest.json").write_text(json.dumps(manifest))
    before, curve = state.read_bytes(), artifacts.CURVE.of_run(run).read_bytes()
    refused(lambda: run_pipeline(compose_run([*QUERY, f"from_run={collected}"]), run, STAGES), str(state),
            "curve row 4, accuracy=7.5")
    assert state.read_bytes() == before and artifacts.CURVE.of_run(run).read_bytes() == curve
    assert json.loads((run / "manifest.json").read_text())["stages"]["query"]["status"] == "failed"

"""The label stage's library on hand-made trials, and on trials read back from a real shard."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from test_recording import synthetic_trial

from graspal.core.samples import Samples
from graspal.core.trial import PREGRASP, ControllerState
from graspal.recording import ShardWriter, read_trials
from graspal.recording.labelling import build_dataset, select_frames

C, Q, U = ControllerState.CONVERGED, ControllerState.QUIESCENT, ControllerState.UNDEFINED
FRAMES = {"train": 3, "test": 2}


def scene() -> list:
    """Train: 3 γ=1, 1 γ=0, 1 UNDEFINED; test (novel objects): 1 γ=1, 1 γ=0, 1 UNDEFINED."""
    return [
        synthetic_trial(0, "train", C, n_frames=8, target="mug"),
        synthetic_trial(1, "train", C, n_frames=8, target="box"),
        synthetic_trial(2, "train", Q, n_frames=8, target="mug"),
        synthetic_trial(3, "train", U, n_frames=8),
        synthetic_trial(4, "train", C, n_frames=2, target="mug"),  # fewer frames than asked: all are used
        synthetic_trial(5, "test", C, n_frames=8, target="duck"),
        synthetic_trial(6, "test", Q, n_frames=8, target="duck"),
        synthetic_trial(7, "test", U, n_frames=8, target="duck"),
    ]


def assert_same_samples(a: Samples, b: Samples) -> None:
    for name in ("z", "g", "s", "y", "trial", "target", "t"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes(), name


def test_counts_labels_and_balance() -> None:
    data = build_dataset(scene(), FRAMES, np.random.default_rng(0))
    train, test = data.samples["train"], data.samples["test"]
    assert len(train) == 3 * 3 + 2 and len(test) == 2 * 2
    assert train.z.shape == (11, 120, 160) and train.z.dtype == np.float32
    assert train.g.shape == (11, 7) and train.s.shape == (11, 1) and train.y.dtype == np.int64
    assert train.trial.tolist() == [0, 0, 0, 1, 1, 1, 2, 2, 2, 4, 4]
    assert train.y.tolist() == [1, 1, 1, 1, 1, 1, 0, 0, 0, 1, 1]
    assert train.target.tolist()[:6] == ["mug"] * 3 + ["box"] * 3
    assert [(e.trial_id, e.split, e.outcome) for e in data.excluded] == [(3, "train", U), (7, "test", U)]
    balance = data.balance()
    assert balance["splits"]["train"]["trials"] == {"1": 3, "0": 1}
    assert balance["splits"]["train"]["samples"] == {"1": 8, "0": 3}
    assert balance["splits"]["train"]["by_target"]["mug"] == {
        "trials": {"1": 2, "0": 1},
        "samples": {"1": 5, "0": 3},
    }
    duck = {"trials": {"1": 1, "0": 1}, "samples": {"1": 2, "0": 2}}
    assert balance["splits"]["test"]["by_target"] == {"duck": duck}
    assert balance["excluded"]["trials"] == 2
    assert balance["excluded"]["by_reason"] == {"hands too close: safety stop": 2}
    assert balance["excluded"]["by_split"] == {"test": 1, "train": 1}
    assert json.loads(json.dumps(balance)) == balance  # label/balance.json


def test_splits_are_kept_apart() -> None:
    trials = scene()
    data = build_dataset(trials, FRAMES, np.random.default_rng(0))
    split_of = {t.trial_id: t.split for t in trials}
    for split, samples in data.samples.items():
        assert {split_of[int(k)] for k in samples.trial} == {split}
    assert not set(data.samples["train"].trial.tolist()) & set(data.samples["test"].trial.tolist())


def test_frames_are_reproducible_and_follow_the_seed() -> None:
    trials = scene()
    a = build_dataset(trials, FRAMES, np.random.default_rng(42))
    b = build_dataset(reversed(trials), FRAMES, np.random.default_rng(42))  # another order, same dataset
    for split in FRAMES:
        assert_same_samples(a.samples[split], b.samples[split])
    c = build_dataset(trials, FRAMES, np.random.default_rng(43))
    assert a.samples["train"].t.tolist() != c.samples["train"].t.tolist()
    alone = build_dataset([trials[2]], FRAMES, np.random.default_rng(42))  # a trial's frames ignore the others
    assert alone.samples["train"].t.tolist() == a.samples["train"].t[a.samples["train"].trial == 2].tolist()


def test_each_stratum_gives_one_frame_and_the_first_is_the_pre_action_view() -> None:
    rng = np.random.default_rng(0)
    seen = set()
    for _ in range(50):
        picks = select_frames(200, 20, rng)
        assert picks[0] == 0 and len(picks) == 20
        assert np.all(picks // 10 == np.arange(20))  # one frame in each tenth of 200 frames
        seen.add(tuple(picks))
    assert len(seen) == 50
    assert select_frames(200, 20, np.random.default_rng(0), include_first=False)[0] != 0
    assert select_frames(5, 20, rng).tolist() == [0, 1, 2, 3, 4]
    with pytest.raises(ValueError, match="count=0"):
        select_frames(5, 0, rng)


def test_relabelled_outcome_decides_and_controllers_restrict_frames() -> None:
    trials = scene()

    def flip(trial):  # stands in for relabel(trial, eps1, eps2) with other ε's
        return {C: Q, Q: C}.get(trial.outcome, ControllerState.TRANSIENT if trial.trial_id == 3 else U)

    data = build_dataset(trials, FRAMES, np.random.default_rng(0), outcome=flip, controllers=("reach",))
    train = data.samples["train"]
    assert train.y.tolist() == [0, 0, 0, 0, 0, 0, 1, 1, 1, 0]  # trial 4 has one reach frame
    reach_times = {f.t for t in trials for f in t.frames if f.controller == "reach"}
    assert set(train.t.tolist()) <= {np.float32(t) for t in reach_times}
    excluded = {e.trial_id: e.reason for e in data.excluded}
    assert excluded == {
        3: "transient under the configured ε1, ε2 (recorded undefined)",
        7: "hands too close: safety stop",
    }


def test_bad_input_is_named() -> None:
    with pytest.raises(ValueError, match="trial 0: split 'train'"):
        build_dataset([synthetic_trial(0)], {"test": 10}, np.random.default_rng(0))
    with pytest.raises(ValueError, match=r"frames_per_trial\['test'\]=0"):
        build_dataset([], {"train": 20, "test": 0}, np.random.default_rng(0))
    with pytest.raises(ValueError, match="trial 1 appears twice"):
        build_dataset([synthetic_trial(1), synthetic_trial(1)], FRAMES, np.random.default_rng(0))


def test_from_a_shard_to_saved_samples(tmp_path: Path) -> None:
    trials = scene()
    with ShardWriter(tmp_path / "shard-0.mcap", "seed: 0\n") as writer:
        for trial in trials:
            writer.write(trial)
    from_file = build_dataset(read_trials(tmp_path / "shard-0.mcap"), FRAMES, np.random.default_rng(5))
    in_memory = build_dataset(trials, FRAMES, np.random.default_rng(5))
    for split in FRAMES:
        assert_same_samples(from_file.samples[split], in_memory.samples[split])
        from_file.samples[split].save(tmp_path / f"{split}.npz")
        assert_same_samples(Samples.load(tmp_path / f"{split}.npz"), in_memory.samples[split])
    assert np.isnan(from_file.samples["train"].z).any()
    empty = build_dataset(trials[:3], FRAMES, np.random.default_rng(5)).samples["test"]
    assert len(empty) == 0 and empty.z.shape == (0, 120, 160)


def test_a_novel_split_keeps_exactly_each_trials_pregrasp_frames() -> None:
    with_pregrasp = synthetic_trial(5, "test", C, n_frames=8, target="duck")
    for frame in with_pregrasp.frames[:3]:
        frame.controller, frame.t = PREGRASP, 0.0
    without = synthetic_trial(6, "test", Q, n_frames=8, target="duck")  # recorded before pre-grasp frames
    data = build_dataset([synthetic_trial(0), with_pregrasp, without], {"train": 3}, np.random.default_rng(0),
                         pregrasp_splits=("test",))
    test = data.samples["test"]
    assert test.trial.tolist() == [5, 5, 5] and test.t.tolist() == [0.0, 0.0, 0.0]
    assert [z.tobytes() for z in test.z] == [f.depth.tobytes() for f in with_pregrasp.frames[:3]]
    assert [(e.trial_id, e.reason) for e in data.excluded] == [
        (6, "no pre-grasp frames (recorded before graspal took them: collect again)")]
    with pytest.raises(ValueError, match="drawn and pre-grasp both"):
        build_dataset([], {"test": 3}, np.random.default_rng(0), pregrasp_splits=("test",))

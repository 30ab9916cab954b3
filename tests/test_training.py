"""The training library with real Lightning runs on a small synthetic grasp world.

The world: a depth camera looks down at a floor 1 m away; each trial shows one box of height h
(a rectangle of depth 1 − h) and a grasp goal at height z_L = z_R. The grasp converges (γ = 1)
exactly when the box reaches the goal height, h > z_L, so the label depends on both z and g.
The box height is drawn independently of γ, so the image alone predicts no better than chance.
Training boxes have widths 10, 16, 26 px; the novel test boxes 13 and 20 px.
"""

from __future__ import annotations

import csv
import functools
import json
import shutil
from pathlib import Path

import lightning as L
import numpy as np
import pytest
import torch
from lightning.pytorch.callbacks import EarlyStopping, ModelCheckpoint
from omegaconf import OmegaConf

from graspal.app.orchestrator import StageContext, make_fabric
from graspal.app.rundir import RunDir
from graspal.app.schema import to_schema
from graspal.app.stages.train import Train
from graspal.core import artifacts
from graspal.core.errors import ConfigError, InputError
from graspal.core.pool import Pool
from graspal.core.samples import Samples
from graspal.networks.conv import ConvNet
from graspal.training.checkpoint import CheckpointMismatch, load_weights, network_from_checkpoint
from graspal.training.config import OptimizerConfig, TrainConfig
from graspal.training.data import split_by_trial, subsample_frames
from graspal.training.evaluate import Scores, learned_nothing, object_table, write_object_tables
from graspal.training.fit import fit
from graspal.training.inputs import input_check
from graspal.training.module import balance_weights, mirrored
from graspal.training.predict import TrialPredictions, accuracy, decide, predict_trials, probabilities
from graspal.training.step import build_optimizer

SIZE = (60, 80)
TRAIN_BOXES = {"box-10": 10, "box-16": 16, "box-26": 26}
NOVEL_BOXES = {"novel-13": 13, "novel-20": 20}


def world(trials: int, boxes: dict[str, int], seed: int, frames: int = 5, first_trial: int = 0) -> Samples:
    """``trials`` grasp trials of ``frames`` noisy depth frames each (NaN where the sensor drops out)."""
    rng = np.random.default_rng(seed)
    h_px, w_px = SIZE
    names = list(boxes)
    z, g, s, y, trial, target, t = [], [], [], [], [], [], []
    for i in range(trials):
        name = names[rng.integers(len(names))]
        width = boxes[name]
        height = rng.uniform(0.15, 0.5)  # independent of γ: the image alone cannot tell
        goal_height = height + rng.choice([-1, 1]) * rng.uniform(0.06, 0.2)
        cx, cy = rng.integers(width, w_px - width), rng.integers(15, h_px - 15)
        x = rng.uniform(0.25, 0.43)
        goal = np.array([x, 0.3, goal_height, x, -0.3, goal_height, 0.0], np.float32)
        head = rng.uniform(-0.3, 0.3)
        for f in range(frames):
            img = np.full(SIZE, 1.0, np.float32)
            img[cy - width // 2 : cy + width // 2, cx - width // 2 : cx + width // 2] -= height
            img += rng.normal(0, 0.01, SIZE).astype(np.float32)
            img[rng.random(SIZE) < 0.01] = np.nan
            z.append(img)
            g.append(goal)
            s.append([head])
            y.append(int(height > goal_height))
            trial.append(first_trial + i)
            target.append(name)
            t.append(0.1 * f)
    return Samples(z=np.stack(z), g=np.stack(g), s=np.array(s, np.float32), y=np.array(y, np.int64),
                   trial=np.array(trial, np.int64), target=np.array(target), t=np.array(t, np.float32))


def small_net(seed: int = 0, **overrides) -> ConvNet:
    config = dict(input_height=SIZE[0], input_width=SIZE[1], depth_min=0.5, depth_max=1.5, hidden=64)
    return ConvNet(ConvNet.Config(**{**config, **overrides}), seed=seed)


def adam(lr: float = 1e-3, **overrides) -> TrainConfig:
    return TrainConfig(batch_size=32, optimizer=OptimizerConfig(name="adam", lr=lr), **overrides)


def epochs(n: int) -> functools.partial:
    """A Trainer of ``n`` epochs on the CPU, as the trainer group's default would make it."""
    return functools.partial(L.Trainer, max_epochs=n, accelerator="cpu", log_every_n_steps=10,
                             enable_model_summary=False)


def same_weights(a: torch.nn.Module, b: torch.nn.Module) -> bool:
    sa, sb = a.state_dict(), b.state_dict()
    return sa.keys() == sb.keys() and all(torch.equal(sa[k], sb[k]) for k in sa)


@pytest.fixture(scope="module")
def data() -> dict[str, Samples]:
    return {
        "train": world(160, TRAIN_BOXES, seed=1),
        "val": world(20, TRAIN_BOXES, seed=2, first_trial=1000),
        "novel": world(60, NOVEL_BOXES, seed=3, first_trial=2000),
    }


@pytest.fixture(scope="module")
def trained(data, tmp_path_factory) -> tuple[ConvNet, object]:
    net = small_net()
    result = fit(net, data["train"], data["val"], adam(), tmp_path_factory.mktemp("train"), seed=0, trainer=epochs(10))
    return net, result


def test_training_learns_what_generalises_to_novel_objects(data, trained) -> None:
    net, result = trained
    novel = data["novel"]
    frame = Scores.of(novel.y, probabilities(net, novel).argmax(1).numpy())
    assert frame.accuracy == pytest.approx(accuracy(net, novel))
    assert frame.accuracy >= 0.75, frame  # the majority guess scores max(p, 1 − p) ≈ 0.57 here
    assert frame.normalised_error <= 0.6, frame
    trials = predict_trials(net, novel, k=5)
    assert len(trials.trial) == 60
    scores = write_object_tables(trials, result.out_dir)
    assert scores.accuracy >= 0.75, scores
    table = (result.out_dir / "novel_objects.md").read_text()
    assert "| novel-13 |" in table and "| **Total** |" in table
    rows = artifacts.read_object_table(result.out_dir)
    assert [r.target for r in rows] == ["novel-13", "novel-20"]  # the Total row is the report's own
    assert sum(r.attempts_gamma1 + r.attempts_gamma0 for r in rows) == 60


def test_goals_matter_to_the_trained_network(data, trained) -> None:
    net, _ = trained
    novel = data["novel"]
    shuffled = novel.subset(np.arange(len(novel)))
    shuffled.g = novel.g[np.random.default_rng(0).permutation(len(novel))]
    assert accuracy(net, shuffled) < accuracy(net, novel) - 0.15


def test_run_directory_holds_checkpoints_metrics_plot_and_logs(trained) -> None:
    _, result = trained
    out = result.out_dir
    epoch, val_accuracy = artifacts.read_metrics(out)
    assert list(epoch) == list(range(1, 11)) and result.best_val_accuracy == val_accuracy.max()
    with open(artifacts.METRICS.at(out)) as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["epoch", "train_loss", "val_loss", "val_accuracy"]
    assert [int(r["epoch"]) for r in rows] == list(range(1, 11))
    assert float(rows[-1]["train_loss"]) < float(rows[0]["train_loss"])
    assert result.best_val_accuracy == max(float(r["val_accuracy"]) for r in rows)
    assert (out / "val_accuracy.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    record = (out / "checkpoint.json").read_text()
    assert '"architecture": "conv3"' in record and '"seed": 0' in record
    for name in ("best.ckpt", "last.ckpt"):
        checkpoint = torch.load(out / name, map_location="cpu", weights_only=True)
        assert checkpoint["graspal"]["network"]["signature"]["input_size"] == list(SIZE)
    assert len(torch.load(out / "last.ckpt", weights_only=True)["graspal"]["history"]) == 10
    best = torch.load(out / "best.ckpt", weights_only=True)["graspal"]["history"]
    assert len(best) == result.best_epoch


def test_checkpoint_reloads_and_predicts_identically(data, trained) -> None:
    net, result = trained
    z, g, s, _ = Pool.of(data["novel"])[torch.arange(40)]
    expected = net.eval()(z, g, s)
    fresh = load_weights(small_net(seed=99), result.last_checkpoint).eval()
    rebuilt = network_from_checkpoint(result.last_checkpoint).eval()
    assert torch.equal(fresh(z, g, s), expected)
    assert torch.equal(rebuilt(z, g, s), expected)


def test_mismatched_checkpoint_fails_saying_which(trained) -> None:
    _, result = trained
    with pytest.raises(CheckpointMismatch, match=r"written by network conv3 on 60×80 input, cannot load into conv5"):
        load_weights(small_net(conv_layers=5, input_height=90, input_width=120), result.last_checkpoint)
    with pytest.raises(CheckpointMismatch, match=r"input_size: checkpoint \[60, 80\], network \[120, 160\]"):
        load_weights(ConvNet(ConvNet.Config(hidden=64, depth_min=0.5, depth_max=1.5)), result.last_checkpoint)
    with pytest.raises(CheckpointMismatch, match=r"inputs.depth_max: checkpoint 1.5, network 3.5"):
        load_weights(small_net(depth_max=3.5), result.last_checkpoint)


def test_same_seed_gives_the_same_weights_bit_for_bit(data, tmp_path) -> None:
    train, val = data["train"].subset(np.arange(120)), data["val"].subset(np.arange(40))
    nets = [small_net(seed=5, dropout=0.3) for _ in range(3)]
    global_rng = torch.random.get_rng_state()
    for net, (name, seed) in zip(nets, [("a", 11), ("b", 11), ("c", 12)]):
        fit(net, train, val, adam(), tmp_path / name, seed=seed, trainer=epochs(2))
    assert torch.equal(torch.random.get_rng_state(), global_rng)  # all randomness came from the seeds
    assert same_weights(nets[0], nets[1])
    assert not same_weights(nets[0], nets[2])
    assert artifacts.METRICS.at(tmp_path / "a").read_text() == artifacts.METRICS.at(tmp_path / "b").read_text()


def test_resumed_run_equals_uninterrupted_run_and_rerun_is_idempotent(data, tmp_path, capsys) -> None:
    train, val = data["train"].subset(np.arange(120)), data["val"].subset(np.arange(40))
    whole, resumed = small_net(seed=1, dropout=0.3), small_net(seed=1, dropout=0.3)
    fit(whole, train, val, adam(), tmp_path / "whole", seed=4, trainer=epochs(3))
    killed = small_net(seed=1, dropout=0.3)
    fit(killed, train, val, adam(), tmp_path / "resumed", seed=4, trainer=epochs(1))  # "killed" after epoch 1
    capsys.readouterr()
    result = fit(resumed, train, val, adam(), tmp_path / "resumed", seed=4, trainer=epochs(3))
    bar = next(line for line in capsys.readouterr().err.replace("\r", "\n").splitlines() if line.startswith("train"))
    assert "| 1/3 [" in bar  # the bar starts past the epoch the checkpoint holds
    assert same_weights(whole, resumed)
    assert artifacts.METRICS.at(tmp_path / "whole").read_text() == artifacts.METRICS.at(tmp_path / "resumed").read_text()
    again = small_net(seed=1, dropout=0.3)
    assert fit(again, train, val, adam(), tmp_path / "resumed", seed=4, trainer=epochs(3)).history == result.history
    assert same_weights(again, whole)
    with pytest.raises(ValueError, match=r"holds another run.*seed: checkpoint 4, this run 5"):
        fit(small_net(seed=1, dropout=0.3), train, val, adam(), tmp_path / "resumed", seed=5, trainer=epochs(3))


def test_k_sum_decides_by_summed_probability_not_by_vote() -> None:
    # Three frames lean to γ = 1, two are sure of γ = 0: the sum says 0, a majority vote would say 1.
    p1 = torch.tensor([0.6, 0.6, 0.6, 0.0, 0.0])
    assert decide(torch.stack([1 - p1, p1], dim=1)) == 0
    assert decide(torch.tensor([[0.2, 0.8], [0.6, 0.4]])) == 1


def test_predict_trials_sums_the_first_k_frames_of_each_trial(data, trained) -> None:
    net, _ = trained
    novel = data["novel"].subset(np.arange(len(data["novel"]))[::-1].copy())  # frames out of time order
    trials = predict_trials(net, novel, k=3)
    p = probabilities(net, novel)
    for trial, score, predicted in zip(trials.trial, trials.score, trials.predicted):
        rows = np.flatnonzero((novel.trial == trial) & (novel.t < 0.25))  # t = 0, 0.1, 0.2
        assert len(rows) == 3
        np.testing.assert_allclose(score, p[rows].sum(0).numpy(), rtol=1e-6)
        assert predicted == int(p[rows].sum(0).argmax())


def test_object_table_and_scores_follow_table_i() -> None:
    trials = TrialPredictions(
        trial=np.arange(7), target=np.array(["mug", "mug", "mug", "box", "box", "box", "box"]),
        y=np.array([1, 1, 0, 0, 0, 0, 0]), predicted=np.array([1, 0, 0, 0, 0, 1, 0]), score=np.zeros((7, 2)))
    rows = {r.target: r for r in object_table(trials)}
    assert (rows["mug"].correct_gamma1, rows["mug"].attempts_gamma1, rows["mug"].correct_gamma0,
            rows["mug"].attempts_gamma0) == (1, 2, 1, 1)
    assert (rows["box"].attempts_gamma1, rows["box"].correct_gamma0, rows["box"].attempts_gamma0) == (0, 3, 4)
    assert rows["Total"].accuracy == pytest.approx(5 / 7)
    scores = Scores.of(trials.y, trials.predicted)
    assert scores.accuracy_gamma1 == 0.5 and scores.accuracy_gamma0 == 0.8
    assert scores.base_rate == pytest.approx(2 / 7)
    assert scores.normalised_error == pytest.approx((2 / 7) / (2 / 7))
    majority = Scores.of(trials.y, np.zeros(7, dtype=np.int64))
    assert majority.normalised_error == pytest.approx(1.0)


def test_novel_objects_markdown_shows_dashes_for_absent_states(tmp_path) -> None:
    trials = TrialPredictions(trial=np.arange(3), target=np.array(["ball", "ball", "can"]),
                              y=np.array([0, 0, 1]), predicted=np.array([0, 0, 1]), score=np.zeros((3, 2)))
    write_object_tables(trials, tmp_path)
    lines = (tmp_path / "novel_objects.md").read_text().splitlines()
    assert lines[0] == "Trials on the sealed test objects (split `test`)."
    assert lines[4] == "| ball |  | - | 2/2 | 100.00% |"  # no expectation given: an empty Expected cell
    assert lines[5] == "| can |  | 1/1 | - | 100.00% |"
    write_object_tables(trials, tmp_path, split="near")
    assert (tmp_path / "near_objects.md").read_text().startswith("Trials on the near twins of training objects")


def test_subsample_keeps_evenly_spaced_frames_of_every_trial() -> None:
    samples = world(3, TRAIN_BOXES, seed=5, frames=8)
    kept = subsample_frames(samples, 0.25)
    for trial in range(3):
        assert kept.t[kept.trial == trial].tolist() == pytest.approx([0.0, 0.7])
    assert len(subsample_frames(samples, 0.01)) == 3  # at least one frame per trial
    assert subsample_frames(samples, 1.0) is samples


def test_split_by_trial_keeps_each_trial_on_one_side(data) -> None:
    rest, held = split_by_trial(data["train"], 0.25, seed=0)
    assert not set(rest.trial) & set(held.trial)
    assert len(set(held.trial)) == 40 and len(rest) + len(held) == len(data["train"])


def test_optimisers_are_the_papers_and_lr_follows_the_chosen_one() -> None:
    params = [torch.nn.Parameter(torch.zeros(2))]
    rms = build_optimizer(params, OptimizerConfig())
    assert isinstance(rms, torch.optim.RMSprop)
    assert rms.param_groups[0]["lr"] == 1e-5 and rms.param_groups[0]["alpha"] == 0.99
    config = to_schema(TrainConfig, {"optimizer": {"name": "adam"}}, "train")
    opt = build_optimizer(params, config.optimizer)
    assert isinstance(opt, torch.optim.Adam) and opt.param_groups[0]["lr"] == 1e-4
    with pytest.raises(ConfigError, match="name='sgd'"):
        to_schema(TrainConfig, {"optimizer": {"name": "sgd"}}, "train")
    with pytest.raises(ConfigError, match="subsample=0.0"):
        to_schema(TrainConfig, {"subsample": 0.0}, "train")


def test_proposed_train_yaml_is_accepted() -> None:
    config = to_schema(TrainConfig, OmegaConf.create(TRAIN_YAML), "train")
    assert config.subsample == 0.25 and config.optimizer.learning_rate == 1e-5 and config.checkpoint_every == 10


TRAIN_YAML = """
batch_size: 128
optimizer: {name: rmsprop, lr: null, alpha: 0.99, eps: 1.0e-8, weight_decay: 0.0}
subsample: 0.25
val_fraction: 0.2
predictions_per_trial: 5
eval_batch_size: 256
class_balance: false
patience: 0
checkpoint_every: 10
"""


@pytest.mark.parametrize("field", ["y", "g"])
def test_pool_refuses_malformed_samples(data, field: str) -> None:
    bad = data["val"].subset(np.arange(10))
    if field == "y":
        bad.y = bad.y + 1
        match = r"samples.y: expected labels"
    else:
        bad.g = bad.g[:, :6]
        match = r"samples.g: expected shape \(10, 7\)"
    with pytest.raises(ValueError, match=match):
        Pool.of(bad)


def one_class_net(gamma: int) -> ConvNet:
    """A real conv1 whose output bias is so large toward ``gamma`` that it predicts nothing else."""
    net = small_net(conv_layers=1)
    with torch.no_grad():
        net.output.bias.copy_(torch.tensor([100.0, -100.0]) * (1 - 2 * gamma))
    return net


def test_a_network_predicting_one_class_is_said_to_have_learned_nothing(data, trained, tmp_path) -> None:
    novel = data["novel"]
    for gamma in (0, 1):
        net = one_class_net(gamma)
        frames = Scores.of(novel.y, probabilities(net, novel).argmax(1).numpy())
        assert frames.predicted_gamma1 == gamma and frames.accuracy == pytest.approx((novel.y == gamma).mean())
        warning = learned_nothing("novel objects, per sample", frames)
        assert warning.startswith(f"novel objects, per sample: the network predicts γ = {gamma} for every sample")
        trials = write_object_tables(predict_trials(one_class_net(gamma), novel, k=5), tmp_path)
        assert f"predicts γ = {gamma} for every trial" in learned_nothing("novel objects, per trial", trials)
        assert "**Warning:**" in (tmp_path / "novel_objects.md").read_text()
    net, result = trained  # a network that learned: no warning
    learned = Scores.of(novel.y, probabilities(net, novel).argmax(1).numpy())
    assert learned_nothing("novel objects, per sample", learned) is None
    assert "Warning" not in (result.out_dir / "novel_objects.md").read_text()


def test_no_better_than_the_base_rate_is_said_in_words() -> None:
    y = np.array([0] * 7 + [1] * 3)
    scores = Scores.of(y, np.array([0] * 6 + [1] + [0, 0, 1]))  # 2 of 3 γ = 1 missed, one γ = 0: error 0.3
    assert scores.majority_accuracy == 0.7 and scores.normalised_error == pytest.approx(1.0)
    assert "no better than the majority class's 0.700 (normalised error 1.00 ≥ 0.9)" in learned_nothing("x", scores)
    assert learned_nothing("x", Scores.of(y, y)) is None


def stage_context(tmp_path, train: Samples, test: Samples, max_epochs: int, **settings) -> StageContext:
    """The train stage's context over a label directory holding ``train``, and ``test`` as both the validation
    and the sealed test objects, on the CPU."""
    label = tmp_path / "label"
    label.mkdir()
    artifacts.write_samples(label, "train", train)
    artifacts.write_samples(label, "val", test)
    artifacts.write_samples(label, "test", test)
    network = {"_target_": "graspal.networks.conv.ConvNet", "conv_layers": 1, "input_height": SIZE[0],
               "input_width": SIZE[1], "depth_min": 0.5, "depth_max": 1.5, "hidden": 64}
    trainer = {"_target_": "lightning.pytorch.Trainer", "max_epochs": max_epochs, "accelerator": "cpu"}
    cfg = OmegaConf.create({"seed": 0, "fabric": {"accelerator": "cpu", "precision": "32-true"}, "network": network,
                            "trainer": trainer})
    out = tmp_path / "train"
    out.mkdir()
    return StageContext(cfg, RunDir(tmp_path), out, {"label": label}, make_fabric(cfg, tmp_path), adam(**settings))


def test_train_stage_names_its_metrics_and_warns_when_one_class_is_all_it_predicts(data, tmp_path) -> None:
    train = data["train"].subset(np.arange(400))
    train.y = np.where(train.trial < 4, 1, 0)  # 4 trials of γ = 1 in 80: the majority is all it learns
    headline = Train().run(stage_context(tmp_path, train, data["novel"], max_epochs=2))
    summary = json.loads(artifacts.TRAIN_SUMMARY.of_run(tmp_path).read_text())
    read = artifacts.read_train_summary(tmp_path / "train")
    assert read.network == "ConvNet" and read.warnings == tuple(summary["warnings"])  # no option named: the class
    assert list(headline)[:6] == ["heldout_training_object_accuracy", "heldout_majority_accuracy",
                                  "novel_object_accuracy_per_sample", "novel_majority_accuracy_per_sample",
                                  "novel_object_accuracy_per_trial", "novel_majority_accuracy_per_trial"]
    assert read.asymptote == headline["novel_object_accuracy_per_sample"]  # 000 §V, the report's
    assert summary["novel_objects_per_trial"]["accuracy"] == headline["novel_object_accuracy_per_trial"]
    heldout = summary["heldout_training_objects"]
    assert heldout["predicted_gamma1"] == 0.0 and heldout["accuracy"] == heldout["majority_accuracy"]
    assert summary["best_epoch"] >= 1 and "best_val_accuracy" not in summary
    for what in ("sealed test objects, per sample", "sealed test objects, per trial (K = 5)",
                 "validation objects, per trial (K = 5)"):
        assert any(w.startswith(f"{what}: the network predicts γ = 0 for every") for w in summary["warnings"])
    assert headline["warnings"] == summary["warnings"]


def test_early_stopping_ends_a_flat_run_and_a_resumed_run_stops_where_it_would(data, tmp_path) -> None:
    train, val = data["train"].subset(np.arange(120)), data["val"].subset(np.arange(40))
    flat = dict(lr=1e-12, patience=2)  # predictions never change: held-out accuracy is flat from epoch 1
    whole = small_net(seed=1)
    result = fit(whole, train, val, adam(**flat), tmp_path / "whole", seed=4, trainer=epochs(10))
    assert (result.epochs_trained, result.stopped_early, result.best_epoch) == (3, True, 1)
    assert len(torch.load(result.last_checkpoint, weights_only=True)["graspal"]["history"]) == 3
    fit(small_net(seed=1), train, val, adam(**flat), tmp_path / "resumed", seed=4, trainer=epochs(2))  # "killed" after epoch 2
    resumed = small_net(seed=1)
    continued = fit(resumed, train, val, adam(**flat), tmp_path / "resumed", seed=4, trainer=epochs(10))
    assert continued.history == result.history
    assert same_weights(resumed, whole)
    again = small_net(seed=7)
    stays = fit(again, train, val, adam(**flat), tmp_path / "whole", seed=4, trainer=epochs(20))
    assert stays.epochs_trained == 3  # a run that stopped early stays stopped
    assert same_weights(again, whole)


@pytest.mark.parametrize("how", ["copied to another directory", "from a last.ckpt without the callbacks' state"])
def test_a_resumed_run_keeps_the_epoch_lightnings_callbacks_chose(data, tmp_path, monkeypatch, how: str) -> None:
    """ModelCheckpoint (best.ckpt) and EarlyStopping go on from the history: in a copied run directory Lightning
    restores no ModelCheckpoint state (its path changed), and an earlier graspal's last.ckpt holds none. The
    resumed run is named by a relative path: ModelCheckpoint removes a best.ckpt it knows by another name."""
    train, val = data["train"].subset(np.arange(120)), data["val"].subset(np.arange(40))
    flat = dict(lr=1e-12, patience=2)  # accuracy flat from epoch 1: the best stays epoch 1, training stops at 3
    whole = fit(small_net(seed=1), train, val, adam(**flat), tmp_path / "whole", seed=4, trainer=epochs(10))
    fit(small_net(seed=1), train, val, adam(**flat), tmp_path / "killed", seed=4, trainer=epochs(2))
    if how.startswith("copied"):
        shutil.copytree(tmp_path / "killed", tmp_path / "resumed")
    else:
        (tmp_path / "killed").rename(tmp_path / "resumed")
        last = torch.load(tmp_path / "resumed" / "last.ckpt", weights_only=True)
        assert any("EarlyStopping" in key for key in last.pop("callbacks"))
        torch.save(last, tmp_path / "resumed" / "last.ckpt")
    resumed = small_net(seed=1)
    monkeypatch.chdir(tmp_path)
    continued = fit(resumed, train, val, adam(**flat), Path("resumed"), seed=4, trainer=epochs(10))
    assert continued.history == whole.history and (continued.best_epoch, continued.epochs_trained) == (1, 3)
    assert torch.load(tmp_path / "resumed" / "best.ckpt", weights_only=True)["graspal"]["history"][-1]["epoch"] == 1


@pytest.mark.parametrize("callback, message", [
    (lambda out: EarlyStopping(monitor="val_loss"), "an EarlyStopping; the train stage stops early itself"),
    (lambda out: ModelCheckpoint(dirpath=out, monitor="val_loss"), "a ModelCheckpoint writing into the train stage's own"),
], ids=["a second EarlyStopping", "a ModelCheckpoint in the stage's directory"])
def test_fit_refuses_a_callback_that_would_undo_its_epoch_choice(data, tmp_path, callback, message: str) -> None:
    with pytest.raises(InputError, match=message):
        fit(small_net(), data["train"], data["val"], adam(), tmp_path, seed=0, trainer=epochs(1),
            callbacks=[callback(tmp_path)])
    assert not (tmp_path / "last.ckpt").exists()


def test_a_copied_run_resumed_by_a_relative_path_keeps_each_better_epochs_best_ckpt(data, tmp_path,
                                                                                   monkeypatch) -> None:
    """ModelCheckpoint knows best.ckpt by its real, absolute path: a state set from the history (a copied run)
    under another name for the same file would make it remove the best.ckpt it has just written."""
    train, val = data["train"].subset(np.arange(120)), data["val"].subset(np.arange(40))
    slow = adam(lr=3e-5)  # accuracy climbs epoch by epoch
    whole = fit(small_net(seed=3), train, val, slow, tmp_path / "whole", seed=3, trainer=epochs(3))
    assert whole.best_epoch == 3  # the epoch after the kill improves on the best: ModelCheckpoint replaces best.ckpt
    monkeypatch.chdir(tmp_path)
    fit(small_net(seed=3), train, val, slow, Path("killed"), seed=3, trainer=epochs(2))
    shutil.copytree("killed", "resumed")
    resumed = fit(small_net(seed=3), train, val, slow, Path("resumed"), seed=3, trainer=epochs(3))
    assert resumed.history == whole.history
    best = [torch.load(d / "best.ckpt", weights_only=True) for d in (tmp_path / "whole", tmp_path / "resumed")]
    assert all(torch.equal(best[0]["state_dict"][k], best[1]["state_dict"][k]) for k in best[0]["state_dict"])


def test_resume_from_a_sparse_last_checkpoint_equals_the_uninterrupted_run(data, tmp_path) -> None:
    train, val = data["train"].subset(np.arange(120)), data["val"].subset(np.arange(40))
    whole, resumed = small_net(seed=2), small_net(seed=2)
    fit(whole, train, val, adam(checkpoint_every=2), tmp_path / "whole", seed=3, trainer=epochs(5))
    first = fit(small_net(seed=2), train, val, adam(checkpoint_every=2), tmp_path / "resumed", seed=3, trainer=epochs(3))
    assert len(torch.load(first.last_checkpoint, weights_only=True)["graspal"]["history"]) == 3  # the last epoch
    fit(resumed, train, val, adam(checkpoint_every=4), tmp_path / "resumed", seed=3, trainer=epochs(5))  # may change on resume
    assert same_weights(whole, resumed)
    assert artifacts.METRICS.at(tmp_path / "whole").read_text() == artifacts.METRICS.at(tmp_path / "resumed").read_text()
    best = torch.load(tmp_path / "whole" / "best.ckpt", weights_only=True)
    assert "optimizer_states" not in best and best["graspal"]["history"][-1]["epoch"] == fit(
        small_net(seed=2), train, val, adam(checkpoint_every=2), tmp_path / "whole", seed=3, trainer=epochs(5)).best_epoch


def test_class_balance_weighs_both_classes_alike(data, tmp_path) -> None:
    assert balance_weights(torch.tensor([0, 0, 0, 1])).tolist() == pytest.approx([4 / 6, 2.0])
    assert balance_weights(torch.tensor([0, 0])).tolist() == pytest.approx([1.0, 1.0])  # a class absent
    train = data["train"].subset(np.flatnonzero(data["train"].y == 0)[:300])
    minority = data["train"].subset(np.flatnonzero(data["train"].y == 1)[:40])
    imbalanced = Samples(**{k: np.concatenate([getattr(train, k), getattr(minority, k)]) for k in vars(train)})
    predicted = {}
    for balance in (False, True):
        net = small_net(seed=3)
        fit(net, imbalanced, data["val"], adam(class_balance=balance), tmp_path / str(balance), seed=0, trainer=epochs(3))
        predicted[balance] = float(probabilities(net, imbalanced).argmax(1).double().mean())
    assert predicted[True] > predicted[False]


def test_input_check_says_when_scaling_does_not_fit_the_data(data) -> None:
    stats, warnings = input_check(small_net(), data["train"])
    assert warnings == [] and 0.0 < stats["depth_scaled_p1"] < stats["depth_scaled_p99"] <= 1.0
    _, warnings = input_check(small_net(depth_min=0.0, depth_max=3.5,
                                        goal_scale=[0.1, 0.1, 0.01, 0.1, 0.1, 0.1, 1.0]), data["train"])
    assert warnings[0].startswith("inputs: depth reaches the network as [0.") and "depth_max=3.5" in warnings[0]
    assert any(w.startswith("inputs: z_L reaches the network with mean") and "goal_offset/goal_scale" in w
               for w in warnings)


@pytest.mark.parametrize("key, value", [("patience", -1), ("checkpoint_every", 0)])
def test_bad_early_stopping_and_checkpoint_options_name_their_key(key: str, value: int) -> None:
    with pytest.raises(ConfigError, match=f"{key}={value}"):
        to_schema(TrainConfig, {key: value}, "train")


def test_mirror_flips_the_drawn_images_only_and_a_mirrored_run_resumes_exactly(data, tmp_path) -> None:
    z = torch.arange(24, dtype=torch.float32).view(2, 1, 3, 4)
    out = mirrored(z, torch.tensor([True, False]))
    assert torch.equal(out[0], z[0].flip(-1)) and torch.equal(out[1], z[1])
    train, val = data["train"].subset(np.arange(120)), data["val"].subset(np.arange(40))
    whole, resumed, plain = small_net(seed=2), small_net(seed=2), small_net(seed=2)
    fit(whole, train, val, adam(mirror=True), tmp_path / "whole", seed=3, trainer=epochs(3))
    fit(small_net(seed=2), train, val, adam(mirror=True), tmp_path / "resumed", seed=3, trainer=epochs(1))  # "killed"
    fit(resumed, train, val, adam(mirror=True), tmp_path / "resumed", seed=3, trainer=epochs(3))
    fit(plain, train, val, adam(), tmp_path / "plain", seed=3, trainer=epochs(3))
    assert same_weights(whole, resumed) and not same_weights(whole, plain)
    with pytest.raises(ConfigError, match="mirror"):
        TrainConfig(mirror="yes")

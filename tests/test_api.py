"""graspal's Python API on models graspal did not build: the README's example, the equations, the refusals."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import torch
from torch import nn

from graspal import choose, rank, score
from graspal.errors import InputError
from graspal.motivators.entropy import InputNoise, MaxEntropy, MCDropout
from graspal.motivators.expected_error import ExpectedError, Hybrid

README = Path(__file__).resolve().parents[1] / "README.md"
SECTION = "## A motivator on your own model (Python API)"


def readme_code() -> list[str]:
    """The python code blocks of the README's Python API section, in order."""
    text = README.read_text()
    start = text.index(SECTION)
    end = text.index("\n## ", start + len(SECTION))
    return re.findall(r"```python\n(.*?)```", text[start:end], flags=re.S)


class Calls(nn.Module):
    """A 3-class MLP over 1×8×8 images that counts its forwards (and the rows they saw)."""

    def __init__(self, classes: int = 3, dropout: float = 0.0, batch_norm: bool = False) -> None:
        super().__init__()
        torch.manual_seed(0)
        layers: list[nn.Module] = [nn.Flatten(), nn.Linear(64, 12), nn.ReLU()]
        layers += [nn.BatchNorm1d(12)] if batch_norm else []
        layers += [nn.Dropout(dropout)] if dropout else []
        self.net = nn.Sequential(*layers, nn.Linear(12, classes))
        self.rows = 0

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        self.rows += len(x)
        return self.net(x)


class Grasp(nn.Module):
    """f(z, g, s) of graspal's shape, not graspal's network: a conv on depth, goals and angle joined after."""

    def __init__(self) -> None:
        super().__init__()
        torch.manual_seed(1)
        self.conv = nn.Sequential(nn.Conv2d(1, 3, 3), nn.ReLU(), nn.Flatten())
        self.out = nn.Sequential(nn.Linear(3 * 6 * 6 + 8, 10), nn.ReLU(), nn.Dropout(0.3), nn.Linear(10, 2))

    def forward(self, z: torch.Tensor, g: torch.Tensor, s: torch.Tensor) -> torch.Tensor:
        return self.out(torch.cat([self.conv(z[:, None]), g, s], dim=1))


@pytest.fixture
def images() -> torch.Tensor:
    return torch.rand(12, 1, 8, 8, generator=torch.Generator().manual_seed(2))


def test_readme_example_runs_on_a_model_graspal_did_not_build(capsys: pytest.CaptureFixture[str]) -> None:
    blocks = readme_code()
    assert len(blocks) == 2
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, str(README), "exec"), namespace)  # noqa: S102 - the README's own code
    printed = capsys.readouterr().out.split("\n")
    assert [line.split()[0] for line in printed if line] == ["me", "mein", "ee", "hybrid", "random"]
    assert all(0 <= int(line.split()[1]) < 30 for line in printed if line)
    with pytest.raises(InputError, match=r"motivator='ee': expected a motivator for K = 3 classes"):
        choose(namespace["model"], namespace["pool"], "ee")


def test_me_is_the_entropy_of_eq_2_over_k_classes_and_rank_and_choose_follow_it(images: torch.Tensor) -> None:
    model = Calls(classes=5)
    p = torch.softmax(model(images), dim=1)
    entropy = -(p * p.log()).sum(dim=1)
    scores = score(model, images, "me")
    assert torch.allclose(scores, entropy, atol=1e-6)
    assert rank(model, images, "me").tolist() == torch.argsort(entropy, descending=True).tolist()
    assert choose(model, images, "me") == int(entropy.argmax())


@pytest.mark.parametrize("motivator", [MaxEntropy, MCDropout, InputNoise, ExpectedError, Hybrid])
def test_fast_and_reference_scorers_agree_on_a_foreign_model(motivator: type, images: torch.Tensor) -> None:
    """The fast scorers' batching (trunk once, heads repeated) gives the literal equations' scores."""
    goals, angles = torch.rand(12, 7), torch.rand(12)
    options = dict(goals=goals, head_angles=angles, evaluation=[0, 3, 5, 7], seed=4)
    fast = score(Grasp(), images[:, 0], motivator(motivator.Config(implementation="fast")), **options)
    reference = score(Grasp(), images[:, 0], motivator(motivator.Config(implementation="reference")), **options)
    assert torch.allclose(fast, reference, atol=1e-5)


@pytest.mark.parametrize("motivator", ["ee", "hybrid"])
def test_ee_closed_form_on_an_mlp_matches_the_reference_loop(motivator: str, images: torch.Tensor) -> None:
    model = Calls(classes=2, dropout=0.2)
    cls = ExpectedError if motivator == "ee" else Hybrid
    fast = score(model, images, motivator)
    reference = score(model, images, cls(cls.Config(implementation="reference")))
    assert torch.allclose(fast, reference, atol=1e-5)


def test_medo_is_reproducible_by_seed_and_leaves_model_and_global_rng_as_they_were(images: torch.Tensor) -> None:
    model = Calls(dropout=0.5, batch_norm=True)
    model.train()
    before = {k: v.clone() for k, v in model.state_dict().items()}
    torch.manual_seed(9)
    rng = torch.random.get_rng_state()
    first = score(model, images, "medo", seed=3)
    assert torch.equal(torch.random.get_rng_state(), rng)  # masks came from the seed, not the global RNG
    assert torch.equal(first, score(model, images, "medo", seed=3))
    assert not torch.equal(first, score(model, images, "medo", seed=4))
    assert all(m.training for m in model.modules())
    assert all(torch.equal(before[k], v) for k, v in model.state_dict().items())  # batch norm's stats too
    me = score(model, images, "me")
    assert not torch.allclose(first, me)  # masks were active: MEDO is not ME


def test_random_draws_one_row_by_seed_without_consulting_the_scores(images: torch.Tensor) -> None:
    picks = {choose(Calls(), images, "random", seed=seed) for seed in range(8)}
    assert len(picks) > 1
    order = rank(Calls(), images, "random", seed=0)
    assert order[0] == choose(Calls(), images, "random", seed=0)
    assert order[1:].tolist() == [i for i in range(12) if i != order[0]]


def test_two_class_motivators_refuse_three_classes_after_one_probe_row(images: torch.Tensor) -> None:
    for name in ("ee", "hybrid"):
        model = Calls(classes=3)
        with pytest.raises(InputError, match=rf"motivator='{name}': expected a motivator for K = 3 classes"):
            score(model, images, name)
        assert model.rows == 1  # one candidate's forward told K; nothing was scored


@pytest.mark.parametrize("call, message", [
    (lambda m, x: score(m, x, "medo"), r"model='Calls': expected a model with a dropout layer .*MEDO"),
    (lambda m, x: score(m, x, "mein"), r"goals=None: expected \(12, 7\): MEIN"),
    (lambda m, x: score(m, x, "mein", goals=torch.rand(12, 3)), r"goals=\(12, 3\): expected \(12, 7\)"),
    (lambda m, x: score(m, x, "nope"), r"motivator='nope': expected one of albl, ee, hybrid, me, medo, mein, random"),
    (lambda m, x: score(m, x, goals=torch.rand(11, 7)), r"goals=\(11, 7\): expected \(12, width\)"),
    (lambda m, x: score(m, x, head_angles=torch.rand(12)), r"goals=None: expected goals with head_angles"),
    (lambda m, x: score(m, x, "ee", evaluation=[0, 12]), r"evaluation=\[0, 12\]: expected rows of inputs"),
    (lambda m, x: score(m, x[:0]), r"inputs=\(0, 1, 8, 8\): expected"),
    (lambda m, x: score(m, x, batch_size=0), r"batch_size=0: expected a positive number"),
])
def test_bad_input_is_refused_in_one_line_before_the_model_runs(call, message: str, images: torch.Tensor) -> None:
    model = Calls()
    with pytest.raises(InputError, match=message) as err:
        call(model, images)
    assert "\n" not in str(err.value) and model.rows == 0


def test_a_model_that_gives_no_logits_is_named() -> None:
    model = nn.Sequential(nn.Flatten(), nn.Linear(4, 1), nn.Flatten(0))
    with pytest.raises(InputError, match=r"model=\(1,\): expected logits \(n, K\) over K ≥ 2 classes"):
        score(model, torch.rand(5, 2, 2))

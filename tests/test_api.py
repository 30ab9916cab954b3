"""graspal's Python API on models graspal did not build: the README's example, the equations, the refusals."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import torch
from torch import nn
from torch.utils.data import Dataset, TensorDataset

from graspal import choose, rank, score
from graspal.core.errors import InputError
from graspal.motivators.entropy import InputNoise, MaxEntropy, MCDropout
from graspal.motivators.expected_error import ExpectedError, Hybrid

README = Path(__file__).resolve().parents[1] / "README.md"
SECTION = "## A motivator on your own model (Python API)"


def section() -> str:
    """The README's Python API section."""
    text = README.read_text()
    start = text.index(SECTION)
    return text[start:text.index("\n## ", start + len(SECTION))]


def readme_code() -> list[str]:
    """The python code blocks of the README's Python API section, in order."""
    return re.findall(r"```python\n(.*?)```", section(), flags=re.S)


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
    assert len(blocks) == 3
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, str(README), "exec"), namespace)  # noqa: S102 - the README's own code
    printed = capsys.readouterr().out.split("\n")
    assert [line.split()[0] for line in printed if line] == ["me", "mein", "ee", "hybrid", "random"]
    assert all(0 <= int(line.split()[1]) < 30 for line in printed if line)
    with pytest.raises(InputError, match=r"motivator='ee': expected a motivator for K = 3 classes") as err:
        choose(namespace["model"], namespace["pool"], "ee")
    quoted = re.search(r"`(motivator='ee': .*?)`", " ".join(section().split()), flags=re.S)
    assert quoted is not None and quoted.group(1) == str(err.value)  # the README quotes the message as it is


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


def test_random_ranks_a_uniform_permutation_and_choose_is_its_first_row(images: torch.Tensor) -> None:
    """Random (eq. 8) draws x*; the rest of its ranking is a uniform order too, so order[:k] is an unbiased batch."""
    order = rank(Calls(), images, "random", seed=0)
    assert sorted(order.tolist()) == list(range(12)) and order[0] == choose(Calls(), images, "random", seed=0)
    assert order[1:].tolist() != sorted(order[1:].tolist())
    draws = 3000
    places = np.zeros((4, 4))  # places[row, position]: how often the row was ranked there
    for seed in range(draws):
        places[rank(np.full((4, 2), 0.5), "random", seed=seed), np.arange(4)] += 1
    assert np.abs(places / draws - 0.25).max() < 0.04  # uniform within ~5 standard errors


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
    (lambda m, x: score(m, x, "nope"), r"motivator='nope': expected one of albl, bald, ee, hybrid, least_confidence, "
                                       r"margin, me, medo, mein, random, variance_ratio, variation_ratio"),
    (lambda m, x: score(m, x, None), r"motivator=None: expected one of albl, bald, .* or a Motivator instance"),
    (lambda m, x: score(m, x, "albl"), r"motivator='albl': expected a motivator that needs no labels.*ActiveLoop"),
    (lambda m, x: score(m, x, "bald"), r"model='Calls': expected a model with a dropout layer .*bald compares 30"),
    (lambda m, x: score(m, x[:, 0, 0]), r"inputs=\(12, 8\)"),  # one row of 8: the model fails on it (below)
    (lambda m, x: score(m, x.flatten()[:12]), r"inputs=\(12,\): expected \(n, …\): one row per candidate"),
    (lambda m, x: score(m, x, seed=3.0), r"seed=3.0: expected an integer seed"),
    (lambda m, x: score(m, x, seed=True), r"seed=True: expected an integer seed"),
    (lambda m, x: choose(m, x, k=13), r"k=13: expected a batch size k in 1..12"),
    (lambda m, x: choose(m, x, k=0), r"k=0: expected a batch size k in 1..12"),
    (lambda m, x: score(m, x.half().numpy()), None),  # float16 inputs are numbers: taken as float32 (no error)
    (lambda m, x: score(m, torch.where(torch.arange(12)[:, None, None, None] == 3, torch.nan, x)),
     r"inputs\[3\]=nan: expected finite numbers in every row \(1 row\(s\) are not"),
    (lambda m, x: score(m, torch.where(torch.arange(12)[:, None, None, None] >= 10, torch.inf, x)),
     r"inputs\[10\]=inf: expected finite numbers in every row \(2 row"),
    (lambda m, x: score(m, x, goals=torch.rand(12, 7).masked_fill(torch.arange(12)[:, None] == 1, torch.nan)),
     r"goals\[1\]=nan: expected finite"),
    (lambda m, x: score(m, x, goals=torch.rand(12, 7), head_angles=torch.full((12,), -torch.inf)),
     r"head_angles\[0\]=-inf: expected finite"),
    (lambda m, x: score(m, TensorDataset(x, torch.zeros(12)), "medo"),
     r"model='Calls': expected a model with a dropout"),
    (lambda m, x: score(m, FakeData(), "me"), r"inputs='FakeData': expected a tensor or an array \(n, …\), or a "
                                           r"TensorDataset"),
    (lambda m, x: score(m, x, batch_size=2.5), r"batch_size=2.5: expected a positive number"),
    (lambda m, x: score(m, x, goals=torch.rand(11, 7)), r"goals=\(11, 7\): expected \(12, width\)"),
    (lambda m, x: score(m, x, head_angles=torch.rand(12)), r"goals=None: expected goals with head_angles"),
    (lambda m, x: score(m, x, "ee", evaluation=[0, 12]), r"evaluation=\[0, 12\]: expected rows of inputs"),
    (lambda m, x: score(m, x[:0]), r"inputs=\(0, 1, 8, 8\): expected"),
    (lambda m, x: score(m, x, batch_size=0), r"batch_size=0: expected a positive number"),
])
def test_bad_input_is_refused_in_one_line_before_the_model_runs(call, message: str | None,
                                                                images: torch.Tensor) -> None:
    model = Calls()
    if message is None:
        call(model, images)
        return
    with pytest.raises(InputError, match=message) as err:
        call(model, images)
    assert "\n" not in str(err.value) and model.rows <= ("inputs=(12, 8)" in str(err.value))


class Dict(nn.Module):
    """A model returning a dict of logits, as some libraries' do."""

    def __init__(self) -> None:
        super().__init__()
        self.net = nn.Sequential(nn.Flatten(), nn.Linear(64, 3))

    def forward(self, x: torch.Tensor) -> dict[str, torch.Tensor]:
        return {"logits": self.net(x)}


class FakeData(Dataset):
    """A Dataset that is not a TensorDataset (a torchvision dataset, say)."""

    def __len__(self) -> int:
        return 12

    def __getitem__(self, i: int) -> torch.Tensor:
        return torch.rand(1, 8, 8)


def broken() -> Calls:
    """A model whose weights went NaN: finite inputs, NaN logits."""
    model = Calls()
    with torch.no_grad():
        model.net[-1].bias[1] = torch.nan
    return model


@pytest.mark.parametrize("model, message", [
    (lambda: Calls().half(), r"model='Calls': expected float32 parameters, not torch.float16.*model.float\(\)"),
    (lambda: Calls().double(), r"model='Calls': expected float32 parameters, not torch.float64"),
    (lambda: Dict(), r"model='Dict': expected a model whose forward returns logits \(n, K\) as one tensor, not a dict"),
    (lambda: nn.Sequential(Calls(), nn.Softmax(dim=1)),
     r"model='Sequential': expected logits, not probabilities: .*a Softmax at the end"),
    (lambda: nn.Sequential(nn.Flatten(), nn.Linear(50, 3)),
     r"inputs=\(12, 1, 8, 8\): expected rows the model takes; model\(inputs\[:1\]\) raised RuntimeError: mat1 and "
     r"mat2 shapes cannot be multiplied \(1x64 and 50x3\)"),
    (lambda: (lambda x: x), r"model='function': expected a torch.nn.Module, or predicted probabilities"),
    (lambda: broken(), r"model='Calls': expected finite logits on finite inputs: 12 score\(s\) are not finite, "
                       r"the first of inputs\[0\]"),
])
def test_a_model_that_cannot_be_scored_is_named_in_one_line(model, message: str, images: torch.Tensor) -> None:
    for call in (score, rank, choose):
        with pytest.raises(InputError, match=message) as err:
            call(model(), images, "me")
        assert "\n" not in str(err.value)


def test_a_log_softmax_model_is_taken_as_logits(images: torch.Tensor) -> None:
    """log P is a logit vector (softmax(log P) = P): LogSoftmax at the end is fine."""
    model = Calls()
    log_softmax = nn.Sequential(model, nn.LogSoftmax(dim=1))
    assert torch.allclose(score(log_softmax, images), score(model, images), atol=1e-6)


def test_numpy_integers_seed_and_batch_as_python_integers_do(images: torch.Tensor) -> None:
    model = Calls(dropout=0.5)
    first = score(model, images, "medo", seed=np.int64(3), batch_size=np.int32(5))
    assert torch.equal(first, score(model, images, "medo", seed=3, batch_size=5))


def test_a_tensor_dataset_is_its_first_tensor_and_torch_comes_back(images: torch.Tensor) -> None:
    model = Calls()
    dataset = TensorDataset(images, torch.arange(12))  # a labelled dataset: its labels are not looked at
    assert torch.equal(score(model, dataset), score(model, images))
    assert isinstance(rank(model, dataset), torch.Tensor)


def test_numpy_in_numpy_out_torch_in_torch_out(images: torch.Tensor) -> None:
    model = Calls()
    x = images.numpy()
    scores, order, batch = score(model, x), rank(model, x), choose(model, x, k=3)
    assert isinstance(scores, np.ndarray) and scores.dtype == np.float32 and scores.shape == (12,)
    assert isinstance(order, np.ndarray) and order.dtype == np.int64 and isinstance(batch, np.ndarray)
    assert isinstance(choose(model, x), int) and choose(model, x) == int(np.argmax(scores))
    assert isinstance(score(model, images), torch.Tensor) and isinstance(choose(model, images, k=3), torch.Tensor)
    assert np.array_equal(batch, order[:3]) and np.allclose(scores, score(model, images).numpy())
    assert isinstance(score(model, x.tolist()), np.ndarray)  # a list is read as numpy reads it


def test_from_a_fresh_interpreter_numpy_goes_in_and_comes_out() -> None:
    """As a user runs it: ``import graspal`` alone loads no torch; the API then takes and gives numpy."""
    code = textwrap.dedent("""
        import sys
        import numpy as np
        import graspal
        assert "torch" not in sys.modules, "import graspal loaded torch"
        from torch import nn
        model = nn.Sequential(nn.Linear(5, 12), nn.ReLU(), nn.Dropout(0.3), nn.Linear(12, 3))
        pool = np.random.default_rng(0).random((40, 5))
        batch = graspal.choose(model, pool, "bald", k=4, seed=np.int64(3))
        probabilities = np.random.default_rng(1).dirichlet(np.ones(3), size=40)
        print(type(batch).__name__, batch.dtype, len(set(batch.tolist())),
              type(graspal.score(probabilities, "margin")).__name__, graspal.rank(probabilities, "margin")[0])
        try:
            graspal.score(model, pool[:, :4])
        except graspal.core.errors.InputError as err:
            print(str(err).split(";")[0])
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert done.returncode == 0, done.stderr
    kind, dtype, distinct, scores, first, refused = done.stdout.split("\n")[0].split() + [done.stdout.split("\n")[1]]
    assert (kind, dtype, distinct, scores) == ("ndarray", "int64", "4", "ndarray") and 0 <= int(first) < 40
    assert refused == "inputs=(40, 4): expected rows the model takes"


def test_a_model_that_gives_no_logits_is_named() -> None:
    model = nn.Sequential(nn.Flatten(), nn.Linear(4, 1), nn.Flatten(0))
    with pytest.raises(InputError, match=r"model=\(1,\): expected logits \(n, K\) over K ≥ 2 classes"):
        score(model, torch.rand(5, 2, 2))

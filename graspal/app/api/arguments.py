"""The arguments of graspal's Python API checked one by one: arrays as float32 tensors, integers, rows of the
pool, predicted probabilities; each refused in one line (graspal.core.errors.InputError) naming the argument.
numpy in, numpy out; torch in, torch out (:func:`is_torch`, :func:`out`)."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
import torch
from torch.utils.data import Dataset, TensorDataset

from graspal.core.errors import ConfigError, require

SUM_TOLERANCE = 1e-3  # how far a row of predicted probabilities may sum from 1 (float16 rounding)


def integer(value: Any, key: str, low: int, expected: str) -> int:
    """``value`` as an int ≥ ``low`` (Python's or numpy's integers, never bool), else refused."""
    ok = isinstance(value, numbers.Integral) and not isinstance(value, bool) and low <= int(value) < 2**63
    require(ok, key, value, expected)
    return int(value)


def is_torch(value: Any) -> bool:
    """Whether results go back as torch tensors: torch in, torch out; anything else gets numpy."""
    return isinstance(value, (torch.Tensor, TensorDataset))


def as_tensor(value: Any, key: str) -> torch.Tensor:
    """``value`` as float32: a tensor, a TensorDataset's first tensor, or anything numpy reads (lists, JAX…)."""
    if isinstance(value, TensorDataset):
        value = value.tensors[0]
    require(not isinstance(value, Dataset), key, type(value).__name__,
            "a tensor or an array (n, …), or a TensorDataset (stack a Dataset's inputs first)")
    if not isinstance(value, torch.Tensor):
        try:
            value = torch.from_numpy(np.asarray(value))
        except (TypeError, ValueError, RuntimeError) as err:
            raise ConfigError(f"{key}={type(value).__name__}: expected an array of numbers "
                              f"({first_line(err)})") from None
    require(not value.dtype.is_complex, key, str(value.dtype), "real numbers")
    return value.detach().to(torch.float32)


def first_line(err: BaseException) -> str:
    """The first line of an error's message (its type's name where it has none)."""
    return (str(err).strip().splitlines() or [type(err).__name__])[0]


def require_finite(t: torch.Tensor, key: str) -> None:
    """Refuse a non-finite (NaN, ±inf) row of ``t``, naming the first of them."""
    bad = ~torch.isfinite(t.reshape(len(t), -1))
    rows = bad.any(dim=1).nonzero().flatten().tolist()
    if rows:
        value = float(t.reshape(len(t), -1)[rows[0]][bad[rows[0]]][0])
        require(False, f"{key}[{rows[0]}]", value, f"finite numbers in every row ({len(rows)} row(s) are not; "
                "replace missing values first, e.g. with torch.nan_to_num)")


def rows_of(value: Any, n: int, key: str) -> torch.Tensor:
    """Per-candidate values (n, width): (n,) becomes (n, 1); finite."""
    t = as_tensor(value, key)
    t = t.reshape(-1, 1) if t.ndim == 1 else t
    require(t.ndim == 2 and len(t) == n, key, tuple(t.shape), f"({n}, width): one row per candidate")
    require_finite(t, key)
    return t


def flat(value: Any) -> np.ndarray:
    """A sequence, array or tensor (an int too) as a 1-D numpy array."""
    return np.asarray(value.cpu() if isinstance(value, torch.Tensor) else value).reshape(-1)


def indices(value: Any, n: int, key: str) -> torch.Tensor:
    """Rows of a pool of n (a sequence, array or tensor of integers), as a long tensor."""
    array = flat(value)
    ok = array.size == 0 or (np.issubdtype(array.dtype, np.integer) and bool(((array >= 0) & (array < n)).all()))
    require(ok, key, array.tolist(), f"rows of inputs (integers 0 to {n - 1})")
    return torch.as_tensor(array.astype(np.int64))


def pool(inputs: Any, goals: Any, head_angles: Any,
         evaluation: Any) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """Checked (x, g, s, U_e's rows); absent goals and head angles are (n, 0)."""
    x = as_tensor(inputs, "inputs")
    require(x.ndim >= 2 and len(x) > 0, "inputs", tuple(x.shape),
            "(n, …): one row per candidate, n ≥ 1, each of at least one number (one candidate: inputs[None])")
    require_finite(x, "inputs")
    n = len(x)
    require(head_angles is None or goals is not None, "goals", None, "goals with head_angles: the model is called "
            "as model(x, goals, head_angles)")
    g = rows_of(goals, n, "goals") if goals is not None else torch.zeros(n, 0)
    s = rows_of(head_angles, n, "head_angles") if head_angles is not None else torch.zeros(n, 0)
    rows = torch.arange(n) if evaluation is None else indices(evaluation, n, "evaluation")
    require(len(rows) > 0, "evaluation", [], f"rows of inputs (0 to {n - 1}) forming U_e")
    return x, g, s, rows


def probabilities_of(predictions: Any) -> torch.Tensor:
    """Checked predictions (n, K[, T]) as P (n, K, T): finite, ≥ 0, each pass's row summing to 1."""
    p = as_tensor(predictions, "predictions")
    require(p.ndim in (2, 3) and p.numel() > 0 and p.shape[1] >= 2, "predictions", tuple(p.shape),
            "probabilities (n, K) or (n, K, T): n ≥ 1 candidates, K ≥ 2 classes on axis 1, T ≥ 1 passes")
    p = p[..., None] if p.ndim == 2 else p
    require_finite(p, "predictions")
    sums = p.sum(dim=1)
    bad = ((p < 0).any(dim=1) | ((sums - 1).abs() > SUM_TOLERANCE)).nonzero().tolist()  # (row, pass) pairs
    row, t = bad[0] if bad else (0, 0)
    require(not bad, f"predictions[{row}]", round(float(sums[row, t]), 6), "probabilities over the K classes of "
            "axis 1, each ≥ 0 and summing to 1 (logits? apply softmax first)")
    return p


def batch(k: Any, n: int, what: str) -> int:
    """A batch size k ∈ 1..n of ``what`` (None: 1), else refused."""
    size = integer(1 if k is None else k, "k", 1, f"a batch size k in 1..{n} ({what})")
    require(size <= n, "k", size, f"a batch size k in 1..{n} ({what})")
    return size


def seeded(seed: Any) -> torch.Generator:
    """The generator a call's ``seed`` starts: dropout masks, noise, Random's draw and the order of ties."""
    return torch.Generator().manual_seed(integer(seed, "seed", 0, "an integer seed in 0..2**63 - 1"))


def out(t: torch.Tensor, numpy: bool) -> Any:
    """A result as the caller gave its input: a numpy array, or the tensor itself."""
    return t.detach().cpu().numpy() if numpy else t

"""Whether a rebuilt label stage holds the same dataset as a recorded one, on this CPU or another.

The label stage is bitwise deterministic on one kind of CPU (graspal.core.artifacts.samples_digest), but not
across kinds: numpy's and pybullet's float kernels round differently with other SIMD instructions (AVX-512
against AVX2), so the depth images can differ in their last bits. An identity records, beside the exact
digest, a digest of every array that is not float (labels γ, trial ids, targets: exact everywhere) and each
float array's moments; a rebuild with the same labels and moments within float rounding is the same dataset.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path
from typing import Any

import numpy as np

from graspal.core.artifacts import hash_array, sample_arrays, samples_digest

RTOL = 1e-5  # moments closer than this (relative) differ by rounding only


def identity(label_dir: Path) -> dict[str, Any]:
    """The label stage's exact digest, its labels' digest and each float array's moments
    (``split.array`` -> [NaN count, mean, standard deviation] over the finite values)."""
    labels, moments = hashlib.sha256(), {}
    for name, array in sample_arrays(label_dir):
        if array.dtype.kind == "f":
            finite = array[np.isfinite(array)].astype(np.float64)
            moments[name] = [int(np.isnan(array).sum()), float(finite.mean()) if finite.size else 0.0,
                             float(finite.std()) if finite.size else 0.0]
        else:
            hash_array(labels, name, array)
    return {"digest": samples_digest(label_dir), "labels_digest": labels.hexdigest(), "moments": moments}


def difference(recorded: dict[str, Any], built: dict[str, Any]) -> str | None:
    """Why ``built`` is another dataset than ``recorded`` (None: the same, bitwise or up to float rounding)."""
    if recorded.get("digest") == built["digest"]:
        return None
    if "labels_digest" not in recorded or "moments" not in recorded:
        return "the recorded dataset has no labels digest or moments to compare beyond its exact digest"
    if recorded["labels_digest"] != built["labels_digest"]:
        return "its labels, trials or targets differ"
    if set(recorded["moments"]) != set(built["moments"]):
        return f"it holds arrays {sorted(built['moments'])}, the recorded one {sorted(recorded['moments'])}"
    for key, (nans, mean, std) in sorted(recorded["moments"].items()):
        got = built["moments"][key]
        if got[0] != nans or not all(math.isclose(a, b, rel_tol=RTOL, abs_tol=1e-9) for a, b in
                                     ((got[1], mean), (got[2], std))):
            return f"{key}'s moments [NaN count, mean, sd] are {got}, the recorded {[nans, mean, std]}"
    return None

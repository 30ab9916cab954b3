"""A rebuilt label stage is the recorded dataset bitwise, or up to float rounding (another CPU), or another."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspal.core import artifacts
from graspal.core.dataset_identity import difference, identity
from graspal.core.samples import Samples


def label_dir(root: Path, name: str, depth_scale: float = 1.0, labels: tuple[int, int] = (0, 1)) -> Path:
    rng = np.random.default_rng(0)
    depth = (rng.uniform(0.5, 2.0, (2, 3, 4)) * depth_scale).astype(np.float32)
    depth[0, 0, 0] = np.nan  # a missing pixel
    samples = Samples(depth, rng.normal(size=(2, 7)).astype(np.float32), np.zeros((2, 1), np.float32),
                      np.array(labels), np.array([0, 1]), np.array(["a", "b"]), np.zeros(2, np.float32))
    (root / name).mkdir()
    for split in ("train", "test"):
        artifacts.write_samples(root / name, split, samples)
    return root / name


def test_the_same_bits_are_the_same_dataset(tmp_path: Path) -> None:
    assert difference(identity(label_dir(tmp_path, "a")), identity(label_dir(tmp_path, "b"))) is None


def test_depths_that_differ_in_their_last_bits_are_the_same_dataset(tmp_path: Path) -> None:
    recorded, built = identity(label_dir(tmp_path, "a")), identity(label_dir(tmp_path, "b", 1 + 1e-7))
    assert recorded["digest"] != built["digest"] and recorded["labels_digest"] == built["labels_digest"]
    assert difference(recorded, built) is None


def test_other_depths_or_labels_are_another_dataset(tmp_path: Path) -> None:
    recorded = identity(label_dir(tmp_path, "a"))
    assert ".z's moments" in difference(recorded, identity(label_dir(tmp_path, "b", 1.01)))
    assert "labels" in difference(recorded, identity(label_dir(tmp_path, "c", labels=(1, 1))))


def test_a_record_with_the_exact_digest_alone_compares_bitwise_only(tmp_path: Path) -> None:
    recorded, built = identity(label_dir(tmp_path, "a")), identity(label_dir(tmp_path, "b", 1 + 1e-7))
    assert difference({"digest": recorded["digest"]}, recorded) is None
    assert "no labels digest" in difference({"digest": recorded["digest"]}, built)

"""graspal.core.artifacts: the one place a run's hand-over files are named, written and read back with checks."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

from graspal.core import artifacts
from graspal.core.artifacts import ArtifactError, CurveRow, ObjectRow
from graspal.core.samples import Samples

NAMES = {a.name for a in artifacts.ALL}
OWN = {("graspal/app/report/train_sections.py", "novel_objects.csv")}  # the report's own table of that name, in report/


def string_constants(path: Path) -> list[tuple[int, str]]:
    """Every string literal of a module but its docstrings, with its line."""
    tree = ast.parse(path.read_text())
    docstrings = {id(node.body[0].value) for node in ast.walk(tree)
                  if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
                  and node.body and isinstance(node.body[0], ast.Expr) and isinstance(node.body[0].value, ast.Constant)}
    return [(node.lineno, node.value) for node in ast.walk(tree)
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docstrings]


def test_no_module_but_artifacts_names_a_hand_over_file() -> None:
    """The stages, the report and the libraries reach every hand-over file through graspal.core.artifacts."""
    offenders = [f"{path.relative_to(REPO)}:{line}: {text!r}"
                 for path in sorted((REPO / "graspal").rglob("*.py")) if path.name != "artifacts.py"
                 for line, text in string_constants(path) if any(name in text for name in NAMES)
                 and (str(path.relative_to(REPO)), text) not in OWN]
    assert offenders == []


def test_no_stage_imports_another_stage() -> None:
    for path in sorted((REPO / "graspal" / "app" / "stages").glob("*.py")):
        imported = {alias.name if isinstance(node, ast.Import) else node.module
                    for node in ast.walk(ast.parse(path.read_text())) if isinstance(node, (ast.Import, ast.ImportFrom))
                    for alias in getattr(node, "names", [])}
        assert not {m for m in imported if m and m.startswith("graspal.app.stages")}, path.name


def test_written_files_read_back(tmp_path: Path) -> None:
    rows = [CurveRow(0, 10, 0.5, 0.0, 0.0, 0.25, None, None), CurveRow(1, 11, 0.625, 0.1, 2.0, 0.05, 7, 1)]
    artifacts.write_curve(tmp_path, rows)
    assert artifacts.read_curve(tmp_path) == rows
    table = [ObjectRow("mug", 2, 3, 1, 1, "graspable"), ObjectRow(artifacts.TOTAL, 2, 3, 1, 1)]
    artifacts.write_object_table(tmp_path, table)
    assert artifacts.read_object_table(tmp_path) == tuple(table[:1])
    (tmp_path / "shard-0.mcap").write_bytes(b"")  # a listing names each shard's size and hash
    artifacts.write_sources(tmp_path, [tmp_path / "shard-0.mcap"])
    assert artifacts.read_sources(tmp_path) == [tmp_path / "shard-0.mcap"]
    assert artifacts.read_objects(tmp_path) is None  # optional: a backend that states no expectations
    samples = Samples(np.zeros((2, 3, 4), np.float32), np.zeros((2, 7), np.float32), np.zeros((2, 1), np.float32),
                      np.array([0, 1]), np.array([0, 1]), np.array(["a", "b"]), np.zeros(2, np.float32))
    artifacts.write_samples(tmp_path, "test", samples)
    assert artifacts.read_samples(tmp_path, "test").target.tolist() == ["a", "b"]


def test_the_samples_digest_names_the_arrays_not_the_files(tmp_path: Path) -> None:
    def written(where: str, depth: float) -> Path:
        samples = Samples(np.full((2, 3, 4), depth, np.float32), np.zeros((2, 7), np.float32),
                          np.zeros((2, 1), np.float32), np.array([0, 1]), np.array([0, 1]), np.array(["a", "b"]),
                          np.zeros(2, np.float32))
        (tmp_path / where).mkdir()
        for split in ("train", "test"):
            artifacts.write_samples(tmp_path / where, split, samples)
        return tmp_path / where

    first, again, other = written("a", 1.0), written("b", 1.0), written("c", 1.5)
    assert artifacts.samples_digest(first) == artifacts.samples_digest(again) != artifacts.samples_digest(other)
    (first / "test.npz").unlink()
    assert artifacts.samples_digest(first) != artifacts.samples_digest(again)  # a split gone changes it too


@pytest.mark.parametrize("name, text, message", [
    ("curve.csv", "query,labelled\n0,10\n", "curve.csv: missing column(s) accuracy"),
    ("curve.csv", ",".join(artifacts.CURVE_COLUMNS) + "\n1,10,0.5,0,0,0,,\n", "row 1, query='1': expected 0"),
    ("curve.csv", ",".join(artifacts.CURVE_COLUMNS) + "\n0,10,1.5,0,0,0,,\n", "accuracy='1.5': expected an accuracy"),
    ("summary.json", "[1, 2]", "summary.json: a JSON list; expected the query stage's summary"),
    ("summary.json", '{"motivator": "ee"}', "expected a motivator's name, an integer seed"),
    ("sources.json", "{not json", "sources.json: not JSON"),
    ("test.npz", "PK not a zip", "test.npz: "),
])
def test_a_damaged_or_foreign_file_is_one_line_naming_it(tmp_path: Path, name: str, text: str, message: str) -> None:
    (tmp_path / name).write_text(text)
    read = {"curve.csv": artifacts.read_curve, "summary.json": artifacts.read_query_summary,
            "sources.json": artifacts.read_sources, "test.npz": lambda d: artifacts.read_samples(d, "test")}[name]
    with pytest.raises(ArtifactError, match=message.replace("(", r"\(").replace(")", r"\)")) as err:
        read(tmp_path)
    assert str(tmp_path / name) in str(err.value) and "\n" not in str(err.value)


def test_a_missing_file_says_what_was_expected(tmp_path: Path) -> None:
    with pytest.raises(ArtifactError, match=r"sources.json: missing; expected the collect stage's list of MCAP"):
        artifacts.read_sources(tmp_path)
    with pytest.raises(ArtifactError, match=r"train.npz: missing; expected the label stage's samples of the training objects"):
        artifacts.read_samples(tmp_path, "train")

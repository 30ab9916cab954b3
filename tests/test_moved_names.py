"""A module's old name keeps working after it moved into a floor's folder: the same module object, with a
DeprecationWarning naming the new one (graspal.MOVED, the one table of moves)."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import pytest

import graspal


@pytest.mark.parametrize("old", sorted(graspal.MOVED))
def test_every_move_names_a_module_that_exists(old: str) -> None:
    new = graspal.MOVED[old]
    assert importlib.util.find_spec(new) is not None, f"{old} moved to {new}, which does not exist"


def test_an_old_import_gives_the_new_module_and_a_warning_naming_it() -> None:
    script = """
import warnings
warnings.simplefilter("error", DeprecationWarning)
try:
    from graspal.options import option
except DeprecationWarning as warning:
    print(warning)
warnings.simplefilter("ignore", DeprecationWarning)
from graspal import robot_model
import graspal.core.options
from graspal.options import option
import graspal.robot.model
import graspal.stages.collect, graspal.app.stages.collect
print(option is graspal.core.options.option, graspal.stages.collect is graspal.app.stages.collect,
      robot_model is graspal.robot.model, graspal.stages.collect.__name__)
"""
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout.splitlines()
    assert out == ["graspal.options is now graspal.core.options; the old name goes in a later release",
                   "True True True graspal.app.stages.collect"]


def test_a_name_that_never_existed_is_still_an_import_error() -> None:
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("graspal.no_such_module")
    assert graspal.moved("graspal.core.options") is None

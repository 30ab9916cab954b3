"""The query stage's library: 000 §IV-D's pool-based active learning, resumable query by query."""

from graspal.query.config import QueryConfig
from graspal.query.curve import COLUMNS, CurveRow, read_curve, write_curve
from graspal.query.initial import initial_labelled
from graspal.query.loop import Accuracy, choose, episode_streams, run_episode
from graspal.query.update import TorchUpdate, Update

__all__ = [
    "COLUMNS", "Accuracy", "CurveRow", "QueryConfig", "TorchUpdate", "Update", "choose",
    "episode_streams", "initial_labelled", "read_curve", "run_episode", "write_curve",
]

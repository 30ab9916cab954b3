"""The query stage's library: 000 §IV-D's pool-based active learning, resumable query by query."""

from graspal.query.config import QueryConfig
from graspal.query.loop import Accuracy, choose, episode_streams, run_episode
from graspal.query.update import TorchUpdate, Update

__all__ = [
    "Accuracy", "QueryConfig", "TorchUpdate", "Update", "choose", "episode_streams", "initial_labelled",
    "run_episode",
]

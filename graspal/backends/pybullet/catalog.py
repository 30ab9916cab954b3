"""Every object by name, and the target set of each split (SceneConfig's defaults).

=========  ==================================================  =====================================
split      targets                                             for
=========  ==================================================  =====================================
``train``  TRAINING, DISTRACTORS, FAMILY_TRAIN                 training
``val``    VALIDATION (meshes no training object shares)       every choice of recipe, size, option
``test``   TEST (meshes no training object shares)             the figures a report states (sealed)
``near``   NEAR (rescaled training meshes: near twins)         reported beside ``test``
=========  ==================================================  =====================================
"""

from __future__ import annotations

from graspal.backends.pybullet.families import FAMILY_TRAIN, TEST, VALIDATION
from graspal.backends.pybullet.objects import DISTRACTORS, NEAR, TRAINING, ObjectSpec

TARGETS: dict[str, tuple[ObjectSpec, ...]] = {
    "train": TRAINING + DISTRACTORS + FAMILY_TRAIN,
    "val": VALIDATION,
    "test": TEST,
    "near": NEAR,
}
CATALOG = {spec.name: spec for spec in TRAINING + DISTRACTORS + FAMILY_TRAIN + VALIDATION + TEST + NEAR}

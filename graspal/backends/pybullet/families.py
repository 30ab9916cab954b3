"""Object families from pybullet_data's ``random_urdfs/000–999``: procedurally made shapes, each a mesh no
other family, training object or distractor shares (objects.py's sets are built from other meshes, bar
``random_urdfs/004`` and ``008``, which no family here uses).

Three disjoint families, fixed here before any network was trained on them (drawn once, 2026-12-21, from
``numpy.random.default_rng(20261221)``: a permutation of the 1000 ids less 004 and 008; the first 60
train, the next 20 validate, the next 20 test; each mesh scaled uniformly so its longest extent is
U(0.05, 0.16) m for every fourth of a family (small things, each failing for a cause) and U(0.3, 0.5) m
for the rest (000's goals straddle and reach a large object often enough to balance the labels), its
mass 30 kg/m³ of its box, clipped to [0.05, 1.2] kg):

- FAMILY_TRAIN: training targets beside objects.py's TRAINING and DISTRACTORS;
- VALIDATION: novel objects for every choice of recipe, size, threshold or option (split ``val``);
- TEST: novel objects, sealed: read only for the figures a report states (split ``test``).

The designer's expectation (``cause``) follows from the upright box alone: lower than LOW_EDGE is
"too low", narrower than NARROW across is "too narrow", both is "too small"; physics decides each label.
"""

from __future__ import annotations

from graspal.backends.pybullet.objects import ObjectSpec

LOW_EDGE = 0.09  # m: the paddles' lower edge at Wong et al. 2016's grasp height (0.15 m less half a paddle)
NARROW = 0.08  # m: across, narrower than the hands' closest approach (COMPRESS's min_separation)


def _blob(mesh_id: int, size: tuple[float, float, float], mass: float, cause: str, prefix: str) -> ObjectSpec:
    return ObjectSpec(f"{prefix}_{mesh_id:03d}", f"random_urdfs/{mesh_id:03d}/{mesh_id:03d}.obj", size, mass,
                      not cause, color=(0.45, 0.5, 0.6), cause=cause)


FAMILY_TRAIN = (
    _blob(649, (0.017, 0.051, 0.016), 0.05, "too small", "blob"),
    _blob(100, (0.324, 0.32, 0.32), 1.0, "", "blob"),
    _blob(816, (0.439, 0.436, 0.439), 1.2, "", "blob"),
    _blob(858, (0.32, 0.316, 0.32), 0.97, "", "blob"),
    _blob(494, (0.019, 0.071, 0.054), 0.05, "too small", "blob"),
    _blob(341, (0.369, 0.375, 0.373), 1.2, "", "blob"),
    _blob(686, (0.115, 0.434, 0.332), 0.5, "", "blob"),
    _blob(758, (0.12, 0.355, 0.361), 0.46, "", "blob"),
    _blob(262, (0.096, 0.096, 0.097), 0.05, "", "blob"),
    _blob(425, (0.106, 0.42, 0.308), 0.41, "", "blob"),
    _blob(320, (0.357, 0.47, 0.118), 0.59, "", "blob"),
    _blob(553, (0.289, 0.39, 0.292), 0.99, "", "blob"),
    _blob(150, (0.13, 0.13, 0.133), 0.07, "", "blob"),
    _blob(215, (0.132, 0.496, 0.495), 0.97, "", "blob"),
    _blob(767, (0.467, 0.356, 0.356), 1.2, "", "blob"),
    _blob(792, (0.368, 0.366, 0.361), 1.2, "", "blob"),
    _blob(236, (0.098, 0.129, 0.129), 0.05, "", "blob"),
    _blob(60, (0.062, 0.307, 0.187), 0.11, "too narrow", "blob"),
    _blob(941, (0.323, 0.325, 0.325), 1.02, "", "blob"),
    _blob(781, (0.275, 0.303, 0.081), 0.2, "too low", "blob"),
    _blob(918, (0.151, 0.15, 0.15), 0.1, "", "blob"),
    _blob(349, (0.357, 0.355, 0.128), 0.49, "", "blob"),
    _blob(534, (0.286, 0.382, 0.289), 0.95, "", "blob"),
    _blob(495, (0.328, 0.328, 0.326), 1.05, "", "blob"),
    _blob(936, (0.022, 0.063, 0.086), 0.05, "too small", "blob"),
    _blob(69, (0.303, 0.41, 0.105), 0.39, "", "blob"),
    _blob(120, (0.312, 0.41, 0.308), 1.18, "", "blob"),
    _blob(964, (0.472, 0.477, 0.469), 1.2, "", "blob"),
    _blob(108, (0.138, 0.139, 0.103), 0.06, "", "blob"),
    _blob(855, (0.413, 0.417, 0.113), 0.59, "", "blob"),
    _blob(529, (0.44, 0.44, 0.437), 1.2, "", "blob"),
    _blob(939, (0.107, 0.417, 0.113), 0.15, "", "blob"),
    _blob(779, (0.049, 0.067, 0.051), 0.05, "too small", "blob"),
    _blob(181, (0.397, 0.397, 0.394), 1.2, "", "blob"),
    _blob(421, (0.315, 0.313, 0.407), 1.2, "", "blob"),
    _blob(444, (0.212, 0.413, 0.311), 0.81, "", "blob"),
    _blob(938, (0.081, 0.106, 0.029), 0.05, "too low", "blob"),
    _blob(834, (0.1, 0.393, 0.296), 0.35, "", "blob"),
    _blob(921, (0.333, 0.447, 0.119), 0.53, "", "blob"),
    _blob(466, (0.139, 0.388, 0.391), 0.63, "", "blob"),
    _blob(904, (0.107, 0.141, 0.108), 0.05, "", "blob"),
    _blob(348, (0.344, 0.346, 0.342), 1.2, "", "blob"),
    _blob(931, (0.397, 0.399, 0.11), 0.52, "", "blob"),
    _blob(107, (0.29, 0.388, 0.292), 0.98, "", "blob"),
    _blob(836, (0.092, 0.122, 0.12), 0.05, "", "blob"),
    _blob(191, (0.353, 0.356, 0.096), 0.36, "", "blob"),
    _blob(486, (0.302, 0.301, 0.298), 0.81, "", "blob"),
    _blob(312, (0.439, 0.437, 0.328), 1.2, "", "blob"),
    _blob(687, (0.078, 0.104, 0.028), 0.05, "too small", "blob"),
    _blob(862, (0.319, 0.425, 0.115), 0.47, "", "blob"),
    _blob(226, (0.056, 0.305, 0.055), 0.05, "too small", "blob"),
    _blob(522, (0.068, 0.39, 0.196), 0.15, "too narrow", "blob"),
    _blob(551, (0.014, 0.054, 0.04), 0.05, "too small", "blob"),
    _blob(720, (0.319, 0.428, 0.115), 0.47, "", "blob"),
    _blob(719, (0.35, 0.35, 0.11), 0.4, "", "blob"),
    _blob(885, (0.357, 0.359, 0.354), 1.2, "", "blob"),
    _blob(499, (0.088, 0.116, 0.032), 0.05, "too low", "blob"),
    _blob(58, (0.339, 0.444, 0.118), 0.53, "", "blob"),
    _blob(389, (0.37, 0.489, 0.489), 1.2, "", "blob"),
    _blob(576, (0.309, 0.418, 0.108), 0.42, "", "blob"),
)

VALIDATION = (
    _blob(741, (0.063, 0.083, 0.063), 0.05, "too small", "val"),
    _blob(66, (0.35, 0.35, 0.122), 0.45, "", "val"),
    _blob(391, (0.081, 0.319, 0.243), 0.19, "", "val"),
    _blob(772, (0.315, 0.421, 0.107), 0.43, "", "val"),
    _blob(377, (0.014, 0.054, 0.041), 0.05, "too small", "val"),
    _blob(219, (0.092, 0.341, 0.257), 0.24, "", "val"),
    _blob(821, (0.404, 0.402, 0.402), 1.2, "", "val"),
    _blob(580, (0.278, 0.1, 0.459), 0.38, "", "val"),
    _blob(558, (0.104, 0.102, 0.103), 0.05, "", "val"),
    _blob(830, (0.093, 0.35, 0.263), 0.26, "", "val"),
    _blob(305, (0.255, 0.339, 0.258), 0.67, "", "val"),
    _blob(706, (0.119, 0.324, 0.123), 0.14, "", "val"),
    _blob(639, (0.04, 0.157, 0.04), 0.05, "too small", "val"),
    _blob(101, (0.111, 0.432, 0.321), 0.46, "", "val"),
    _blob(968, (0.432, 0.441, 0.441), 1.2, "", "val"),
    _blob(880, (0.128, 0.369, 0.363), 0.51, "", "val"),
    _blob(445, (0.134, 0.134, 0.101), 0.05, "", "val"),
    _blob(521, (0.313, 0.318, 0.112), 0.34, "", "val"),
    _blob(775, (0.397, 0.39, 0.397), 1.2, "", "val"),
    _blob(710, (0.119, 0.354, 0.356), 0.45, "", "val"),
)

TEST = (
    _blob(465, (0.03, 0.091, 0.089), 0.05, "too small", "test"),
    _blob(684, (0.1, 0.399, 0.293), 0.35, "", "test"),
    _blob(696, (0.251, 0.333, 0.25), 0.63, "", "test"),
    _blob(261, (0.135, 0.381, 0.381), 0.59, "", "test"),
    _blob(289, (0.033, 0.124, 0.093), 0.05, "too narrow", "test"),
    _blob(582, (0.092, 0.37, 0.279), 0.28, "", "test"),
    _blob(609, (0.201, 0.329, 0.07), 0.14, "too low", "test"),
    _blob(616, (0.369, 0.371, 0.1), 0.41, "", "test"),
    _blob(542, (0.126, 0.126, 0.125), 0.06, "", "test"),
    _blob(93, (0.123, 0.471, 0.351), 0.61, "", "test"),
    _blob(216, (0.106, 0.312, 0.313), 0.31, "", "test"),
    _blob(314, (0.433, 0.433, 0.426), 1.2, "", "test"),
    _blob(919, (0.089, 0.118, 0.088), 0.05, "too low", "test"),
    _blob(394, (0.44, 0.442, 0.429), 1.2, "", "test"),
    _blob(879, (0.364, 0.483, 0.126), 0.66, "", "test"),
    _blob(588, (0.486, 0.491, 0.494), 1.2, "", "test"),
    _blob(102, (0.129, 0.129, 0.128), 0.06, "", "test"),
    _blob(16, (0.417, 0.41, 0.134), 0.69, "", "test"),
    _blob(412, (0.449, 0.449, 0.161), 0.98, "", "test"),
    _blob(25, (0.096, 0.471, 0.377), 0.51, "", "test"),
)

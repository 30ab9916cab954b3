"""graspal's own plugin options, registered through the entry point ``graspal.configs`` as a third party's are.

Each names its class by dotted path and holds the class's Config, from a module that imports neither torch
nor pybullet, so the command registers them all at start (graspal.app.schema.store_options).
"""

from __future__ import annotations

import dataclasses
from typing import Any

from graspal.backends.dataset import DatasetConfig
from graspal.backends.pybullet.config import PybulletConfig
from graspal.control.compress import Compress
from graspal.control.programs import Grasp
from graspal.control.reach import Reach
from graspal.motivators.config import (ALBLConfig, ImplementedConfig, InputNoiseConfig, LookaheadConfig,
                                       MCDropoutConfig, default_arms)
from graspal.core.options import PluginOption
from graspal.networks.config import ConvNetConfig, ProbeConfig

MOTIVATORS = "graspal.motivators"
CONV_NET = "graspal.networks.conv.ConvNet"

# graspal's conv options carry the goal probes (graspal.networks.probes, docs/results/main_job); the papers'
# presets turn them off, and ConvNet.Config alone is the papers' network.
WITH_PROBES = {"probes": ProbeConfig(enabled=True)}

OPTIONS = [
    PluginOption("backend", "dataset", "graspal.backends.dataset.DatasetBackend", DatasetConfig,
                 "recorded trials (Takahashi et al. 2018's pool-based protocol): the MCAP shards of a directory "
                 "or of a run's collect/"),
    PluginOption("backend", "pybullet", "graspal.backends.pybullet.backend.PybulletBackend", PybulletConfig,
                 "a simulated uBot-6-like robot in pybullet (p.DIRECT, one client per collect worker)"),
    PluginOption("controller", "reach", "graspal.control.reach.Reach", Reach.Config,
                 "REACH: bimanual endpoint position controller (Wong et al. 2016 §II-B), Δu = −k J# φ "
                 "(Takahashi et al. 2018 §III-A; Wong et al. 2016 §II-A without the gain k)"),
    PluginOption("controller", "compress", "graspal.control.compress.Compress", Compress.Config,
                 "COMPRESS: drives the hands together, quadratic error between F_ref and the measured force "
                 "(Takahashi et al. 2018 §IV-C)"),
    PluginOption("controller", "grasp", "graspal.control.programs.Grasp", Grasp.Config,
                 "GRASP = REACH then COMPRESS (Wong et al. 2016 §II-B); the label is COMPRESS's terminal state "
                 "(Takahashi et al. 2018 eq. 1)"),
    PluginOption("network", "conv1", CONV_NET, ConvNetConfig,
                 "Wong et al. 2016 Fig. 9: one conv layer (16 filters 8×8 stride 4), 256 ReLU, softmax over γ; "
                 "goal probes on (network.probes)", {"conv_layers": 1, **WITH_PROBES}),
    PluginOption("network", "conv3", CONV_NET, ConvNetConfig,
                 "Wong et al. 2016 §II-D: 16 8×8/4, 32 4×4/2, 32 4×4/2, 256 ReLU, softmax over γ; goal probes on "
                 "(network.probes)", {"conv_layers": 3, **WITH_PROBES}),
    PluginOption("network", "conv5", CONV_NET, ConvNetConfig,
                 "Wong et al. 2016 Fig. 9: conv3 plus 32 2×2 stride 1 twice, 256 ReLU, softmax over γ; goal probes "
                 "on (network.probes)", {"conv_layers": 5, **WITH_PROBES}),
    PluginOption("motivator", "random", f"{MOTIVATORS}.random.Random", ImplementedConfig,
                 "Random (R), Takahashi et al. 2018 eq. (8): x* uniform over all of U"),
    PluginOption("motivator", "me", f"{MOTIVATORS}.entropy.MaxEntropy", ImplementedConfig,
                 "Maximum Entropy (ME), Takahashi et al. 2018 eq. (2): x* = argmax_{x∈U_s} H_θ[Γ|x]"),
    PluginOption("motivator", "medo", f"{MOTIVATORS}.entropy.MCDropout", MCDropoutConfig,
                 "Maximum Entropy with MC Dropout (MEDO), Takahashi et al. 2018 eq. (3): mean entropy over N "
                 "dropout passes"),
    PluginOption("motivator", "mein", f"{MOTIVATORS}.entropy.InputNoise", InputNoiseConfig,
                 "Maximum Entropy with Input Noise (MEIN), Takahashi et al. 2018 eq. (4): mean entropy over N_ε "
                 "goals g + ε, ε_i ~ U(0, r_i)"),
    PluginOption("motivator", "ee", f"{MOTIVATORS}.expected_error.ExpectedError", LookaheadConfig,
                 "Expected Error Reduction (EE), Takahashi et al. 2018 eqs. (5)–(6): the least worst-case future "
                 "entropy over U_e, max over γ of P(γ|x)·Ĥ"),
    PluginOption("motivator", "hybrid", f"{MOTIVATORS}.expected_error.Hybrid", LookaheadConfig,
                 "Hybrid (H), Takahashi et al. 2018 eq. (7): current entropy minus EE's worst-case future entropy"),

]


def full_arms(options: list[PluginOption]) -> dict[str, dict[str, Any]]:
    """ALBL's default arms, each with every option of its motivator (``motivator.arms.medo.passes=10``)."""
    configs = {o.target: o.config for o in options if o.group == "motivator"}
    arms = {}
    for name, node in default_arms().items():
        values = {k: v for k, v in node.items() if k != "_target_"}
        arms[name] = {"_target_": node["_target_"], **dataclasses.asdict(configs[node["_target_"]](**values))}
    return arms


OPTIONS.append(PluginOption(
    "motivator", "albl", f"{MOTIVATORS}.albl.ActiveLearningByLearning", ALBLConfig,
    "Active Learning by Learning (ALBL; Hsu & Lin 2015): EXP4.P over motivators, each rewarded by its share "
    "of ALC(Q_t) (Takahashi et al. 2018) on a test-then-train estimate (drop an arm with ~motivator.arms.<name>)", {"arms": full_arms(OPTIONS)}))

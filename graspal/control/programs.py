"""Control programs: primitive controllers run in sequence toward one goal (001 §II-B)."""

from __future__ import annotations

from dataclasses import dataclass, replace

from graspal.control.base import ControlStep
from graspal.control.compress import Compress
from graspal.control.primitive import Primitive
from graspal.control.reach import Reach
from graspal.control.robot import Robot
from graspal.core.options import option
from graspal.core.trial import ControllerState, Goal


class Sequence:
    """Run primitives one after another; each starts when the one before it converges or quiesces.

    The program's outcome is the terminal state of its last controller (000 eq. 1). An UNDEFINED
    controller ends the program at once (nothing after it has a valid reference).
    """

    def __init__(self, controllers: tuple[Primitive, ...]) -> None:
        self.controllers = controllers
        self.names = tuple(c.name for c in controllers)
        self.eps1 = controllers[-1].eps1
        self.eps2 = controllers[-1].eps2
        self.settle_s = controllers[-1].settle_s
        self._index = 0
        self._goal: Goal | None = None
        self._starting = False

    def start(self, robot: Robot, goal: Goal) -> None:
        self._index, self._goal, self._starting = 0, goal, False
        self.controllers[0].start(robot, goal)

    def step(self, robot: Robot) -> ControlStep:
        controller = self.controllers[self._index]
        if self._starting:
            assert self._goal is not None
            controller.start(robot, self._goal)
            self._starting = False
        result = controller.step(robot)
        last = self._index == len(self.controllers) - 1
        if result.done and not last and result.state is not ControllerState.UNDEFINED:
            self._index += 1
            self._starting = True
            return replace(result, done=False, reason="")
        return result


class Grasp(Sequence):
    """GRASP = REACH then COMPRESS (001 §II-B, 000 Fig. 2): pre-grasp at σ_ref_L, σ_ref_R, then squeeze to F_ref.

    γ is COMPRESS's terminal state; REACH hands over whether it converged or quiesced (a hand
    blocked short of its pre-grasp may still squeeze the object that blocks it).
    """

    @dataclass
    class Config:
        reach: Reach.Config = option(Reach.Config, "the REACH controller's options")
        compress: Compress.Config = option(Compress.Config, "the COMPRESS controller's options")

    def __init__(self, config: Config) -> None:
        self.config = config
        super().__init__((Reach(config.reach), Compress(config.compress)))

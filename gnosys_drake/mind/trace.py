"""The physical run's trajectory, for drawing it beside the imagined plan (the figure gallery).

A :class:`PhysicalTrace` given to :func:`~gnosys_drake.mind.solve.solve` samples the physical
world every ``period`` simulated seconds through the Simulator's monitor (which Drake calls after
every step, so nothing in the skills changes): the base pose, the measured arm joints, every
object's pose and what the hand holds. The actor marks where each plan step began and ended.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class StepSpan:
    """One executed plan step: its skill, object and the simulated times it began and ended."""

    skill: str
    object: str | None
    start: float
    end: float


@dataclass
class PhysicalTrace:
    """Samples of a physical run: ``t`` (K,) simulated seconds, ``base`` (K,3) x, y, θ, ``arm``
    (K,5) joint angles, ``objects`` (K,n,7) poses (x, y, z, qw, qx, qy, qz) in the scenario's
    order, ``held`` (K,) the held object's index or −1; ``steps`` the executed plan steps in
    order (replans included)."""

    period: float = 0.05
    t: list = field(default_factory=list)
    base: list = field(default_factory=list)
    arm: list = field(default_factory=list)
    objects: list = field(default_factory=list)
    held: list = field(default_factory=list)
    steps: list = field(default_factory=list)

    def __post_init__(self):
        if not self.period > 0:
            raise ValueError(f"the trace's period must be positive, got {self.period}")
        self._gd = None

    def attach(self, gd) -> None:
        """Sample ``gd`` (a :class:`~gnosys_drake.diagram.GnosysDiagram`) from now on."""
        from pydrake.systems.framework import EventStatus

        self._gd = gd
        succeeded = EventStatus.Succeeded

        def monitor(context):
            if not self.t or context.get_time() >= self.t[-1] + self.period - 1e-9:
                self.sample()
            return succeeded()

        gd.simulator.set_monitor(monitor)
        self.sample()

    def sample(self) -> None:
        gd = self._gd
        self.t.append(gd.context.get_time())
        self.base.append(np.array(gd.output("base_pose"), float))
        self.arm.append(np.array(gd.output("arm_position_measured"), float))
        # The run as it happened (a report): the true poses, not the robot's perception.
        self.objects.append(np.array(gd.output("object_poses_true"), float).reshape(-1, 7))
        self.held.append(int(gd.output("held_object")[0]))

    def mark(self, skill: str, obj: str | None, start: float, end: float) -> None:
        self.steps.append(StepSpan(skill, obj, float(start), float(end)))

    def arrays(self) -> dict:
        """The samples as numpy arrays (keys as the attributes)."""
        return {
            "t": np.array(self.t),
            "base": np.array(self.base).reshape(-1, 3),
            "arm": np.array(self.arm).reshape(len(self.t), -1),
            "objects": np.array(self.objects),
            "held": np.array(self.held, int),
        }

    def at(self, time: float) -> int:
        """The index of the last sample at or before ``time``."""
        return max(0, int(np.searchsorted(np.array(self.t), time + 1e-9)) - 1)

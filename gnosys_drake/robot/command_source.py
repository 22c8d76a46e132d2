"""The simplest Mind: commands held as state and set from Python between simulation steps.

It exports the World's command ports (:mod:`gnosys_drake.world.ports`), so scripts, tests and
the executive can drive either world by setting values, and the skills' own systems can take
its place port for port.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from ..world.plant import HOME_POSTURE


class CommandSource(LeafSystem):
    """Discrete state ``base_velocity`` (3), ``arm_position`` (5), ``gripper`` (1), ``grasp`` (1)."""

    SIZES = {"base_velocity": 3, "arm_position": 5, "gripper": 1, "grasp": 1}

    def __init__(self, arm_home=HOME_POSTURE):
        super().__init__()
        self.indices = {}
        initial = {"arm_position": np.asarray(arm_home, float)}
        for name, size in self.SIZES.items():
            index = self.DeclareDiscreteState(initial.get(name, np.zeros(size)))
            self.indices[name] = index
            self.DeclareStateOutputPort(name, index)

    def set(self, context, name: str, value) -> None:
        value = np.atleast_1d(np.asarray(value, float))
        if value.shape != (self.SIZES[name],):
            raise ValueError(f"{name} takes {self.SIZES[name]} values, got {value.shape}")
        context.get_mutable_discrete_state(self.indices[name]).set_value(value)

    def get(self, context, name: str) -> np.ndarray:
        return context.get_discrete_state(self.indices[name]).get_value().copy()

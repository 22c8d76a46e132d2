"""The World's ports: the one interface that both the physical and the mental world export, so
that the same Mind can be wired to either (as the ``manipulation`` package's simulated and
hardware stations export the same ports).

Inputs (commands)
  ``base_velocity``   3  (vx, vy, ω) in the world frame, m/s and rad/s; bounded by the world
  ``arm_position``    5  desired KATANA joint angles (rad), clamped to the joint limits
  ``gripper``         1  0 = open … 1 = closed
  ``grasp``           1  > 0.5: hold the object between the fingers; ≤ 0.5: release it

Outputs (perception)
  ``base_pose``            3   (x, y, θ) of the base
  ``arm_position_measured`` 5  joint angles of the arm
  ``object_poses``         7n  per object of the scenario, in its order: x, y, z, qw, qx, qy, qz,
                               as perceived (the physical world: a camera's noisy frames,
                               world/perception.py)
  ``object_poses_true``    7n  the same, exact: for tests, reports and the world's supervisor,
                               never for the Mind
  ``held_object``          1   index of the held object in the scenario's objects, or −1
  ``traps``                k   world x of each trap's centre along the groove, as perceived
  ``query_object``             SceneGraph's query object (for visualisers and geometry queries)
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, LeafSystem

INPUTS = ("base_velocity", "arm_position", "gripper", "grasp")
OUTPUTS = ("base_pose", "arm_position_measured", "object_poses", "held_object", "traps", "query_object")
# Exported by both worlds but never wired to the Mind.
TRUTH = ("object_poses_true",)

# Bounds on the base's commanded speed (a common research platform's).
BASE_MAX_SPEED = 0.5  # m/s
BASE_MAX_TURN_RATE = 1.0  # rad/s


def pose_to_vector(X: RigidTransform) -> np.ndarray:
    q = X.rotation().ToQuaternion()
    return np.concatenate([X.translation(), [q.w(), q.x(), q.y(), q.z()]])


def object_positions(object_poses: np.ndarray) -> np.ndarray:
    """(n, 3) positions out of an ``object_poses`` vector."""
    return np.asarray(object_poses).reshape(-1, 7)[:, :3]


class BodyPosesToObjectPoses(LeafSystem):
    """Picks the scenario's objects out of the plant's body poses (an abstract port)."""

    def __init__(self, body_indices):
        super().__init__()
        self._indices = [int(i) for i in body_indices]
        self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        self.DeclareVectorOutputPort("object_poses", 7 * len(self._indices), self._calc)

    def _calc(self, context, output: BasicVector):
        poses = self.get_input_port(0).Eval(context)
        out = output.get_mutable_value()
        for k, i in enumerate(self._indices):
            out[7 * k : 7 * k + 7] = pose_to_vector(poses[i])


class HeldObjectRegister(LeafSystem):
    """What the hand holds, as discrete state that the world's supervisor writes between steps.

    Grasping changes the plant's constraint parameters, which only code outside the simulation
    step may do; this register makes the result visible to the rest of the diagram as a port.
    """

    def __init__(self):
        super().__init__()
        self.state_index = self.DeclareDiscreteState(np.array([-1.0]))
        self.DeclareStateOutputPort("held_object", self.state_index)

    def held(self, context) -> int:
        return int(round(context.get_discrete_state(self.state_index).get_value()[0]))

    def set_held(self, context, index: int) -> None:
        context.get_mutable_discrete_state(self.state_index).set_value(np.array([float(index)]))

"""Which object is between the fingers: the mental world's grasp rule (the robot's expectation of
a grasp, in its imagination). The physical world holds only what both closed fingers squeeze, read
from its contact results (:mod:`gnosys_drake.world.grasp`)."""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform

from .scenario import Scenario

# How far the tool centre point may be from an object's surface (ball, cylinder) or a stick's
# axis and still hold it: the fingers close over about this much.
GRASP_TOLERANCE = 0.02


def object_between_fingers(scenario: Scenario, X_WT: RigidTransform, object_poses: np.ndarray, exclude=()) -> int:
    """Index of the object nearest the TCP that the closing fingers would hold, or −1."""
    p = X_WT.translation()
    poses = np.asarray(object_poses).reshape(-1, 7)
    best, best_gap = -1, np.inf
    for i, spec in enumerate(scenario.objects):
        if i in exclude:
            continue
        X_WO = RigidTransform(_quat(poses[i, 3:]), poses[i, :3])
        p_O = X_WO.inverse() @ p
        if spec.type == "ball":
            gap = np.linalg.norm(p_O) - spec.radius
        elif spec.type == "cylinder":
            radial = np.hypot(p_O[0], p_O[1])
            along = abs(p_O[2]) - spec.height / 2
            gap = max(radial - spec.radius, along)
        else:  # stick: along its x axis; the fingers must close on it, not beyond its end
            along = abs(p_O[0]) - (spec.length / 2 - 0.01)
            radial = np.hypot(p_O[1], p_O[2]) - spec.thickness / 2
            gap = max(radial, along)
        if gap < GRASP_TOLERANCE and gap < best_gap:
            best, best_gap = i, gap
    return best


def _quat(wxyz):
    from pydrake.common.eigen_geometry import Quaternion
    from pydrake.math import RotationMatrix

    q = np.asarray(wxyz, float)
    return RotationMatrix(Quaternion(q / np.linalg.norm(q)))

"""Test helpers: an independent arm oracle (least squares on Drake's own FK of the shipped model)
and a physical push rig (the arm holds a stick whose tip is in the groove; the base drives)."""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from scipy.optimize import least_squares

from gnosys_drake.models import add_package, package_url
from gnosys_drake.world.plant import ARM_JOINTS
from gnosys_drake.world.scenario import ARM_MOUNT_XYZ


class ArmOracle:
    """FK of the KATANA on a base at (x, y, θ), and closest-approach IK by least squares."""

    def __init__(self):
        self.plant = MultibodyPlant(0.0)
        parser = Parser(self.plant)
        add_package(parser)
        (self.arm,) = parser.AddModelsFromUrl(package_url("katana.sdf"))
        self.plant.WeldFrames(self.plant.world_frame(), self.plant.GetFrameByName("katana_base"))
        self.plant.Finalize()
        self.context = self.plant.CreateDefaultContext()
        self.tcp = self.plant.GetFrameByName("katana_tcp")
        self.lower = np.array([self.plant.GetJointByName(n).position_lower_limits()[0] for n in ARM_JOINTS])
        self.upper = np.array([self.plant.GetJointByName(n).position_upper_limits()[0] for n in ARM_JOINTS])

    def mount(self, base_pose) -> RigidTransform:
        x, y, th = base_pose
        X_WB = RigidTransform(RotationMatrix.MakeZRotation(th), [x, y, 0.0])
        return X_WB @ RigidTransform(list(ARM_MOUNT_XYZ))

    def tcp_in_world(self, base_pose, q) -> np.ndarray:
        self.plant.SetPositions(self.context, np.concatenate([q, [0.0, 0.0]]))
        # The arm's base is welded at the world origin of this plant: its world is the mount frame.
        return self.mount(base_pose) @ self.tcp.CalcPoseInWorld(self.context).translation()

    def closest(self, base_pose, target, starts=12, seed=0, fixed_pan=None):
        """Joint angles (within limits) whose TCP comes closest to ``target``; and that distance."""
        rng = np.random.default_rng(seed)
        best_q, best_d = None, np.inf
        for _ in range(starts):
            q0 = rng.uniform(self.lower, self.upper)
            if fixed_pan is not None:
                q0[0] = fixed_pan
            lo, hi = self.lower.copy(), self.upper.copy()
            if fixed_pan is not None:
                lo[0], hi[0] = fixed_pan - 1e-9, fixed_pan + 1e-9
            result = least_squares(
                lambda q: self.tcp_in_world(base_pose, q) - target, q0, bounds=(lo, hi), xtol=1e-12, ftol=1e-12
            )
            d = np.linalg.norm(result.fun)
            if d < best_d:
                best_q, best_d = result.x, d
        return best_q, best_d


STICK_TILT = np.deg2rad(50.0)  # the held stick slopes down into the groove at this angle
GRIP_FROM_TIP = 0.35  # the hand holds the stick this far from its tip


def push_rig(gd, oracle, stick_name, tip_xyz):
    """Put the arm, holding ``stick_name``, so that the stick's tip is at ``tip_xyz`` in the groove.

    The robot stands beside the table facing +y with the arm in the vertical plane of the push
    point; the stick lies in that plane, sloping down at STICK_TILT. Returns the arm's joints.
    """
    pp = gd.world.pp
    ctx = gd.world.plant_context(gd.world_context)
    base = pp.base_pose(ctx)
    base[0] = tip_xyz[0] - np.cos(base[2]) * 0.12  # the arm's shoulder above the push point in x
    pp.set_base_pose(ctx, base)
    d = np.array([0.0, np.cos(STICK_TILT), -np.sin(STICK_TILT)])  # from the hand toward the tip
    tcp = np.asarray(tip_xyz) - GRIP_FROM_TIP * d
    q, gap = oracle.closest(base, tcp, starts=8, fixed_pan=0.0)
    assert gap < 1e-4, f"push rig: the hand cannot reach {tcp} ({gap:.4f} m)"
    pp.set_arm_positions(ctx, q)
    stick = pp.scenario.object(stick_name)
    x_axis = d
    z_axis = np.cross(x_axis, [1.0, 0.0, 0.0])
    z_axis /= np.linalg.norm(z_axis)
    R = RotationMatrix(np.column_stack([x_axis, np.cross(z_axis, x_axis), z_axis]))
    center = np.asarray(tip_xyz) - (stick.length / 2) * d
    pp.set_object_pose(ctx, stick_name, RigidTransform(R, center))
    gd.command(arm_position=q, gripper=[1.0], grasp=[1.0])
    gd.world.supervise(gd.world_context)
    assert gd.output("held_object")[0] == pp.scenario.object_names().index(stick_name)
    return q

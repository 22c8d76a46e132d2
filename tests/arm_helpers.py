"""Test helpers: the independent arm oracle (``gnosys_drake.world.reach_oracle``: least squares on
Drake's own FK of the shipped model) and a physical push rig (the arm holds a stick whose tip is
in the groove; the base drives)."""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from gnosys_drake.world.reach_oracle import ArmOracle

__all__ = ["ArmOracle", "push_rig", "true_pose"]


def true_pose(gd, index: int) -> RigidTransform:
    """Object ``index``'s TRUE pose (the world's ``object_poses_true``): for judging the world,
    never what the robot perceives (``skills.reach.object_pose``, noisy)."""
    from pydrake.common.eigen_geometry import Quaternion

    v = np.asarray(gd.output("object_poses_true"), float).reshape(-1, 7)[index]
    return RigidTransform(Quaternion(v[3:] / np.linalg.norm(v[3:])), v[:3])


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
    # The experimenter puts the stick into the closed hand; the fingers' squeeze keeps it there.
    gd.world.reset_grip(gd.world_context, stick_name, RigidTransform(R, center), "the push rig")
    gd.command(arm_position=q, gripper=[1.0], grasp=[1.0])
    gd.world.supervise(gd.world_context)
    assert gd.output("held_object")[0] == pp.scenario.object_names().index(stick_name)
    return q

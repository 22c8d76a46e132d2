"""The KATANA in the physical world's plant matches a forward kinematics written here from the
published numbers (../shared/reference/katana.md), to 1e-6 m."""

import numpy as np

from gnosys_drake.diagram import build_diagram
from gnosys_drake.world.scenario import ARM_MOUNT_XYZ, load_scenario


def _rot(axis, a):
    c, s = np.cos(a), np.sin(a)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _tf(xyz, rpy):
    T = np.eye(4)
    T[:3, :3] = _rot("z", rpy[2]) @ _rot("y", rpy[1]) @ _rot("x", rpy[0])
    T[:3, 3] = xyz
    return T


# (origin xyz, origin rpy) of motor1 … motor5, then the TCP: the reference table.
REFERENCE = [
    ((0, 0, 0.2015), (0, 0, 0)),
    ((0, 0, 0), (np.pi / 2, 0, 0)),
    ((0.19, 0, 0), (0, 0, 0)),
    ((0.139, 0, 0), (np.pi, 0, 0)),
    ((0.1523, 0, 0), (np.pi / 2, 0, -np.pi / 2)),
]
TCP = ((0, 0, -0.1505), (0, np.pi / 2, 0))


def reference_tcp(q):
    T = np.eye(4)
    for (xyz, rpy), angle in zip(REFERENCE, q):
        T = T @ _tf(xyz, rpy) @ _tf((0, 0, 0), (0, 0, angle))
    return (T @ _tf(*TCP))[:3, 3]


def test_reference_fk_published_checks():
    assert np.allclose(reference_tcp(np.zeros(5)), [0.6318, 0, 0.2015], atol=1e-12)
    assert np.allclose(reference_tcp([0, np.pi / 2, 0, 0, 0]), [0, 0, 0.8333], atol=1e-12)


def test_physical_plant_tcp_matches_reference(repo_root):
    scenario = load_scenario(repo_root / "scenarios" / "push_move_reach.yaml")
    gd = build_diagram(scenario, "physical")
    pp = gd.world.pp
    ctx = gd.world.plant_context(gd.world_context)
    rng = np.random.default_rng(3)
    lower = pp.plant.GetPositionLowerLimits()[pp.arm_joint_indices()]
    upper = pp.plant.GetPositionUpperLimits()[pp.arm_joint_indices()]
    X_WA = pp.plant.GetFrameByName("katana_base", pp.arm)
    for q in [np.zeros(5)] + [rng.uniform(lower, upper) for _ in range(50)]:
        pp.set_arm_positions(ctx, q)
        p_AT = pp.tcp_frame.CalcPose(ctx, X_WA).translation()
        assert np.max(np.abs(p_AT - reference_tcp(q))) < 1e-6
    # And the arm's base frame sits on the chassis where the design says.
    X = X_WA.CalcPoseInWorld(ctx)
    x, y, th = scenario.robot.pose
    expected = np.array([x + np.cos(th) * ARM_MOUNT_XYZ[0], y + np.sin(th) * ARM_MOUNT_XYZ[0], ARM_MOUNT_XYZ[2]])
    assert np.allclose(X.translation(), expected, atol=1e-9)

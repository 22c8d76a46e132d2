"""The closed-form KATANA chain equals Drake's MultibodyPlant of katana.sdf (arm alone and arm + tool)."""

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.tree import FixedOffsetFrame, JacobianWrtVariable

from gnosys_drake.pmp.katana import HOME, JOINT_NAMES, REACH, SHOULDER, katana_chain
from gnosys_drake.pmp.kinematics import Tool, rpy_matrix, transform
from gnosys_drake.pmp.plant import katana_plant


def _random_rotation(rng):
    return rpy_matrix(rng.uniform(-np.pi, np.pi, 3))


@pytest.fixture(scope="module")
def rng():
    return np.random.default_rng(20110503)


@pytest.fixture(scope="module")
def tool(rng):
    X = np.eye(4)
    X[:3, :3] = _random_rotation(rng)
    X[:3, 3] = rng.uniform(-0.05, 0.05, 3)
    return Tool(X_TS=X, p_S_tip=np.array([0.0, 0.0, 0.35]))


@pytest.fixture(scope="module")
def plant_setup(tool):
    def add_stick(plant):
        plant.AddFrame(FixedOffsetFrame("stick", plant.GetFrameByName("katana_tcp"), RigidTransform(tool.X_TS)))

    kp = katana_plant(add_stick)
    return kp.plant, kp.context, kp.base, kp.tcp, kp.plant.GetFrameByName("stick"), kp.arm_indices


def _plant_q(plant, idx, q):
    full = np.zeros(plant.num_positions())
    full[idx] = q
    return full


def _configs(rng, chain, n=25):
    return np.vstack([np.zeros(chain.n), HOME, chain.random_configurations(rng, n)])


def test_published_check_points():
    chain = katana_chain()
    np.testing.assert_allclose(chain.point(np.zeros(5)), [0.6318, 0.0, 0.2015], atol=1e-12)
    q = np.zeros(5)
    q[1] = np.pi / 2
    np.testing.assert_allclose(chain.point(q), [0.0, 0.0, 0.8333], atol=1e-12)
    assert REACH == pytest.approx(0.6318)
    np.testing.assert_allclose(SHOULDER, [0, 0, 0.2015])


def test_limits_match_the_sdf(plant_setup):
    plant, *_ = plant_setup
    chain = katana_chain()
    for j, name in zip(chain.joints, JOINT_NAMES):
        dj = plant.GetJointByName(name)
        assert j.name == name
        assert j.lower == pytest.approx(dj.position_lower_limits()[0])
        assert j.upper == pytest.approx(dj.position_upper_limits()[0])
        assert j.velocity == pytest.approx(dj.velocity_upper_limits()[0])


def test_fk_equals_plant_arm_alone(rng, plant_setup):
    plant, ctx, base, tcp, _, idx = plant_setup
    chain = katana_chain()
    qs = _configs(rng, chain)
    state = chain.state(qs)
    for k, q in enumerate(qs):
        plant.SetPositions(ctx, _plant_q(plant, idx, q))
        X = tcp.CalcPose(ctx, base)
        np.testing.assert_allclose(state.point[k], X.translation(), atol=1e-9)
        np.testing.assert_allclose(state.R_tcp[k], X.rotation().matrix(), atol=1e-9)


def test_fk_equals_plant_with_tool(rng, plant_setup, tool):
    plant, ctx, base, _, stick, idx = plant_setup
    chain = katana_chain()
    qs = _configs(rng, chain)
    points = chain.point(qs, tool)
    for k, q in enumerate(qs):
        plant.SetPositions(ctx, _plant_q(plant, idx, q))
        tip = plant.CalcPointsPositions(ctx, stick, tool.p_S_tip.reshape(3, 1), base).ravel()
        np.testing.assert_allclose(points[k], tip, atol=1e-9)


@pytest.mark.parametrize("with_tool", [False, True])
def test_jacobian_equals_plant(rng, plant_setup, tool, with_tool):
    plant, ctx, base, tcp, stick, idx = plant_setup
    chain = katana_chain()
    qs = _configs(rng, chain, 10)
    J = chain.jacobian(qs, tool if with_tool else None)
    frame, p = (stick, tool.p_S_tip) if with_tool else (tcp, np.zeros(3))
    for k, q in enumerate(qs):
        plant.SetPositions(ctx, _plant_q(plant, idx, q))
        Jd = plant.CalcJacobianTranslationalVelocity(ctx, JacobianWrtVariable.kQDot, frame, p.reshape(3, 1), base, base)
        np.testing.assert_allclose(J[k], Jd[:, idx], atol=1e-9)


def test_angular_jacobian_equals_plant(rng, plant_setup):
    plant, ctx, base, tcp, _, idx = plant_setup
    chain = katana_chain()
    qs = _configs(rng, chain, 5)
    Jw = chain.state(qs).angular_jacobian()
    for k, q in enumerate(qs):
        plant.SetPositions(ctx, _plant_q(plant, idx, q))
        Jd = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kQDot, tcp, np.zeros(3), base, base)
        np.testing.assert_allclose(Jw[k], Jd[:3, idx], atol=1e-9)


def test_stick_tip_wherever_grasped():
    chain = katana_chain()
    for grasp in (0.05, 0.2, 0.4):
        tool = Tool.stick(length=0.4, grasp_from_tip=grasp)
        np.testing.assert_allclose(tool.tip_in_tcp, [grasp, 0, 0], atol=1e-12)
        # At q = 0 the approach axis is +x: the tip sits `grasp` beyond the TCP.
        np.testing.assert_allclose(chain.point(np.zeros(5), tool), [0.6318 + grasp, 0, 0.2015], atol=1e-12)
    with pytest.raises(ValueError):
        Tool.stick(length=0.4, grasp_from_tip=0.5)


def test_jacobian_matches_finite_differences(rng):
    chain = katana_chain()
    tip = np.array([0.1, 0.02, -0.03])
    q = chain.random_configurations(rng, 1)[0]
    J = chain.jacobian(q, tip)
    h = 1e-6
    fd = np.column_stack([(chain.point(q + h * e, tip) - chain.point(q - h * e, tip)) / (2 * h) for e in np.eye(5)])
    np.testing.assert_allclose(J, fd, atol=1e-8)
    assert transform().shape == (4, 4)

"""Reach in both worlds (issue 3): the Mind's PMP drives the arm; mental and physical reaches to
the same targets end together; a target beyond reach ends out of reach with its residual."""

import numpy as np
import pytest

from gnosys_drake.diagram import build_diagram
from gnosys_drake.pmp.relaxation import REACHED
from gnosys_drake.robot.mind import Mind
from gnosys_drake.skills.reach import arm_base_pose, reach, tcp_pose
from gnosys_drake.world.plant import HOME_POSTURE
from gnosys_drake.world.scenario import load_scenario

# World-frame targets in reach of the Push-Move-Reach robot (base at (0, −0.93), facing +y, the
# arm's base at (0, −0.81, 0.29)), above the table (top 0.40 m) or beside the base, so the
# physical arm touches nothing on the way.
TARGETS = np.array(
    [
        [0.0, -0.45, 0.60],
        [0.25, -0.50, 0.50],
        [-0.30, -0.55, 0.48],
        [0.35, -0.80, 0.45],
        [-0.20, -0.45, 0.75],
    ]
)


@pytest.fixture(scope="module")
def pmr(repo_root):
    return load_scenario(repo_root / "scenarios" / "push_move_reach.yaml")


@pytest.fixture(scope="module")
def worlds(pmr):
    return {w: build_diagram(pmr, w, mind=Mind()) for w in ("mental", "physical")}


def test_mind_exports_the_world_commands_and_reads_the_measured_arm(worlds):
    for gd in worlds.values():
        gd.reset()
        mind = gd.mind
        for name in ("base_velocity", "arm_position", "gripper", "grasp"):
            assert mind.HasOutputPort(name)
        assert mind.HasInputPort("arm_position_measured")
        np.testing.assert_allclose(mind.get(gd.mind_context, "arm_position"), HOME_POSTURE)
        # arm_position holds the arm: the PMP's state, nothing moving.
        q = np.array([0.3, 1.6, -1.8, -1.0, 0.2])
        gd.command(arm_position=q, gripper=[0.5])
        gd.advance(0.8)
        np.testing.assert_allclose(mind.get(gd.mind_context, "arm_position"), q)
        np.testing.assert_allclose(gd.output("arm_position_measured"), q, atol=5e-3)
        assert mind.get(gd.mind_context, "reach_status")[0] == REACHED
        with pytest.raises(KeyError):
            gd.command(no_such_command=[0.0])


def test_a_reach_starts_from_the_measured_arm(worlds, pmr):
    gd = worlds["physical"]
    gd.reset()
    q_true = np.array([0.2, 1.7, -1.9, -1.2, 0.0])
    gd.world.pp.set_arm_positions(gd.world.plant_context(gd.world_context), q_true)
    # The Mind still commands HOME; a reach must start where the arm really is.
    x = np.array([0.36, -0.05, 0.31])
    gd.command(reach_target=x)  # arm base frame
    np.testing.assert_allclose(gd.mind.get(gd.mind_context, "arm_position"), q_true, atol=1e-9)
    gd.advance(gd.mind.tau + 0.3)
    status = gd.mind.get(gd.mind_context, "reach_status")
    assert status[0] == REACHED
    X_WA = arm_base_pose(gd.output("base_pose"))
    assert np.linalg.norm(X_WA.inverse() @ tcp_pose(gd).translation() - x) < 5e-3


def test_mental_and_physical_reaches_end_within_a_centimetre(worlds):
    ends, lags = {"mental": [], "physical": []}, []
    for x in TARGETS:
        for name, gd in worlds.items():
            gd.reset()
            trace = [] if name == "physical" else None
            result = reach(gd, x, close_gripper=False, grasp=False, trace=trace)
            assert result.reached, f"{name}: {x} not reached ({result.distance:.4f} m)"
            ends[name].append(result.point)
            if trace:
                lags.append(max(np.max(np.abs(qc - qm)) for _, qc, qm in trace))
    ends = {k: np.array(v) for k, v in ends.items()}
    np.testing.assert_allclose(ends["mental"], TARGETS, atol=1e-3)  # the mental arm is the PMP's
    gaps = np.linalg.norm(ends["mental"] - ends["physical"], axis=1)
    print("mental vs physical end gaps (mm):", np.round(1000 * gaps, 2), "max tracking lag (rad):", np.round(lags, 3))
    assert np.all(gaps < 0.01)
    # The PD arm tracks the PMP's trajectory as it unfolds (the lag stays bounded).
    assert max(lags) < 0.3


def test_a_target_beyond_reach_ends_out_of_reach_with_its_residual(worlds):
    target = np.array([0.05, 0.30, 0.55])  # 1.1 m in front of the arm, over the table
    results = {}
    for name, gd in worlds.items():
        gd.reset()
        r = reach(gd, target)
        assert r.status == "out_of_reach"
        assert r.held == -1 and gd.mind.get(gd.mind_context, "gripper")[0] == 0.0, "no grasp when out of reach"
        hand = tcp_pose(gd).translation()
        to_target = target - hand
        cos = r.residual @ to_target / (np.linalg.norm(r.residual) * np.linalg.norm(to_target))
        assert cos > 0.99, f"{name}: the residual must point from the hand to the target ({cos:.3f})"
        assert abs(r.distance - np.linalg.norm(to_target)) < 0.01
        results[name] = r
    assert abs(results["mental"].distance - results["physical"].distance) < 0.01

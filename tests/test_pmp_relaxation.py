"""PMP: TBG timing, reaching, joint limits, tools, case (b) against an IK oracle, LeafSystem."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from gnosys_drake.pmp import tbg
from gnosys_drake.pmp.force_fields import FieldWeights
from gnosys_drake.pmp.katana import HOME, HOME_FOLDED, REACH, SHOULDER, katana_chain, random_reachable_targets
from gnosys_drake.pmp.kinematics import Tool
from gnosys_drake.pmp.relaxation import OUT_OF_REACH, REACHED, PMPParams, joint_trajectory, reach, relax
from gnosys_drake.pmp.system import PMPSystem

CHAIN = katana_chain()


def test_tbg_goes_0_to_1_minimum_jerk():
    t = np.linspace(-0.2, 1.4, 801)
    x = tbg.xi(t, 1.2)
    assert x[0] == 0.0 and x[-1] == 1.0
    assert np.all(np.diff(x) >= 0.0)
    assert tbg.xi(1.2, 1.2) == pytest.approx(1.0) and tbg.xi(0.6, 1.2) == pytest.approx(0.5)
    g = tbg.gamma(t, 1.2)
    assert np.all(np.isfinite(g)) and np.all(g[t > 1.2] == 0.0)
    s = tbg.relaxation_time(t, 1.2)
    np.testing.assert_allclose(
        tbg.time_of_relaxation(s[(t >= 0) & (t <= 1.2)], 1.2), t[(t >= 0) & (t <= 1.2)], atol=1e-6
    )
    # ∫Γ dt equals s(τ) = ln(α/(α−1)) (trapezoid on a fine grid).
    tt = np.linspace(0, 1.2, 200001)
    assert np.trapezoid(tbg.gamma(tt, 1.2), tt) == pytest.approx(tbg.TimeBaseGenerator(1.2).total_relaxation, rel=2e-3)
    with pytest.raises(ValueError):
        tbg.gamma(0.5, 1.0, alpha=1.0)


def test_converged_by_tau_not_later_and_not_before():
    x_t = np.array([0.25, 0.3, 0.35])
    params = PMPParams(samples=40)
    tr = joint_trajectory(CHAIN, HOME, x_t, params=params)
    d = np.linalg.norm(tr.x - x_t, axis=1)
    assert tr.t[-1] == pytest.approx(params.tbg.tau)
    assert d[-1] < 1e-3
    half = np.argmin(np.abs(tr.t - 0.5 * params.tbg.tau))
    # Minimum jerk: halfway through the time base about half the distance is left.
    assert 0.3 * d[0] < d[half] < 0.7 * d[0]
    assert np.all(d[tr.t < 0.9 * params.tbg.tau] > 1e-3)
    # Bell-shaped speed: peaks mid-motion, zero at both ends.
    speed = np.linalg.norm(tr.velocities(), axis=1)
    assert 0.3 < tr.t[np.argmax(speed)] / params.tbg.tau < 0.7
    assert speed[0] < 0.05 * speed.max() and speed[-1] < 0.05 * speed.max()


@pytest.fixture(scope="module")
def reachable():
    return random_reachable_targets(np.random.default_rng(7), 200)[0]


def test_200_reachable_targets_within_1mm_inside_limits(reachable):
    res = reach(CHAIN, HOME, reachable, retry_from=[HOME_FOLDED], record=True)
    assert np.all(res.status == REACHED)
    assert res.distance.max() < 1e-3
    q = res.trajectory.q
    assert np.all(q > CHAIN.lower) and np.all(q < CHAIN.upper)


def test_joint_limit_field_is_what_keeps_joints_inside(reachable):
    res = relax(CHAIN, HOME, reachable, weights=FieldWeights(joint_limits=0.0), record=True)
    q = res.trajectory.q
    outside = ~np.all((q >= CHAIN.lower) & (q <= CHAIN.upper), axis=(0, 2))
    assert outside.any()


@pytest.mark.parametrize("length,grasp", [(0.3, 0.3), (0.4, 0.15)])
def test_stick_tip_not_hand_ends_on_target(length, grasp):
    tool = Tool.stick(length, grasp_from_tip=grasp)
    targets = random_reachable_targets(np.random.default_rng(11), 20, tool=tool)[0]
    res = reach(CHAIN, HOME, targets, tool=tool, retry_from=[HOME_FOLDED])
    assert np.all(res.reached)
    hand = CHAIN.point(res.q)
    np.testing.assert_allclose(np.linalg.norm(hand - targets, axis=1), grasp, atol=1.5e-3)


def test_batch_of_tools_at_once():
    target = np.array([0.55, 0.25, 0.5])  # 0.67 m from the shoulder: beyond the bare hand
    tips = np.array([[0.0, 0, 0], [0.05, 0, 0], [0.15, 0, 0], [0.3, 0, 0]])
    res = relax(CHAIN, HOME, target, tool=tips)
    assert list(res.status) == [OUT_OF_REACH, REACHED, REACHED, REACHED]


def _ik_distance_oracle(targets, kp, starts):
    from pydrake.multibody.inverse_kinematics import InverseKinematics
    from pydrake.solvers import Solve

    best = np.full(len(targets), np.inf)
    for k, x in enumerate(targets):
        for q0 in starts:
            ik = InverseKinematics(kp.plant, kp.context)
            ik.AddPositionCost(kp.base, x, kp.tcp, np.zeros(3), np.eye(3))
            r = Solve(ik.prog(), kp.full_q(q0))
            q = r.GetSolution(ik.q())[kp.arm_indices]
            best[k] = min(best[k], np.linalg.norm(CHAIN.point(q) - x))
    return best


def test_out_of_reach_residual_matches_ik_oracle():
    from gnosys_drake.pmp.plant import katana_plant

    rng = np.random.default_rng(3)
    n = 12
    az, el, dist = rng.uniform(-2.8, 2.8, n), rng.uniform(0.0, 1.2, n), rng.uniform(0.7, 1.1, n)
    targets = SHOULDER + dist[:, None] * np.stack(
        [np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=1
    )
    res = reach(CHAIN, HOME, targets, retry_from=[HOME_FOLDED])
    assert np.all(res.status == OUT_OF_REACH)
    oracle = _ik_distance_oracle(targets, katana_plant(), [HOME, HOME_FOLDED, np.zeros(5)])
    np.testing.assert_allclose(res.distance, oracle, atol=1e-2)
    assert np.all(res.distance > dist - REACH - 1e-2)
    # Case (b): Jᵀ F → 0 while F ≠ 0, and the residual points from the arm toward the target.
    assert np.all(res.torque_norm < 1e-2 * res.distance)
    direction = res.residual / res.distance[:, None]
    radial = (targets - SHOULDER) / dist[:, None]
    assert np.all(np.sum(direction * radial, axis=1) > 0.95)


def test_leaf_system_in_simulator_matches_batched_relaxation():
    targets = random_reachable_targets(np.random.default_rng(5), 2)[0]
    system = PMPSystem()
    context = system.CreateDefaultContext()
    sim = Simulator(system, context)
    sim.get_mutable_integrator().set_target_accuracy(1e-5)
    batched = relax(CHAIN, HOME, targets)
    tau = system.params.tbg.tau
    for k, x in enumerate(targets):
        context.SetTime(0.0)
        system.set_joint_angles(context, HOME)
        system.GetInputPort("target").FixValue(context, x)
        system.GetInputPort("start_time").FixValue(context, [0.0])
        sim.Initialize()
        sim.AdvanceTo(0.5 * tau)
        xi_half = system.GetOutputPort("tbg").Eval(context)[0]
        assert system.GetOutputPort("status").Eval(context)[0] == 0
        sim.AdvanceTo(tau)
        q_tau = system.GetOutputPort("joint_angles").Eval(context).copy()
        sim.AdvanceTo(1.5 * tau)
        q_end = system.GetOutputPort("joint_angles").Eval(context)
        status = system.GetOutputPort("status").Eval(context)
        assert xi_half == pytest.approx(0.5)
        assert system.GetOutputPort("tbg").Eval(context)[0] == 1.0
        np.testing.assert_allclose(q_end, q_tau, atol=1e-12)  # nothing moves after τ
        assert status[0] == REACHED and status[4] < 1e-3
        np.testing.assert_allclose(system.GetOutputPort("controlled_point").Eval(context), batched.point[k], atol=1e-3)
        np.testing.assert_allclose(q_end, batched.q[k], atol=2e-2)


def test_benchmark_quick():
    """`bench pmp` on equal work: the whole reachable set, the same starts and test for both."""
    from gnosys_drake.benchmarks.pmp import run

    out = run(quick=True)["pmp"]
    for key in ("pmp_single_ms", "pmp_batched_ms", "ik_ms", "ik_new_program_ms", "pmp_compile_s"):
        assert out[key] > 0
    assert "HOME_FOLDED" in out["starts"] and "both methods" in out["starts"]
    n, near = out["targets"], out["targets_near_axis"]
    assert 0 < near < n  # the region near the pan axis is sampled, not left out
    for method in ("pmp", "ik"):
        # Failures are counted on the same targets, and reported on both parts of the set.
        assert out[f"{method}_failures"] == round((1 - out[f"{method}_success"]) * n)
        parts = out[f"{method}_success_near_axis"] * near + out[f"{method}_success_off_axis"] * (n - near)
        assert parts == pytest.approx(out[f"{method}_success"] * n)
        assert out[f"{method}_success_from_home"] <= out[f"{method}_success"]  # the retry only adds
        assert out[f"{method}_max_error_mm"] <= 1.0  # a success is within 1 mm, for both
    # The PMP reaches every target off the pan axis (the old benchmark's set) and most near it.
    assert out["pmp_success_off_axis"] == 1.0 and out["pmp_success"] >= 0.9

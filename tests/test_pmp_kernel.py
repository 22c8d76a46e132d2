"""PMP: the compiled relaxation kernel gives the numpy reference's trajectories (to 1e-9)."""

import numpy as np
import pytest

from gnosys_drake.pmp import _kernel
from gnosys_drake.pmp.force_fields import FieldGains, make_task
from gnosys_drake.pmp.katana import HOME, HOME_FOLDED, SHOULDER, katana_chain, random_reachable_targets
from gnosys_drake.pmp.kinematics import Tool
from gnosys_drake.pmp.relaxation import PMPParams, relax_task, relax_task_compiled, relax_task_numpy

CHAIN = katana_chain()
TOL = 1e-9

pytestmark = pytest.mark.skipif(not _kernel.HAVE_NUMBA, reason="numba not available (or GNOSYS_NO_NUMBA)")


def _assert_same(task, q0, params=PMPParams()):
    ref = relax_task_numpy(CHAIN, q0, task, params, record=True)
    jit = relax_task_compiled(CHAIN, q0, task, params, record=True)
    np.testing.assert_array_equal(jit.trajectory.t, ref.trajectory.t)
    assert jit.trajectory.q.shape == ref.trajectory.q.shape
    np.testing.assert_allclose(jit.trajectory.q, ref.trajectory.q, rtol=0, atol=TOL)
    np.testing.assert_allclose(jit.trajectory.x, ref.trajectory.x, rtol=0, atol=TOL)
    for name in ("q", "point", "residual", "distance", "torque_norm"):
        np.testing.assert_allclose(getattr(jit, name), getattr(ref, name), rtol=0, atol=TOL, err_msg=name)
    np.testing.assert_array_equal(jit.status, ref.status)
    # Without recording, the same ends.
    plain = relax_task_compiled(CHAIN, q0, task, params)
    assert plain.trajectory is None
    np.testing.assert_array_equal(plain.q, jit.q)
    return ref


def _starts(rng, count):
    return np.vstack([HOME, HOME_FOLDED, CHAIN.random_configurations(rng, count - 2, margin=0.02)])


def test_kernel_matches_numpy_reachable_targets_with_joint_limits():
    rng = np.random.default_rng(101)
    targets = random_reachable_targets(rng, 60)[0]
    task = make_task(CHAIN, targets)  # default weights: target + joint-limit field
    assert np.all(task.weights[:, 2] == 1.0)
    ref = _assert_same(task, HOME)
    # The soft stop is exercised: some trajectories come within its margin of a limit.
    Q = ref.trajectory.q
    near = np.minimum(Q - CHAIN.lower, CHAIN.upper - Q) < FieldGains().limit_margin
    assert near.any()


def test_kernel_matches_numpy_random_starts_and_partial_limit_weights():
    rng = np.random.default_rng(102)
    targets = random_reachable_targets(rng, 40)[0]
    weights = np.tile([1.0, 0.0, 1.0, 0.0, 0.0], (40, 1))
    weights[::3, 2] = 0.0  # joint-limit field off
    weights[1::3, 2] = 0.4  # blended
    task = make_task(CHAIN, targets, weights=weights)
    _assert_same(task, _starts(rng, 40))


@pytest.mark.parametrize("length,grasp", [(0.3, 0.3), (0.4, 0.15)])
def test_kernel_matches_numpy_with_a_stick(length, grasp):
    tool = Tool.stick(length, grasp_from_tip=grasp)
    rng = np.random.default_rng(103)
    targets = random_reachable_targets(rng, 30, tool=tool)[0]
    _assert_same(make_task(CHAIN, targets, tool=tool), HOME)


def test_kernel_matches_numpy_batch_of_tools_and_out_of_reach():
    rng = np.random.default_rng(104)
    n = 24
    tips = rng.uniform(-0.1, 0.35, (n, 3))
    az, el, dist = rng.uniform(-2.8, 2.8, n), rng.uniform(-0.3, 1.2, n), rng.uniform(0.3, 1.2, n)
    targets = SHOULDER + dist[:, None] * np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], 1)
    ref = _assert_same(make_task(CHAIN, targets, tool=tips), _starts(rng, n))
    assert {1, 2} <= set(ref.status.tolist())  # both reached and out of reach among them


def test_kernel_matches_numpy_all_fields_on():
    rng = np.random.default_rng(105)
    n = 30
    tool = rng.uniform(0.0, 0.3, (n, 3))
    targets = random_reachable_targets(rng, n)[0]
    ori = np.hstack([rng.normal(size=(n, 3)), rng.normal(size=(n, 3))])
    hand = targets + rng.normal(scale=0.1, size=(n, 3))
    weights = np.column_stack(
        [np.ones(n), rng.uniform(0, 2, n), np.ones(n), rng.uniform(0, 2, n), rng.uniform(0, 1, n)]
    )
    weights[::4, 1] = 0.0
    weights[1::4, 3] = 0.0
    task = make_task(
        CHAIN,
        targets,
        tool=tool,
        weights=weights,
        orientation=ori,
        hand_target=hand,
        rest=CHAIN.random_configurations(rng, n),
    )
    _assert_same(task, _starts(rng, n))


@pytest.mark.parametrize(
    "gains",
    [
        FieldGains(polar=False),
        FieldGains(normalized=False, polar=False),
        FieldGains(admittance=(1.0, 0.5, 2.0, 1.0, 0.7)),
    ],
)
def test_kernel_matches_numpy_other_gains(gains):
    rng = np.random.default_rng(106)
    targets = random_reachable_targets(rng, 20)[0]
    params = PMPParams(gains=gains, max_ds=0.25, samples=30)
    _assert_same(make_task(CHAIN, targets), HOME, params)


def test_relax_task_uses_the_kernel_by_default_and_both_paths_on_request():
    targets = random_reachable_targets(np.random.default_rng(107), 5)[0]
    task = make_task(CHAIN, targets)
    default = relax_task(CHAIN, HOME, task)
    ref = relax_task(CHAIN, HOME, task, compiled=False)
    jit = relax_task(CHAIN, HOME, task, compiled=True)
    np.testing.assert_array_equal(default.q, jit.q)
    np.testing.assert_allclose(jit.q, ref.q, rtol=0, atol=TOL)
    # Read-only or broadcast inputs (e.g. np.broadcast_to) do not make the kernel compile again.
    before = len(_kernel.relax_batch.signatures)
    relax_task(CHAIN, np.broadcast_to(HOME, (5, 5)), task)
    assert len(_kernel.relax_batch.signatures) == before

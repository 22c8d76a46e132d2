"""The PMP relaxation q̇ = Γ(t) A_int Jᵀ F (17.3–17.6), batched over many tasks.

With ds = Γ(t) dt (see :mod:`gnosys_drake.pmp.tbg`) the terminal-attractor ODE (17.6) is the
gradient flow dq/ds = A_int T(q) over s ∈ [0, S], S = ln(α/(α − 1)), and x(t) = ∫ J q̇ (17.4–17.5)
follows. We integrate that flow with the *linearly implicit* Euler step

    (I + h A_int H) Δq = h A_int T,     H = Σ wₖ Kₖ JₖᵀJₖ (the fields' Gauss-Newton stiffness),

which is stable for any stiffness and step h, so the steps can be long where Γ is large (just
before τ) and the equilibrium is the same as the continuous flow's. The joint-limit soft stop
(field 3) then acts on the step, and a discrete guard keeps any one step from covering more than
half the distance left to a limit, so joints stay strictly inside their limits at every sample.

The samples sit at times t that the TBG prescribes: a uniform grid in t (for tracking and plots)
merged with a grid uniform in s (for accuracy where Γ is large). By t = τ the flow has run its
whole relaxation time S; for t > τ, Γ = 0 and nothing moves, so the motion ends at τ, not later.

Two implementations give the same numbers (to rounding, tests/test_pmp_kernel.py):
:func:`relax_task_numpy`, the numpy reference (vectorized over tasks, one Python loop over the
steps), and :func:`relax_task_compiled`, the numba kernel of :mod:`._kernel` (the whole step loop
for all tasks in one compiled call), which :func:`relax_task` uses whenever numba is available.

Termination (EQUATIONS.md §1): (a) **reached**, ‖x_T − x‖ ≤ tolerance; or (b) **out of reach**,
Jᵀ F → 0 while F ≠ 0: the residual x_T − x is then the direction and distance from the closest
reachable point to the target — what a planner needs to choose a tool of the right length.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from . import _kernel
from .force_fields import FieldGains, Task, composite_field, make_task
from .kinematics import SerialChain
from .tbg import TimeBaseGenerator

RELAXING, REACHED, OUT_OF_REACH = 0, 1, 2
STATUS_NAMES = {RELAXING: "relaxing", REACHED: "reached", OUT_OF_REACH: "out_of_reach"}


@dataclass(frozen=True)
class PMPParams:
    """Everything that sets a relaxation's numbers (reasons in docs/decisions.md, "PMP").

    ``tbg`` the time base (τ, α); ``gains`` the fields' stiffnesses and admittance; ``max_ds`` the
    longest implicit step in relaxation time s; ``samples`` the uniform time samples over [0, τ];
    ``tolerance`` (m) below which a target counts as reached; ``limit_guard`` the largest share of
    the distance to a limit one step may cover.
    """

    tbg: TimeBaseGenerator = field(default_factory=TimeBaseGenerator)
    gains: FieldGains = field(default_factory=FieldGains)
    max_ds: float = 0.5
    samples: int = 20
    tolerance: float = 1e-3
    limit_guard: float = 0.5

    def schedule(self) -> tuple[np.ndarray, np.ndarray]:
        """The sample times t₀ = 0 < … < t_K = τ and their relaxation times s(t)."""
        tbg = self.tbg
        S = tbg.total_relaxation
        s_uniform = np.linspace(0.0, S, int(np.ceil(S / self.max_ds)) + 1)
        t_uniform = np.linspace(0.0, tbg.tau, self.samples + 1)
        s_all = np.concatenate([s_uniform, tbg.relaxation_time(t_uniform)])
        t_all = np.concatenate([tbg.time_of_relaxation(s_uniform), t_uniform])
        order = np.argsort(s_all, kind="stable")
        s_all, t_all = s_all[order], t_all[order]
        keep = np.concatenate([[True], np.diff(s_all) > 1e-9])
        s_all, t_all = s_all[keep], t_all[keep]
        t_all[0], t_all[-1], s_all[-1] = 0.0, tbg.tau, S
        return t_all, s_all


class Trajectory(NamedTuple):
    """A relaxation's unfolding: ``t`` (K,) times from the motion's start, ``q`` (K,N,n) joint
    angles and ``x`` (K,N,3) controlled points at those times."""

    t: np.ndarray
    q: np.ndarray
    x: np.ndarray

    def velocities(self) -> np.ndarray:
        """Joint speeds q̇ (K,N,n) at the samples (second-order finite differences in t)."""
        return np.gradient(self.q, self.t, axis=0)


@dataclass
class RelaxResult:
    """The end of N relaxations (always batched; index ``[k]`` via :meth:`item`).

    ``q`` (N,n) final joints, ``point`` (N,3) final controlled point, ``residual`` (N,3) x_T − x,
    ``distance`` (N,) its length, ``status`` (N,) REACHED / OUT_OF_REACH, ``torque_norm`` (N,)
    ‖Jᵀ F‖ at the end (→ 0 at an equilibrium of case b), ``trajectory`` when recorded.
    """

    q: np.ndarray
    point: np.ndarray
    residual: np.ndarray
    distance: np.ndarray
    status: np.ndarray
    torque_norm: np.ndarray
    trajectory: Trajectory | None = None
    start: np.ndarray | None = None

    @property
    def reached(self) -> np.ndarray:
        return self.status == REACHED

    def item(self, k: int) -> "RelaxResult":
        tr = self.trajectory
        return RelaxResult(
            self.q[k : k + 1],
            self.point[k : k + 1],
            self.residual[k : k + 1],
            self.distance[k : k + 1],
            self.status[k : k + 1],
            self.torque_norm[k : k + 1],
            None if tr is None else Trajectory(tr.t, tr.q[:, k : k + 1], tr.x[:, k : k + 1]),
        )


def damping(ev, gains: FieldGains) -> np.ndarray:
    """μ(e) = μ₀ + c‖e‖², per task (N,1,1): the normalised admittance's floor grows with the square
    of the remaining target error (Levenberg-Marquardt style), so a target far beyond reach (case b)
    relaxes like the passive Jᵀ F flow and settles where Jᵀ F → 0, while a target being reached
    converges at the full unit rate once it is near."""
    e2 = np.sum((ev.force / gains.k_target) ** 2, axis=1)
    return (gains.damping + gains.damping_growth * e2)[:, None, None]


def admitted_motion(q, ev, task: Task, gains: FieldGains, c_stiff: float, c_adm: float) -> np.ndarray:
    """Solve (c_stiff·GHG + c_adm·D) v = G T for the joint motion v = G·(…)⁻¹·G T.

    D = diag(1/aᵢ) (the inverse per-joint admittance), H the fields' stiffness, T their torque.
    G = diag(gᵢ) is the joint-limit soft stop (field 3): gᵢ = d/m for a joint moving toward a limit
    closer than the margin m (blended by the field's weight), else 1. A stopped joint's share is
    taken up by the other joints, since the system is solved with the stop in place.

    - normalized admittance, flow:   c_stiff = 1,       c_adm = μ      → dq/ds
    - normalized, exponential step:  c_stiff = 1/f,     c_adm = μ/f    → Δq, f = 1 − e^{−h}
    - constant A_int, flow:          c_stiff = 0,       c_adm = 1      → dq/ds = A T
    - constant A_int, implicit step: c_stiff = 1,       c_adm = 1/h    → Δq
    """
    n = q.shape[1]
    D = np.diag(1.0 / gains.admittance_array(n))
    c_adm = np.broadcast_to(np.asarray(c_adm, dtype=float).reshape(-1, 1, 1), (q.shape[0], 1, 1))
    T, H = ev.torque, ev.stiffness
    M = c_stiff * H + c_adm * D
    v = np.linalg.solve(M, T[..., None])[..., 0]
    wl = np.clip(task.weights[:, 2, None], 0.0, 1.0)
    room = np.where(v > 0.0, task.upper - q, q - task.lower)
    g = 1.0 - wl * (1.0 - np.clip(room / gains.limit_margin, 0.0, 1.0))
    stopped = np.any(g < 1.0, axis=1)
    if np.any(stopped):
        gs = g[stopped]
        Ms = c_stiff * gs[:, :, None] * H[stopped] * gs[:, None, :] + c_adm[stopped] * D
        vs = gs * np.linalg.solve(Ms, (gs * T[stopped])[..., None])[..., 0]
        v[stopped] = vs
    return v


def _step(chain, q, task, gains, h, guard) -> np.ndarray:
    ev = composite_field(chain, q, task, gains)
    if gains.normalized:
        # Exponential Euler: for the unit-rate linear flow ė = −e it is exact (e ← e·e^{−h}), so
        # the samples follow the TBG's minimum-jerk profile whatever the step length.
        f = -np.expm1(-h)
        dq = admitted_motion(q, ev, task, gains, 1.0 / f, damping(ev, gains) / f)
    else:
        dq = admitted_motion(q, ev, task, gains, 1.0, 1.0 / h)
    # Discrete guard of the soft stop: no step covers more than `guard` of the distance left.
    on = task.weights[:, 2, None] > 0.0
    room = np.where(dq > 0.0, task.upper - q, q - task.lower)
    dq = np.where(on, np.sign(dq) * np.minimum(np.abs(dq), guard * np.maximum(room, 0.0)), dq)
    return q + dq


def relax_task(
    chain: SerialChain,
    q0,
    task: Task,
    params: PMPParams = PMPParams(),
    record: bool = False,
    compiled: bool | None = None,
) -> RelaxResult:
    """Relax a prepared batched :class:`Task` from ``q0`` ((n,) or (N,n)) over one TBG period.

    ``compiled`` chooses the implementation: the numba kernel (:mod:`._kernel`, the default when
    numba is available) or the numpy reference :func:`relax_task_numpy`; both give the same
    trajectories to rounding (tests/test_pmp_kernel.py)."""
    use_kernel = _kernel.HAVE_NUMBA if compiled is None else bool(compiled)
    if use_kernel:
        return relax_task_compiled(chain, q0, task, params, record)
    return relax_task_numpy(chain, q0, task, params, record)


def relax_task_numpy(
    chain: SerialChain, q0, task: Task, params: PMPParams = PMPParams(), record: bool = False
) -> RelaxResult:
    """The numpy reference of :func:`relax_task` (vectorized over tasks, Python over steps)."""
    N = task.size
    q = np.array(np.broadcast_to(np.asarray(q0, dtype=float), (N, chain.n)))
    gains = params.gains
    t, s = _schedule(params)
    qs = [q] if record else None
    for h in np.diff(s):
        q = _step(chain, q, task, gains, h, params.limit_guard)
        if record:
            qs.append(q)
    ev = composite_field(chain, q, task, gains)
    residual = task.target - ev.state.point
    distance = np.linalg.norm(residual, axis=1)
    status = np.where(distance <= params.tolerance, REACHED, OUT_OF_REACH)
    J = ev.state.jacobian()
    torque_norm = np.linalg.norm(np.einsum("nkj,nk->nj", J, ev.force), axis=1)
    traj = None
    if record:
        Q = np.stack(qs)
        X = chain.state(Q.reshape(-1, chain.n), np.repeat(task.tip[None], len(t), 0).reshape(-1, 3)).point
        traj = Trajectory(t=t.copy(), q=Q, x=X.reshape(len(t), N, 3))
    return RelaxResult(q, ev.state.point, residual, distance, status, torque_norm, traj)


def _schedule(params: PMPParams) -> tuple[np.ndarray, np.ndarray]:
    """``params.schedule()``, cached per (hashable) params: it costs ≈ 0.5 ms of numpy (Newton on
    the quintic), more than a whole compiled relaxation. The arrays are read-only."""
    try:
        return _schedule_cached(params)
    except TypeError:  # unhashable params (e.g. a list admittance): compute afresh
        return params.schedule()


@lru_cache(maxsize=64)
def _schedule_cached(params: PMPParams) -> tuple[np.ndarray, np.ndarray]:
    t, s = params.schedule()
    t.setflags(write=False)
    s.setflags(write=False)
    return t, s


@lru_cache(maxsize=64)
def _gains_vector(gains: FieldGains, n: int) -> tuple[np.ndarray, np.ndarray]:
    g = np.empty(_kernel.N_GAINS)
    g[_kernel.G_K_TARGET] = gains.k_target
    g[_kernel.G_K_ORI] = gains.k_orientation
    g[_kernel.G_K_POST] = gains.k_posture
    g[_kernel.G_K_HAND] = gains.k_hand
    g[_kernel.G_DAMPING] = gains.damping
    g[_kernel.G_GROWTH] = gains.damping_growth
    g[_kernel.G_MARGIN] = gains.limit_margin
    return g, np.ascontiguousarray(gains.admittance_array(n))


def _chain_arrays(chain: SerialChain):
    """The chain's constants as contiguous float arrays for the kernel (cached on the chain)."""
    arrays = chain.__dict__.get("_kernel_arrays")
    if arrays is None:
        arrays = (
            np.ascontiguousarray(chain.joint_rotations),
            np.ascontiguousarray(chain.joint_origins),
            np.ascontiguousarray(chain.X_last_tcp[:3, :3]),
            np.ascontiguousarray(chain.X_last_tcp[:3, 3]),
            np.ascontiguousarray(chain.lower),
            np.ascontiguousarray(chain.upper),
        )
        chain.__dict__["_kernel_arrays"] = arrays
    return arrays


def _c(a) -> np.ndarray:
    """A C-contiguous, writeable float array: numba types read-only arrays (e.g. from
    ``np.broadcast_to``) separately, and each new type would compile the kernel again."""
    a = np.ascontiguousarray(a, dtype=float)
    return a if a.flags.writeable else a.copy()


def relax_task_compiled(
    chain: SerialChain, q0, task: Task, params: PMPParams = PMPParams(), record: bool = False
) -> RelaxResult:
    """:func:`relax_task` by the compiled kernel: the whole batch in one call, no Python per step."""
    N, n = task.size, chain.n
    q0 = _c(np.broadcast_to(np.asarray(q0, dtype=float), (N, n)))
    t, s = _schedule(params)
    hs = _c(np.diff(s))
    R0, p0, Xr, Xp, lo_chain, hi_chain = _chain_arrays(chain)
    lo = lo_chain if task.lower is None else _c(task.lower)
    hi = hi_chain if task.upper is None else _c(task.upper)
    try:
        gains_v, adm = _gains_vector(params.gains, n)
    except TypeError:  # unhashable gains
        gains_v, adm = _gains_vector.__wrapped__(params.gains, n)
    K = len(t)
    Q = np.empty((K, N, n)) if record else np.empty((0, N, n))
    X = np.empty((K, N, 3)) if record else np.empty((0, N, 3))
    q = np.empty((N, n))
    point = np.empty((N, 3))
    torque_norm = np.empty(N)
    _kernel.relax_batch(
        q0,
        hs,
        _c(task.target),
        _c(task.tip),
        _c(task.weights),
        _c(task.axis),
        _c(task.direction),
        _c(task.hand_target),
        _c(task.rest),
        lo,
        hi,
        R0,
        p0,
        Xr,
        Xp,
        gains_v,
        adm,
        bool(params.gains.normalized),
        bool(params.gains.polar),
        float(params.limit_guard),
        bool(record),
        Q,
        X,
        q,
        point,
        torque_norm,
    )
    residual = task.target - point
    distance = np.linalg.norm(residual, axis=1)
    status = np.where(distance <= params.tolerance, REACHED, OUT_OF_REACH)
    traj = Trajectory(t=t.copy(), q=Q, x=X) if record else None
    return RelaxResult(q, point, residual, distance, status, torque_norm, traj)


def relax(
    chain: SerialChain,
    q0,
    target,
    *,
    tool=None,
    weights=None,
    orientation=None,
    hand_target=None,
    rest=None,
    params: PMPParams = PMPParams(),
    record: bool = False,
) -> RelaxResult:
    """Relax N tasks at once, vectorized (17.6): many targets, or one target with many tools.

    ``q0`` (n,) or (N,n) start; ``target`` (3,) or (N,3); ``tool`` None, a :class:`Tool`, or tip
    offsets in the TCP frame (3,)/(N,3); other fields as in :func:`make_task`. Returns a batched
    :class:`RelaxResult` (N ≥ 1); ``record=True`` keeps the whole trajectory.
    """
    q0 = np.asarray(q0, dtype=float)
    task = make_task(
        chain,
        target,
        tool=tool,
        weights=weights,
        orientation=orientation,
        hand_target=hand_target,
        rest=rest,
        batch=q0.shape[0] if q0.ndim == 2 else None,
    )
    return relax_task(chain, q0, task, params, record)


def reach(
    chain: SerialChain,
    q0,
    target,
    *,
    retry_from=(),
    params: PMPParams = PMPParams(),
    record: bool = False,
    **fields,
) -> RelaxResult:
    """:func:`relax` from ``q0``; the tasks that end short of their target are relaxed again, as one
    batch, from each posture in ``retry_from`` in turn (e.g. ``katana.HOME_FOLDED``), keeping the
    closer end. ``result.start`` says which start each task's final posture came from (a retried
    reach begins at that start, not at ``q0``: the planner imagines it from there). Keywords as
    for :func:`relax` (``tool``, ``weights``, ``orientation``, ``hand_target``, ``rest``)."""
    q0 = np.asarray(q0, dtype=float)
    task = make_task(chain, target, batch=q0.shape[0] if q0.ndim == 2 else None, **fields)
    res = relax_task(chain, q0, task, params, record)
    res.start = np.array(np.broadcast_to(q0, res.q.shape))
    for q_retry in retry_from:
        todo = np.flatnonzero(~res.reached)
        if todo.size == 0:
            break
        sub = relax_task(chain, np.asarray(q_retry, dtype=float), task.take(todo), params, record)
        better = sub.distance < res.distance[todo]
        idx = todo[better]
        for name in ("q", "point", "residual", "distance", "status", "torque_norm"):
            getattr(res, name)[idx] = getattr(sub, name)[better]
        res.start[idx] = q_retry
        if record:
            res.trajectory.q[:, idx] = sub.trajectory.q[:, better]
            res.trajectory.x[:, idx] = sub.trajectory.x[:, better]
    return res


def joint_trajectory(chain: SerialChain, q0, target, **kwargs) -> Trajectory:
    """The whole joint trajectory (times t from the motion's start, q(t)) of one relaxation, for a
    PD-driven arm to track as it unfolds: ``t`` (K,), ``q`` (K,n), ``x`` (K,3). Same keywords as
    :func:`relax` (``tool``, ``weights``, ``orientation``, ``hand_target``, ``rest``, ``params``)."""
    res = relax(chain, np.asarray(q0, dtype=float), target, record=True, **kwargs)
    tr = res.trajectory
    return Trajectory(tr.t, tr.q[:, 0], tr.x[:, 0])

"""Compiled (numba) kernel of the whole PMP relaxation, the same numbers as the numpy reference.

:func:`gnosys_drake.pmp.relaxation.relax_task` spends its time in numpy call overhead (≈ 43 steps ×
≈ 25 small array operations per step), not arithmetic. This module writes the same relaxation —
FK and Jacobians of the serial chain (:mod:`.kinematics`), the composite field
(:func:`.force_fields.composite_field`, with the polar target error), the normalised admittance and
the joint-limit soft stop (:func:`.relaxation.admitted_motion`), the exponential-Euler step and its
discrete limit guard (:func:`.relaxation._step`) — as scalar loops over one task, compiled once by
numba, and runs a whole batch of tasks in one call with no Python per step.

The formulas follow the numpy reference term by term (same order of operations where it matters);
the only intended difference is the linear solver (a Cholesky factorisation of the symmetric
positive-definite c·H + μ·D instead of LAPACK's LU), so trajectories agree to rounding
(``tests/test_pmp_kernel.py`` checks 1e-9). ``fastmath`` is off.

Why one long function: numba reference-counts every array variable, with an atomic increment and
decrement each time an array is passed to (even an inlined) helper; measured with ``perf``, those
were 41 % of the kernel's time when FK, fields and solver were helpers taking buffers. So the step
loop is written out in :func:`relax_batch` itself over buffers allocated once, and the only helpers
take and return scalars.

``cache=True`` writes the machine code under ``__pycache__`` (git-ignored), so only the first process
after a change compiles (a few seconds); later ones load it. Without numba (or with
``GNOSYS_NO_NUMBA=1``) :data:`HAVE_NUMBA` is False and the relaxation uses the numpy reference.
"""

from __future__ import annotations

import math
import os

import numpy as np

try:  # numba is a declared dependency, but the layer stays correct (numpy path) without it
    if os.environ.get("GNOSYS_NO_NUMBA"):
        raise ImportError("disabled by GNOSYS_NO_NUMBA")
    import numba as _numba

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - only where numba is missing or disabled
    _numba = None
    HAVE_NUMBA = False


def _njit(func):
    if HAVE_NUMBA:
        return _numba.njit(cache=True, nogil=True, fastmath=False)(func)
    return func


def _njit_inline(func):
    """A scalar helper (no array arguments), inlined into its caller."""
    if HAVE_NUMBA:
        return _numba.njit(cache=True, nogil=True, fastmath=False, inline="always")(func)
    return func


# Layout of the ``gains`` vector passed to the kernel (see FieldGains).
G_K_TARGET, G_K_ORI, G_K_POST, G_K_HAND, G_DAMPING, G_GROWTH, G_MARGIN = range(7)
N_GAINS = 7

TWO_PI = 2.0 * math.pi


@_njit_inline
def _wrap(a):
    """(a + π) mod 2π − π with Python's (and numpy's) floor-mod: the same number, but the costly
    fmod is skipped when a + π already lies in [0, 2π) (then the mod is the identity)."""
    x = a + math.pi
    if not (x >= 0.0 and x < TWO_PI):
        x = x % TWO_PI
    return x - math.pi


@_njit_inline
def _pan_branch(d, pan, pan_lo, pan_hi):
    """The branch-choice loop of force_fields.polar_error for one angle difference d."""
    ok = pan + d >= pan_lo and pan + d <= pan_hi
    for shift in (-TWO_PI, TWO_PI):
        alt = d + shift
        alt_ok = pan + alt >= pan_lo and pan + alt <= pan_hi
        if (not ok) and alt_ok:
            d = alt
        ok = ok or alt_ok
    return d, ok


@_njit_inline
def _polar_error(x0, x1, x2, r_t, phi_t, z_t, pan, pan_lo, pan_hi):
    """force_fields.polar_error for one task; (r_t, phi_t, z_t) the target in cylindrical form."""
    r = math.hypot(x0, x1)
    phi = math.atan2(x1, x0)
    back = abs(_wrap(phi - pan)) > 0.5 * math.pi
    theta = phi + math.pi if back else phi
    theta = pan + _wrap(theta - pan)
    rho = -r if back else r
    d_fwd, ok_fwd = _pan_branch(_wrap(phi_t - theta), pan, pan_lo, pan_hi)
    d_back, ok_back = _pan_branch(_wrap((phi_t + math.pi) - theta), pan, pan_lo, pan_hi)
    use_back = (not ok_fwd) and ok_back
    dtheta = d_back if use_back else d_fwd
    rho_t = -r_t if use_back else r_t
    ct = math.cos(theta)
    st = math.sin(theta)
    a = rho_t - rho
    b = rho * dtheta
    return a * ct + b * (-st) + 0.0, a * st + b * ct + 0.0, z_t - x2


@_njit
def relax_batch(
    q0,
    hs,
    target,
    tip,
    weights,
    axis,
    direction,
    hand_t,
    rest,
    lo,
    hi,
    R0,
    p0,
    Xr,
    Xp,
    gains,
    admittance,
    normalized,
    polar,
    guard,
    record,
    Q,
    X,
    q_out,
    point_out,
    torque_norm_out,
):
    """Relax N tasks over the steps ``hs`` (relaxation-time increments), one task after another.

    Inputs are the batched :class:`~.force_fields.Task` arrays, the chain's joint origins (R0, p0)
    and TCP transform (Xr, Xp), the gains vector (layout ``G_*``) and per-joint admittance.
    Outputs (preallocated): ``q_out`` (N,n) final joints, ``point_out`` (N,3) final controlled
    point, ``torque_norm_out`` (N,) ‖Jᵀ F‖ at the end; with ``record``, ``Q`` (K,N,n) and
    ``X`` (K,N,3) the samples (K = len(hs) + 1).

    Each step is, in order: FK (SerialChain.state), target force (polar_error or x_T − x), the
    composite field's torque T and stiffness H (composite_field), μ(e) (damping), the solve of
    (c·GHG + c_adm·D) v = G T with the joint-limit soft stop G (admitted_motion, by Cholesky), the
    discrete limit guard and q ← q + Δq (_step).
    """
    N, n = q0.shape
    K1 = hs.shape[0]
    inv_adm = np.empty(n)
    for i in range(n):
        inv_adm[i] = 1.0 / admittance[i]
    # per-step coefficient (same for every task): f = 1 − e^{−h} (exponential Euler) or h
    coef = np.empty(K1)
    for k in range(K1):
        if normalized:
            coef[k] = -math.expm1(-hs[k])
        else:
            coef[k] = hs[k]
    kt = gains[G_K_TARGET]
    ko = gains[G_K_ORI]
    kpost = gains[G_K_POST]
    kh = gains[G_K_HAND]
    margin = gains[G_MARGIN]
    pan_lo = lo[0]
    pan_hi = hi[0]
    # buffers, allocated once
    axes = np.empty((n, 3))
    origins = np.empty((n, 3))
    R = np.empty((3, 3))
    M = np.empty((3, 3))
    R_tcp = np.empty((3, 3))
    p = np.empty(3)
    p_tcp = np.empty(3)
    point = np.empty(3)
    u = np.empty(3)
    J = np.empty((3, n))
    Jh = np.empty((3, n))
    PJ = np.empty((3, n))
    F = np.empty(3)
    T = np.empty(n)
    H = np.empty((n, n))
    A = np.empty((n, n))
    L = np.zeros((n, n))
    rhs = np.empty(n)
    v = np.empty(n)
    g = np.empty(n)
    q = np.empty(n)
    for m in range(N):
        for i in range(n):
            q[i] = q0[m, i]
        wt = weights[m, 0]
        wo = weights[m, 1]
        wl_raw = weights[m, 2]
        wp = weights[m, 3]
        wh = weights[m, 4]
        wl = min(max(wl_raw, 0.0), 1.0)
        limits_on = wl_raw > 0.0
        t0 = target[m, 0]
        t1 = target[m, 1]
        t2 = target[m, 2]
        r_t = math.hypot(t0, t1)
        phi_t = math.atan2(t1, t0)
        if record:
            for i in range(n):
                Q[0, m, i] = q[i]
        for k in range(K1 + 1):  # K1 steps, then (k == K1) the evaluation at the end
            # ---- FK: joint frames, TCP and controlled point ----
            for a in range(3):
                p[a] = 0.0
                for b in range(3):
                    R[a, b] = 1.0 if a == b else 0.0
            for i in range(n):
                for a in range(3):
                    acc = 0.0
                    for b in range(3):
                        acc += R[a, b] * p0[i, b]
                    p[a] = p[a] + acc
                for a in range(3):
                    for b in range(3):
                        acc = 0.0
                        for c in range(3):
                            acc += R[a, c] * R0[i, c, b]
                        M[a, b] = acc
                for a in range(3):
                    axes[i, a] = M[a, 2]
                    origins[i, a] = p[a]
                ci = math.cos(q[i])
                si = math.sin(q[i])
                for a in range(3):
                    m0 = M[a, 0]
                    m1 = M[a, 1]
                    R[a, 0] = m0 * ci + m1 * si
                    R[a, 1] = -m0 * si + m1 * ci
                    R[a, 2] = M[a, 2]
            for a in range(3):
                acc_p = 0.0
                for b in range(3):
                    acc = 0.0
                    for c in range(3):
                        acc += R[a, c] * Xr[c, b]
                    R_tcp[a, b] = acc
                    acc_p += R[a, b] * Xp[b]
                p_tcp[a] = p[a] + acc_p
            for a in range(3):
                acc = 0.0
                for b in range(3):
                    acc += R_tcp[a, b] * tip[m, b]
                point[a] = p_tcp[a] + acc
            if record:
                for a in range(3):
                    X[k, m, a] = point[a]
            # ---- position Jacobian of the controlled point: zᵢ × (x − oᵢ) ----
            for i in range(n):
                dx = point[0] - origins[i, 0]
                dy = point[1] - origins[i, 1]
                dz = point[2] - origins[i, 2]
                J[0, i] = axes[i, 1] * dz - axes[i, 2] * dy
                J[1, i] = axes[i, 2] * dx - axes[i, 0] * dz
                J[2, i] = axes[i, 0] * dy - axes[i, 1] * dx
            # ---- 1. target field F (17.1) ----
            if polar:
                e0, e1, e2 = _polar_error(point[0], point[1], point[2], r_t, phi_t, t2, q[0], pan_lo, pan_hi)
                F[0] = kt * e0
                F[1] = kt * e1
                F[2] = kt * e2
            else:
                F[0] = kt * (t0 - point[0])
                F[1] = kt * (t1 - point[1])
                F[2] = kt * (t2 - point[2])
            if k == K1:
                break
            # T = w Jᵀ F (17.2), H = w k JᵀJ
            wk = wt * kt
            for i in range(n):
                T[i] = wt * (J[0, i] * F[0] + J[1, i] * F[1] + J[2, i] * F[2])
                for j in range(i, n):  # symmetric: the mirrored products are the same numbers
                    hij = wk * (J[0, i] * J[0, j] + J[1, i] * J[1, j] + J[2, i] * J[2, j])
                    H[i, j] = hij
                    H[j, i] = hij
            # ---- 2. wrist orientation: M = k (R u × d) through J_ωᵀ ----
            if wo != 0.0:
                for a in range(3):
                    acc = 0.0
                    for b in range(3):
                        acc += R_tcp[a, b] * axis[m, b]
                    u[a] = acc
                d0 = direction[m, 0]
                d1 = direction[m, 1]
                d2 = direction[m, 2]
                Mx = ko * (u[1] * d2 - u[2] * d1)
                My = ko * (u[2] * d0 - u[0] * d2)
                Mz = ko * (u[0] * d1 - u[1] * d0)
                for j in range(n):  # PJ = (I − u uᵀ) J_ω
                    for a in range(3):
                        acc = 0.0
                        for b in range(3):
                            pab = (1.0 if a == b else 0.0) - u[a] * u[b]
                            acc += pab * axes[j, b]
                        PJ[a, j] = acc
                wko = wo * ko
                for i in range(n):
                    T[i] = T[i] + wo * (axes[i, 0] * Mx + axes[i, 1] * My + axes[i, 2] * Mz)
                    for j in range(n):
                        acc = 0.0
                        for a in range(3):
                            acc += axes[i, a] * PJ[a, j]
                        H[i, j] = H[i, j] + wko * acc
            # ---- 4. posture ----
            if wp != 0.0:
                kq = wp * kpost
                for i in range(n):
                    T[i] = T[i] + kq * (rest[m, i] - q[i])
                    H[i, i] = H[i, i] + kq
            # ---- 5. hand field at the TCP ----
            if wh != 0.0:
                for i in range(n):
                    dx = p_tcp[0] - origins[i, 0]
                    dy = p_tcp[1] - origins[i, 1]
                    dz = p_tcp[2] - origins[i, 2]
                    Jh[0, i] = axes[i, 1] * dz - axes[i, 2] * dy
                    Jh[1, i] = axes[i, 2] * dx - axes[i, 0] * dz
                    Jh[2, i] = axes[i, 0] * dy - axes[i, 1] * dx
                f0 = kh * (hand_t[m, 0] - p_tcp[0])
                f1 = kh * (hand_t[m, 1] - p_tcp[1])
                f2 = kh * (hand_t[m, 2] - p_tcp[2])
                whk = wh * kh
                for i in range(n):
                    T[i] = T[i] + wh * (Jh[0, i] * f0 + Jh[1, i] * f1 + Jh[2, i] * f2)
                    for j in range(i, n):
                        acc = Jh[0, i] * Jh[0, j] + Jh[1, i] * Jh[1, j] + Jh[2, i] * Jh[2, j]
                        H[i, j] = H[i, j] + whk * acc
                        if j != i:
                            H[j, i] = H[j, i] + whk * acc
            # ---- admittance: coefficients of (c_stiff·GHG + c_adm·D) ----
            if normalized:
                f = coef[k]
                e2s = 0.0
                for a in range(3):
                    e = F[a] / kt
                    e2s += e * e
                mu = gains[G_DAMPING] + gains[G_GROWTH] * e2s
                c_stiff = 1.0 / f
                c_adm = mu / f
            else:
                c_stiff = 1.0
                c_adm = 1.0 / coef[k]
            # pass 0 solves with G = I (bitwise the ungated system); pass 1, only if the soft stop
            # acts on some joint, solves again with G in place and sets v = G·(…)⁻¹·G T.
            for i in range(n):
                g[i] = 1.0
            for solve_pass in range(2):
                for i in range(n):
                    for j in range(n):
                        A[i, j] = c_stiff * g[i] * H[i, j] * g[j]
                    A[i, i] = A[i, i] + c_adm * inv_adm[i]
                    rhs[i] = g[i] * T[i]
                # Cholesky A = L Lᵀ (A is symmetric positive definite), then L y = rhs, Lᵀ v = y
                for i in range(n):
                    for j in range(i + 1):
                        acc = A[i, j]
                        for c in range(j):
                            acc -= L[i, c] * L[j, c]
                        if i == j:
                            L[i, i] = math.sqrt(acc)
                        else:
                            L[i, j] = acc / L[j, j]
                for i in range(n):
                    acc = rhs[i]
                    for c in range(i):
                        acc -= L[i, c] * v[c]
                    v[i] = acc / L[i, i]
                for i in range(n - 1, -1, -1):
                    acc = v[i]
                    for c in range(i + 1, n):
                        acc -= L[c, i] * v[c]
                    v[i] = acc / L[i, i]
                if solve_pass == 1:
                    for i in range(n):
                        v[i] = g[i] * v[i]
                    break
                stopped = False
                for i in range(n):
                    room = hi[i] - q[i] if v[i] > 0.0 else q[i] - lo[i]
                    g[i] = 1.0 - wl * (1.0 - min(max(room / margin, 0.0), 1.0))
                    if g[i] < 1.0:
                        stopped = True
                if not stopped:
                    break
            # ---- discrete guard of the soft stop, and the step ----
            for i in range(n):
                dq = v[i]
                if limits_on:
                    room = hi[i] - q[i] if dq > 0.0 else q[i] - lo[i]
                    mag = min(abs(dq), guard * max(room, 0.0))
                    if dq > 0.0:
                        dq = mag
                    elif dq < 0.0:
                        dq = -mag
                    else:
                        dq = 0.0 * mag
                q[i] = q[i] + dq
            if record:
                for i in range(n):
                    Q[k + 1, m, i] = q[i]
        # the end: final joints, controlled point and ‖Jᵀ F‖ (case b: → 0 while F ≠ 0)
        tn = 0.0
        for i in range(n):
            q_out[m, i] = q[i]
            acc = J[0, i] * F[0] + J[1, i] * F[1] + J[2, i] * F[2]
            tn += acc * acc
        torque_norm_out[m] = math.sqrt(tn)
        for a in range(3):
            point_out[m, a] = point[a]

"""Value fields on a sensorimotor map: how a goal drives the SMS (equations 17.16–17.20).

* 17.19 — reward of a spatial goal G: R_i = exp(−‖s_i − G‖² / 2σ_R²) / Z, Σ_i R_i = 1
  (:func:`goal_reward`);
* 17.17/17.18 — R = DP + Q_1 + … + Q_n, a default plan plus learnt fields (:func:`compose_reward`);
* 17.16 — τ_v v̇_i = −v_i + R_i + γ max_j (W_ij v_j), stepped by 17.15 (:func:`value_step`);
* 17.20 — its fixed point v*_i = R_i + γ max_j (W_ij v_j) (:func:`solve_value_field`), the
  quasi-stationary field the chapter lets "move quickly to its fixed point";
* the greedy path k_i = argmax_j W_ij v_j of 17.14 (:func:`extract_path`).

The graph is the map's neighbour table (``neighbors[i, k]``, −1 = empty, ``weights[i, k]`` =
W_i,neighbors[i,k]), used as it is: no conversion per solve.

Solving 17.20 exactly and fast
------------------------------
17.20 is the Bellman equation of a deterministic discounted decision problem: v*_i is the
best discounted reward sum Σ_t (Π γW) R over walks from i. For R ≥ 0 (every reward of the
chapter), :func:`solve_value_field` uses label correcting in best-first order, i.e. Dijkstra
run backwards from the rewarded neurons with a max-heap: labels L_i start at R_i (the value of
staying nowhere, a lower bound), the neuron of largest label is expanded and offers each
neighbour i the value R_i + γ W_ij L_j of stepping to it; a neighbour whose label rises is
pushed again. Every label is the value of a finite walk, so L ≤ v*; at the end no edge can
raise any label, so L ≥ T(L) for the (monotone, γ-contracting) Bellman operator T, whence
L ≥ Tⁿ(L) → v*. Hence L = v* up to float rounding (tested: residual of 17.20 < 1e-12).
Far from the reward the offered value γ W L_j is below L_j and each neuron is expanded once,
exactly as in Dijkstra; only near the reward peak, where two neighbours lift each other
(v_a = R_a + γW v_b, v_b = R_b + γW v_a), are a few neurons expanded again — geometrically
fewer each round. Cost O(E log N), measured within Dijkstra's time on the spatial map
(benchmarks/sms.py). For rewards with negative entries (a penalty field Q) the lower-bound
argument fails, and the solver falls back to Gauss–Seidel value iteration run until the
largest change is below 1e-15 of the field's scale (contraction γ per sweep).
"""

from __future__ import annotations

import numpy as np

from gnosys_drake._jit import njit

DEFAULT_GAMMA = 0.9
"""γ of 17.16 ("γ ≈ 0.9" in the chapter): the value halves every ~6.6 connections."""


def goal_reward(sensory, active, goal, sigma_r: float) -> np.ndarray:
    """Reward of a spatial goal G (17.19), normalised to Σ_i R_i = 1 over active neurons.

    Computed as a softmax of −‖s_i − G‖²/2σ_R² (shifted by its maximum), so a goal far from
    every neuron still gives a finite reward peaked on the nearest neuron instead of 0/0.
    Whether such a goal is reachable is for the caller to decide (see
    ``skills.spatial_map``). Inactive neurons get 0, and so do neurons whose reward is
    below 1e-18 of the peak (see the code).
    """
    if sigma_r <= 0:
        raise ValueError("sigma_r must be > 0")
    s = np.asarray(sensory, dtype=np.float64)
    g = np.asarray(goal, dtype=np.float64).reshape(1, -1)
    act = np.asarray(active, dtype=bool)
    logits = np.full(s.shape[0], -np.inf)
    d2 = np.sum((s[act] - g) ** 2, axis=1)
    logits[act] = -d2 / (2.0 * sigma_r**2)
    if not act.any():
        raise ValueError("no active neuron")
    w = np.exp(logits - logits.max())
    # Entries below 1e-18 of the peak change no value of 17.20 by more than ~1e-17 of it,
    # but as subnormal floats they slowed the solver ~3× (measured): set them to 0.
    w[w < 1e-18] = 0.0
    return w / w.sum()


def compose_reward(default_plan, *learnt_fields) -> np.ndarray:
    """R = DP + Q_1 + … + Q_n (17.17, 17.18): a default plan plus learnt value fields."""
    r = np.array(default_plan, dtype=np.float64, copy=True)
    for q in learnt_fields:
        r += np.asarray(q, dtype=np.float64)
    return r


# ---- kernels --------------------------------------------------------------------------
@njit
def _sift_up(hk, hv, pos, i):
    while i > 0:
        p = (i - 1) >> 1
        if hk[p] >= hk[i]:
            break
        hk[p], hk[i] = hk[i], hk[p]
        hv[p], hv[i] = hv[i], hv[p]
        pos[hv[i]] = i
        pos[hv[p]] = p
        i = p


@njit
def _sift_down(hk, hv, pos, i, n):
    while True:
        c = 2 * i + 1
        if c >= n:
            break
        if c + 1 < n and hk[c + 1] > hk[c]:
            c += 1
        if hk[i] >= hk[c]:
            break
        hk[c], hk[i] = hk[i], hk[c]
        hv[c], hv[i] = hv[i], hv[c]
        pos[hv[i]] = i
        pos[hv[c]] = c
        i = c


@njit
def _solve_best_first(R, indptr, indices, w_in, gamma):
    # Indexed binary max-heap (pos[v] = v's place in the heap, −1 = not in it): a raised
    # label is sifted up in place, so the heap never holds more than N entries and no
    # stale entries are popped. Measured 3× faster than a lazy-deletion heap here.
    n = R.shape[0]
    L = R.copy()
    hk = np.empty(n)
    hv = np.empty(n, np.int64)
    pos = np.full(n, -1, np.int64)
    m = 0
    for i in range(n):
        if R[i] > 0.0:
            hk[m] = R[i]
            hv[m] = i
            pos[i] = m
            m += 1
    for i in range(m // 2 - 1, -1, -1):  # heapify in O(N)
        _sift_down(hk, hv, pos, i, m)
    while m > 0:
        j = hv[0]
        Lj = hk[0]
        pos[j] = -1
        m -= 1
        if m > 0:
            hk[0] = hk[m]
            hv[0] = hv[m]
            pos[hv[0]] = 0
            _sift_down(hk, hv, pos, 0, m)
        for e in range(indptr[j], indptr[j + 1]):
            i = indices[e]
            # i may step to j: offer it R_i + γ W_ij L_j (w_in[e] = W_ij, the weight in i's row).
            cand = R[i] + gamma * w_in[e] * Lj
            if cand > L[i]:
                L[i] = cand
                p = pos[i]
                if p < 0:
                    p = m
                    hv[p] = i
                    pos[i] = p
                    m += 1
                hk[p] = cand
                _sift_up(hk, hv, pos, p)
    return L


@njit
def _incoming_csr(nbr, wgt):
    # For each neuron j, the neurons i with a connection i→j and W_ij (from i's row).
    n, K = nbr.shape
    count = np.zeros(n + 1, np.int64)
    for i in range(n):
        for k in range(K):
            j = nbr[i, k]
            if j >= 0:
                count[j + 1] += 1
    for j in range(n):
        count[j + 1] += count[j]
    fill = count[:-1].copy()
    indices = np.empty(count[n], np.int64)
    w = np.empty(count[n])
    for i in range(n):
        for k in range(K):
            j = nbr[i, k]
            if j >= 0:
                indices[fill[j]] = i
                w[fill[j]] = wgt[i, k]
                fill[j] += 1
    return count, indices, w


@njit
def _solve_gauss_seidel(R, nbr, wgt, gamma, tol, max_sweeps):
    n = R.shape[0]
    K = nbr.shape[1]
    v = R.copy()
    for sweep in range(max_sweeps):
        change = 0.0
        for i in range(n):
            best = -np.inf
            for k in range(K):
                j = nbr[i, k]
                if j >= 0:
                    c = wgt[i, k] * v[j]
                    if c > best:
                        best = c
            new = R[i] + (gamma * best if best > -np.inf else 0.0)
            d = abs(new - v[i])
            if d > change:
                change = d
            v[i] = new
        if change <= tol:
            return v, sweep + 1
    return v, max_sweeps


@njit
def _bellman(v, R, nbr, wgt, gamma):
    n = R.shape[0]
    K = nbr.shape[1]
    out = R.copy()
    for i in range(n):
        best = -np.inf
        for k in range(K):
            j = nbr[i, k]
            if j >= 0:
                c = wgt[i, k] * v[j]
                if c > best:
                    best = c
        if best > -np.inf:
            out[i] += gamma * best
    return out


# ---- public API -----------------------------------------------------------------------
def _check(reward, neighbors, weights, gamma):
    R = np.ascontiguousarray(reward, dtype=np.float64)
    nbr = np.ascontiguousarray(neighbors, dtype=np.int64)
    W = np.ascontiguousarray(weights, dtype=np.float64)
    if nbr.ndim != 2 or W.shape != nbr.shape or R.shape != (nbr.shape[0],):
        raise ValueError(f"reward {R.shape}, neighbors {nbr.shape}, weights {W.shape} disagree")
    if not 0.0 <= gamma < 1.0:
        raise ValueError(f"gamma must be in [0, 1), got {gamma}")
    return R, nbr, W


def bellman_residual(v, reward, neighbors, weights, gamma: float = DEFAULT_GAMMA) -> float:
    """max_i |v_i − (R_i + γ max_j W_ij v_j)|: how far v is from satisfying 17.20."""
    R, nbr, W = _check(reward, neighbors, weights, gamma)
    return float(np.max(np.abs(_bellman(np.asarray(v, np.float64), R, nbr, W, gamma) - v)))


class ValueGraph:
    """A map's graph prepared for repeated value-field solves (17.20).

    Built once per map change (O(E)): the incoming connections of every neuron in CSR form,
    so a solve touches each connection once. Holds copies, not views, of the map's table.
    """

    def __init__(self, neighbors, weights):
        nbr = np.ascontiguousarray(neighbors, dtype=np.int64)
        W = np.ascontiguousarray(weights, dtype=np.float64)
        if nbr.ndim != 2 or W.shape != nbr.shape:
            raise ValueError(f"neighbors {nbr.shape} and weights {W.shape} disagree")
        if W[nbr >= 0].size and (W[nbr >= 0].min() < 0.0 or W[nbr >= 0].max() > 1.0):
            # The best-first guarantee needs W ≤ 1 (with W > 1 a walk could gain by cycling).
            raise ValueError("connection weights W must lie in [0, 1]")
        self.neighbors = nbr
        self.weights = W
        self.n = nbr.shape[0]
        self.indptr, self.indices, self.w_in = _incoming_csr(nbr, W)

    def solve(self, reward, gamma: float = DEFAULT_GAMMA) -> np.ndarray:
        """v* of 17.20 for this reward (exact to float rounding; see the module doc)."""
        R = np.ascontiguousarray(reward, dtype=np.float64)
        if R.shape != (self.n,):
            raise ValueError(f"reward must have shape ({self.n},), got {R.shape}")
        if not 0.0 <= gamma < 1.0:
            raise ValueError(f"gamma must be in [0, 1), got {gamma}")
        if self.n == 0:
            return R.copy()
        if R.min() >= 0.0:
            return _solve_best_first(R, self.indptr, self.indices, self.w_in, float(gamma))
        scale = max(float(np.abs(R).max()) / (1.0 - gamma), 1e-300)
        v, _ = _solve_gauss_seidel(R, self.neighbors, self.weights, float(gamma), 1e-15 * scale, 100000)
        return v


def solve_value_field(reward, neighbors, weights, gamma: float = DEFAULT_GAMMA) -> np.ndarray:
    """The fixed point v* of 17.20 on the graph ``neighbors``/``weights`` (exact, see module doc).

    Convenience for one solve; build a :class:`ValueGraph` once to solve many rewards.
    ``weights`` must be in [0, 1].
    """
    return ValueGraph(neighbors, weights).solve(reward, gamma)


def value_step(v, reward, neighbors, weights, gamma: float = DEFAULT_GAMMA, tau_v: float = 2.0) -> np.ndarray:
    """One Euler step (17.15) of the value dynamics 17.16: v + (1/τ_v)(−v + R + γ max_j W_ij v_j).

    τ_v = 2 steps by default: the step is then a damped Bellman update (half the way to the
    right-hand side) that converges at rate 1 − (1 − γ)/τ_v per step; use the exact
    :func:`solve_value_field` where only the quasi-stationary field matters.
    """
    R, nbr, W = _check(reward, neighbors, weights, gamma)
    if tau_v < 1.0:
        raise ValueError("tau_v must be >= 1 step (a larger Euler step overshoots)")
    v = np.asarray(v, dtype=np.float64)
    return v + (_bellman(v, R, nbr, W, gamma) - v) / tau_v


def best_neighbors(values, neighbors, weights) -> np.ndarray:
    """k_i = argmax_j W_ij v_j (17.14) per neuron, −1 where a neuron has no connection."""
    nbr = np.asarray(neighbors)
    v = np.asarray(values, dtype=np.float64)
    score = np.where(nbr >= 0, np.asarray(weights) * v[np.maximum(nbr, 0)], -np.inf)
    k = np.argmax(score, axis=1)
    best = nbr[np.arange(nbr.shape[0]), k]
    return np.where(np.isfinite(score.max(axis=1)), best, -1)


def extract_path(values, neighbors, weights, motor, start: int, max_steps: int | None = None):
    """Greedy path from ``start``: repeatedly go to k_i = argmax_j W_ij v_j while it climbs.

    Returns ``(neurons, motors)``: the visited neurons (start first) and the motor weights
    m_i→k_i of the connections taken (``len(neurons) − 1`` rows), i.e. the trajectory of
    perception in the SMS and the trajectory of motor commands. It stops at a neuron with no
    neighbour of larger value (the top of the field: an equilibrium, where 17.14's planned
    action is zero). ``motor`` is the map's (N, K, motor_dim) motor-weight table.
    """
    nbr = np.asarray(neighbors)
    W = np.asarray(weights, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    mot = np.asarray(motor)
    n = nbr.shape[0]
    if not 0 <= start < n:
        raise IndexError(f"start neuron {start} out of range 0..{n - 1}")
    max_steps = n if max_steps is None else max_steps
    path = [int(start)]
    cmds = []
    i = int(start)
    for _ in range(max_steps):
        row = nbr[i]
        ok = row >= 0
        if not ok.any():
            break
        score = np.where(ok, W[i] * v[np.maximum(row, 0)], -np.inf)
        k = int(np.argmax(score))
        j = int(row[k])
        if v[j] <= v[i]:  # no neighbour climbs: the top of the field
            break
        path.append(j)
        cmds.append(mot[i, k].copy())
        i = j
    motors = np.array(cmds).reshape(len(cmds), mot.shape[2])
    return np.array(path, dtype=np.int64), motors

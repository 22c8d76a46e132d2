"""The growing sensorimotor map: a growing neural gas with motor-weighted lateral connections.

This is the substrate of the chapter's sensorimotor space (SMS, section 17.4.1): a growing
neural gas (Fritzke 1995) whose lateral connections also carry motor weights, as in
Toussaint's (2006) sensorimotor maps. It is learnt from zero from a sequence of sensations
S(t) and motor commands M(t) only (M(t) is the command executed after sensing S(t), so the
transition S(t) -> S(t+1) was caused by M(t)):

* neuron i has a sensory weight ``s_i`` (``sensory[i]``), the sensation it stands for;
* the lateral connection i–j has an age, a weight ``W_ij`` (used by 17.9, 17.13, 17.16 and
  17.20; 1 when learnt) and, per direction, a motor weight ``m_ij`` (``motor[i, slot]``):
  the running mean of the commands that moved the robot from i's region to j's;
* growth: every λ samples a neuron is inserted halfway between the neuron of largest
  accumulated error and its neighbour of largest error (Fritzke's rule);
* pruning: a connection older than ``max_age`` is removed, and so is a neuron left with no
  connection.

Two rules decide which pairs get connected (``GNGParams.edge_rule``):

``"gng"``
    Fritzke's competitive Hebbian rule: the winner and the second winner of each sample.
    It builds the induced Delaunay graph of the data, the right choice for independent
    samples (the quantization/topographic-error tests use it).
``"traversal"``
    A connection is created (or refreshed) only between the winners of two CONSECUTIVE
    samples, i.e. only between regions that the robot actually moved between. For a spatial
    map this is what keeps connections from crossing obstacles: the winner/second-winner rule
    happily connects two neurons on either side of a thin wall (their Voronoi cells touch
    across it), while a consecutive pair was joined by a real, collision-free move. Ages are
    counted per departure: each time the robot leaves neuron i for j, i's other connections
    age by one and i–j is reset. A connection that is never taken again (a new obstacle now
    blocks it, the move bumps and the winner does not change) dies after ``max_age``
    departures, which is how the map adapts when the world changes.

Storage is fixed-capacity numpy arrays with an active mask (an abstract Drake state is
deep-copied on every update, so a growing list of small objects would slow every step), and
the connections live in a fixed-degree neighbour table ``neighbors[i, k]`` (−1 = empty slot),
each undirected connection stored once in each endpoint's row. A full row evicts its oldest
connection. Neuron indices are stable: a removed neuron's slot is reused by a later insertion.

The hot loop (nearest-two search, adaptation, ageing, insertion) is one compiled kernel over a
whole sequence (``fit``); ``learn`` feeds one sample through the same kernel.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass

import numpy as np

from gnosys_drake._jit import njit, warn_if_slow

FORMAT_VERSION = 1

_RULES = {"gng": 0, "traversal": 1}


@dataclass(frozen=True)
class GNGParams:
    """Parameters of the growing map (Fritzke 1995 names in brackets).

    The defaults are Fritzke's published values except where noted; the spatial map uses
    ``lam=25`` (see ``gnosys_drake.learning.spatial_map``).
    """

    eps_b: float = 0.2
    """[ε_b] step of the winner toward the sample."""
    eps_n: float = 0.006
    """[ε_n] step of the winner's neighbours."""
    lam: int = 100
    """[λ] samples between two insertions."""
    max_age: int = 50
    """[a_max] a connection older than this is removed."""
    alpha: float = 0.5
    """[α] error reduction of the two neurons next to an insertion."""
    decay: float = 0.995
    """[d] per-sample factor on every accumulated error (Fritzke's 1 − β)."""
    max_nodes: int = 1000
    """Insertion stops at this many neurons (Fritzke's stopping criterion 'network size')."""
    eps_m: float = 0.2
    """Rate of the running mean of a connection's motor weight (ours: the last ~5 traversals
    dominate, so the weight follows a changed world without forgetting at once)."""
    edge_rule: str = "gng"
    """``"gng"`` (winner–second winner) or ``"traversal"`` (consecutive winners)."""
    max_degree: int = 24
    """Slots per neuron in the neighbour table. A 2-D GNG has ~6 neighbours, a traversal map
    ~8–12; 24 leaves room, and a full row drops its oldest connection."""

    def __post_init__(self):
        if self.edge_rule not in _RULES:
            raise ValueError(f"edge_rule must be one of {sorted(_RULES)}, got {self.edge_rule!r}")
        for name in ("eps_b", "eps_n", "eps_m"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {v}")
        if self.lam < 1 or self.max_age < 1 or self.max_nodes < 2 or self.max_degree < 2:
            raise ValueError("lam, max_age >= 1, max_nodes, max_degree >= 2 are required")
        if not (0.0 < self.decay <= 1.0 and 0.0 <= self.alpha <= 1.0):
            raise ValueError("decay must be in (0, 1] and alpha in [0, 1]")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "GNGParams":
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise ValueError(f"unknown GNG parameters: {sorted(unknown)}")
        return cls(**d)


# --------------------------------------------------------------------------------------
# Compiled kernels. Counters live in one int64 array so the kernel can update them in place:
# cnt = [step, previous winner, high-water mark (slots 0..hwm-1 may be active), n_active].
#
# Laid out for speed (~2x the plain version: a single scan of pos skipping inactive slots,
# searches of whole rows, a call per connection refresh), learning bit for bit the same maps
# (docs/decisions.md, "SMS"):
# * the nearest-two search reads a transposed copy of the sensory weights (``posT``, dim × cap:
#   one contiguous row per coordinate) and a penalty per slot (``pen``: 0 active, +inf
#   inactive), so the distance loop has no branch and vectorizes; a second pass picks the two
#   smallest. ``posT``, ``pen`` and ``buf`` are scratch (:func:`_scratch`), built when a kernel
#   call starts and kept in step with ``pos`` and ``active`` inside it;
# * ``rev[i, k]`` is the slot of i in the row of its neighbour ``nbr[i, k]`` (the connection's
#   mirror), so ageing, refreshing and removing a connection do not search the other row. It
#   is derived from ``nbr`` (:func:`_rebuild_reverse`), kept by every change, and not saved;
# * ``end[i]`` is one past the last used slot of row i (slots from it on are empty), so the
#   loops over a row stop there instead of at max_degree (also derived, not saved);
# * the hot path calls no function with many array arguments (a refresh of a connection is
#   done in the kernel; a call of _connect cost about as much as the rest of a step).
_STEP, _PREV, _HWM, _NACT = 0, 1, 2, 3


@njit
def _scratch(pos, active):
    cap, dim = pos.shape
    posT = np.empty((dim, cap))
    pen = np.empty(cap)
    for i in range(cap):
        pen[i] = 0.0 if active[i] else np.inf
        for k in range(dim):
            posT[k, i] = pos[i, k]
    return posT, pen, np.empty(cap)


@njit
def _rebuild_reverse(nbr, rev, end):
    for i in range(nbr.shape[0]):
        end[i] = 0
        for k in range(nbr.shape[1]):
            rev[i, k] = -1
            j = nbr[i, k]
            if j >= 0:
                end[i] = k + 1
                for kj in range(nbr.shape[1]):
                    if nbr[j, kj] == i:
                        rev[i, k] = kj
                        break


@njit
def _nearest_two(x, posT, pen, hwm, buf):
    # Squared distances to the used slots (+inf for inactive ones: pen), then one scan for the
    # two smallest with strict comparisons, so ties go to the lower slot. The sqrt is taken
    # by the callers that need it, for the two only.
    dim = posT.shape[0]
    p0 = posT[0]
    x0 = x[0]
    if dim == 2:  # one pass (the spatial map and the benchmark); same sums, same order
        p1 = posT[1]
        x1 = x[1]
        for i in range(hwm):
            t = p0[i] - x0
            u = p1[i] - x1
            buf[i] = (pen[i] + t * t) + u * u
    else:
        for i in range(hwm):
            t = p0[i] - x0
            buf[i] = pen[i] + t * t
        for k in range(1, dim):
            pk = posT[k]
            xk = x[k]
            for i in range(hwm):
                t = pk[i] - xk
                buf[i] += t * t
    b1 = -1
    b2 = -1
    d1 = np.inf
    d2 = np.inf
    for i in range(hwm):
        d = buf[i]
        if d < d2:
            if d < d1:
                b2 = b1
                d2 = d1
                b1 = i
                d1 = d
            else:
                b2 = i
                d2 = d
    return b1, b2, d1, d2


@njit
def _nearest_two_batch(X, pos, active, hwm):
    posT, pen, buf = _scratch(pos, active)
    n = X.shape[0]
    i1 = np.empty(n, np.int64)
    i2 = np.empty(n, np.int64)
    d1 = np.empty(n)
    d2 = np.empty(n)
    for t in range(n):
        a, b, da, db = _nearest_two(X[t], posT, pen, hwm, buf)
        i1[t] = a
        i2[t] = b
        d1[t] = np.sqrt(da)
        d2[t] = np.sqrt(db)
    return i1, i2, d1, d2


@njit
def _slot(nbr, end, i, j):
    for k in range(end[i]):
        if nbr[i, k] == j:
            return k
    return -1


@njit
def _free_slot(nbr, end, i):
    for k in range(end[i]):
        if nbr[i, k] < 0:
            return k
    return end[i] if end[i] < nbr.shape[1] else -1


@njit
def _clear_slot(nbr, rev, age, end, i, k):
    nbr[i, k] = -1
    age[i, k] = 0
    rev[i, k] = -1
    if k + 1 == end[i]:
        e = k
        while e > 0 and nbr[i, e - 1] < 0:
            e -= 1
        end[i] = e


@njit
def _remove_node(i, active, err, cnt, pen):
    active[i] = False
    pen[i] = np.inf
    err[i] = 0.0
    cnt[_NACT] -= 1
    if cnt[_PREV] == i:
        cnt[_PREV] = -1


@njit
def _remove_edge(i, ki, nbr, rev, end, age, active, err, cnt, pen, prune_isolated):
    # Remove the connection in slot ki of row i and its mirror; optionally drop endpoints
    # left without connections (Fritzke's pruning of isolated units).
    j = nbr[i, ki]
    if j < 0:
        return
    kj = rev[i, ki]
    _clear_slot(nbr, rev, age, end, i, ki)
    _clear_slot(nbr, rev, age, end, j, kj)
    if prune_isolated:
        for e in (i, j):
            if active[e] and end[e] == 0:  # no slot used: isolated
                _remove_node(e, active, err, cnt, pen)


@njit
def _make_room(i, nbr, rev, end, age, active, err, cnt, pen):
    # Row i is full: evict its oldest connection (the least recently confirmed one).
    k_old = 0
    for k in range(nbr.shape[1]):
        if age[i, k] > age[i, k_old]:
            k_old = k
    _remove_edge(i, k_old, nbr, rev, end, age, active, err, cnt, pen, True)
    return k_old


@njit
def _connect(i, j, nbr, rev, end, age, wgt, mot, active, err, cnt, pen, init_motor, m_ij, m_ji):
    """Create or refresh i–j (age 0). Returns True if the connection is new."""
    ki = _slot(nbr, end, i, j)
    if ki >= 0:
        age[i, ki] = 0
        age[j, rev[i, ki]] = 0
        return False
    ki = _free_slot(nbr, end, i)
    if ki < 0:
        ki = _make_room(i, nbr, rev, end, age, active, err, cnt, pen)
    kj = _free_slot(nbr, end, j)
    if kj < 0:
        kj = _make_room(j, nbr, rev, end, age, active, err, cnt, pen)
    # An eviction may have removed i or j as isolated; they get a connection now, revive.
    for e in (i, j):
        if not active[e]:
            active[e] = True
            pen[e] = 0.0
            cnt[_NACT] += 1
    nbr[i, ki] = j
    nbr[j, kj] = i
    rev[i, ki] = kj
    rev[j, kj] = ki
    end[i] = max(end[i], ki + 1)
    end[j] = max(end[j], kj + 1)
    age[i, ki] = 0
    age[j, kj] = 0
    wgt[i, ki] = 1.0
    wgt[j, kj] = 1.0
    if init_motor:
        for d in range(mot.shape[2]):
            mot[i, ki, d] = m_ij[d]
            mot[j, kj, d] = m_ji[d]
    else:
        for d in range(mot.shape[2]):
            mot[i, ki, d] = 0.0
            mot[j, kj, d] = 0.0
    return True


@njit
def _add_node(x, pos, posT, pen, err, active, nbr, rev, end, cnt):
    cap = pos.shape[0]
    r = -1
    for i in range(cap):
        if not active[i]:
            r = i
            break
    if r < 0:
        return -1
    for k in range(pos.shape[1]):
        pos[r, k] = x[k]
        posT[k, r] = x[k]
    err[r] = 0.0
    active[r] = True
    pen[r] = 0.0
    for k in range(nbr.shape[1]):
        nbr[r, k] = -1
        rev[r, k] = -1
    end[r] = 0
    cnt[_NACT] += 1
    if r + 1 > cnt[_HWM]:
        cnt[_HWM] = r + 1
    return r


@njit
def _insert(pos, posT, pen, err, active, nbr, rev, end, age, wgt, mot, cnt, alpha, max_nodes):
    # Fritzke's insertion: q = the neuron of largest error, f = its neighbour of largest
    # error, r halfway between them, q–f replaced by q–r–f.
    if cnt[_NACT] >= max_nodes:
        return
    q = -1
    eq = -1.0
    for i in range(cnt[_HWM]):
        if active[i] and err[i] > eq:
            eq = err[i]
            q = i
    if q < 0:
        return
    kf = -1
    ef = -1.0
    for k in range(end[q]):
        j = nbr[q, k]
        if j >= 0 and err[j] > ef:
            ef = err[j]
            kf = k
    if kf < 0:
        return
    f = nbr[q, kf]
    mid = 0.5 * (pos[q] + pos[f])
    r = _add_node(mid, pos, posT, pen, err, active, nbr, rev, end, cnt)
    if r < 0:
        return
    kq = rev[q, kf]
    # r lies halfway in sensory space; assuming the sensorimotor map is locally linear, half
    # the command moves to it. Later traversals relearn these weights (running mean).
    m_qr = 0.5 * mot[q, kf].copy()
    m_rf = 0.5 * mot[q, kf].copy()
    m_fr = 0.5 * mot[f, kq].copy()
    m_rq = 0.5 * mot[f, kq].copy()
    w = wgt[q, kf]
    _remove_edge(q, kf, nbr, rev, end, age, active, err, cnt, pen, False)
    _connect(q, r, nbr, rev, end, age, wgt, mot, active, err, cnt, pen, True, m_qr, m_rq)
    _connect(r, f, nbr, rev, end, age, wgt, mot, active, err, cnt, pen, True, m_rf, m_fr)
    wgt[q, _slot(nbr, end, q, r)] = w
    wgt[r, _slot(nbr, end, r, q)] = w
    wgt[r, _slot(nbr, end, r, f)] = w
    wgt[f, _slot(nbr, end, f, r)] = w
    err[q] *= alpha
    err[f] *= alpha
    err[r] = err[q]


@njit
def _fit_kernel(
    S,
    M,
    use_motor,
    pos,
    err,
    active,
    nbr,
    rev,
    end,
    age,
    wgt,
    mot,
    last_m,
    cnt,
    escale,
    eps_b,
    eps_n,
    eps_m,
    lam,
    max_age,
    alpha,
    decay,
    max_nodes,
    rule,
    anneal_final,
):
    # Errors are stored divided by escale[0] = d^steps (Fritzke's decay of every error by d
    # each step, applied lazily): one multiplication a step instead of one per neuron, which
    # measured ~1.3x faster on a 100-neuron map. Renormalised before it can underflow.
    T = S.shape[0]
    dm = mot.shape[2]
    dim = pos.shape[1]
    zero_m = np.zeros(dm)
    neg_m = np.zeros(dm)
    posT, pen, buf = _scratch(pos, active)
    for t in range(T):
        x = S[t]
        # Learning-rate annealing (exponential from 1 to anneal_final over this sequence).
        scale = 1.0
        if anneal_final != 1.0 and T > 1:
            scale = anneal_final ** (t / (T - 1.0))
        cnt[_STEP] += 1
        if cnt[_NACT] < 2:
            # Start from zero: the first two distinct sensations become the first two neurons.
            b, _, db, _ = _nearest_two(x, posT, pen, cnt[_HWM], buf)
            if b < 0 or db > 0.0:
                b = _add_node(x, pos, posT, pen, err, active, nbr, rev, end, cnt)
            cnt[_PREV] = b
            for d in range(dm):
                last_m[d] = M[t, d] if use_motor else 0.0
            continue
        s1, s2, d1, d2 = _nearest_two(x, posT, pen, cnt[_HWM], buf)
        prev = cnt[_PREV]
        moved = prev >= 0 and prev != s1
        # Ageing: the winner's connections (Fritzke), or, for the traversal rule, those of
        # the neuron just left (a departure that did not take a connection ages it).
        src = s1
        if rule == 1:
            src = prev if moved else -1
        if src >= 0:
            for k in range(end[src]):
                j = nbr[src, k]
                if j >= 0:
                    age[src, k] += 1
                    age[j, rev[src, k]] += 1
        err[s1] += d1 / escale[0]
        # Adaptation of the winner and its topological neighbours.
        eb = eps_b * scale
        en = eps_n * scale
        for d in range(dim):
            v = pos[s1, d] + eb * (x[d] - pos[s1, d])
            pos[s1, d] = v
            posT[d, s1] = v
        if en > 0.0:
            for k in range(end[s1]):
                j = nbr[s1, k]
                if j >= 0:
                    for d in range(dim):
                        v = pos[j, d] + en * (x[d] - pos[j, d])
                        pos[j, d] = v
                        posT[d, j] = v
        # Connection creation / refresh. A refresh (the common case) is done here rather than
        # by a call of _connect: that call, with its many array arguments, cost as much as
        # the rest of the step.
        if rule == 0:
            ks = _slot(nbr, end, s1, s2)
            if ks >= 0:
                age[s1, ks] = 0
                age[s2, rev[s1, ks]] = 0
            else:
                _connect(s1, s2, nbr, rev, end, age, wgt, mot, active, err, cnt, pen, False, zero_m, zero_m)
        if moved and active[prev]:
            kp = _slot(nbr, end, prev, s1)
            new = False
            if rule == 1:
                if kp >= 0:
                    age[prev, kp] = 0
                    age[s1, rev[prev, kp]] = 0
                else:
                    for d in range(dm):
                        neg_m[d] = -last_m[d]
                    # The reverse weight starts at −M: for translations the way back;
                    # relearnt the first time the way back is actually taken.
                    new = _connect(
                        prev, s1, nbr, rev, end, age, wgt, mot, active, err, cnt, pen, use_motor, last_m, neg_m
                    )
            if use_motor and not new:
                if kp >= 0:
                    # A weight never set (a connection made by the gng rule, not by a move)
                    # takes the first command exactly instead of averaging with zero.
                    unset = True
                    for d in range(dm):
                        if mot[prev, kp, d] != 0.0:
                            unset = False
                    rate = 1.0 if unset else eps_m
                    for d in range(dm):
                        mot[prev, kp, d] += rate * (last_m[d] - mot[prev, kp, d])
        # Pruning of old connections (and of neurons left isolated).
        src = s1 if rule == 0 else prev
        if src >= 0 and active[src]:
            for k in range(end[src]):
                if nbr[src, k] >= 0 and age[src, k] > max_age:
                    _remove_edge(src, k, nbr, rev, end, age, active, err, cnt, pen, True)
        # Growth.
        if cnt[_STEP] % lam == 0:
            _insert(pos, posT, pen, err, active, nbr, rev, end, age, wgt, mot, cnt, alpha, max_nodes)
        # Error decay (Fritzke's d) on every neuron, lazily (see above).
        escale[0] *= decay
        if escale[0] < 1e-150:
            for i in range(cnt[_HWM]):
                err[i] *= escale[0]
            escale[0] = 1.0
        cnt[_PREV] = s1 if active[s1] else -1
        for d in range(dm):
            last_m[d] = M[t, d] if use_motor else 0.0


# --------------------------------------------------------------------------------------


class GrowingMap:
    """A growing neural gas with motor-weighted lateral connections (section 17.4.1).

    Parameters
    ----------
    sensory_dim, motor_dim:
        Sizes of S(t) and M(t). ``motor_dim=0`` learns a plain GNG.
    capacity:
        Number of neuron slots (fixed: arrays never grow). Must be ≥ ``params.max_nodes``.
    params:
        :class:`GNGParams`.

    The map is deterministic given its data (no randomness of its own: the two first
    neurons are the two first distinct sensations), so a seeded exploration gives a
    reproducible map.
    """

    def __init__(self, sensory_dim: int, motor_dim: int = 0, capacity: int = 1024, params: GNGParams | None = None):
        params = params or GNGParams()
        if sensory_dim < 1 or motor_dim < 0:
            raise ValueError("sensory_dim >= 1 and motor_dim >= 0 are required")
        if capacity < params.max_nodes:
            raise ValueError(f"capacity {capacity} < params.max_nodes {params.max_nodes}")
        self.params = params
        self.sensory_dim = int(sensory_dim)
        self.motor_dim = int(motor_dim)
        self.capacity = int(capacity)
        K = params.max_degree
        self.sensory = np.zeros((capacity, sensory_dim))
        self.error = np.zeros(capacity)
        self.active = np.zeros(capacity, dtype=bool)
        self.neighbors = np.full((capacity, K), -1, dtype=np.int64)
        self.age = np.zeros((capacity, K), dtype=np.int64)
        self.weight = np.zeros((capacity, K))
        self.motor = np.zeros((capacity, K, max(motor_dim, 1)))
        self._last_motor = np.zeros(max(motor_dim, 1))
        self._counters = np.array([0, -1, 0, 0], dtype=np.int64)
        self._error_scale = np.ones(1)  # errors are stored divided by this (lazy decay)
        # Derived from neighbors, not saved (see the kernels): the slot of i in the row of
        # neighbors[i, k], and one past the last used slot of each row.
        self._reverse = np.full((capacity, K), -1, dtype=np.int64)
        self._row_end = np.zeros(capacity, dtype=np.int64)
        self.version = 0  # bumped by every change, so derived graphs can be cached

    # ---- learning -------------------------------------------------------------------
    def fit(self, sensations, motors=None, *, anneal_to: float = 1.0) -> "GrowingMap":
        """Learn from a sequence: ``sensations`` (T, sensory_dim), ``motors`` (T, motor_dim).

        ``motors[t]`` is the command executed after sensing ``sensations[t]``. Learning
        continues the current sequence (a call after another is the same as one call on the
        concatenation); call :meth:`break_sequence` between unrelated sequences.
        ``anneal_to`` < 1 scales ε_b and ε_n down exponentially to that fraction over the
        sequence (a fine-tuning phase once growth has stopped).
        """
        warn_if_slow()
        S = np.ascontiguousarray(sensations, dtype=np.float64)
        if S.ndim != 2 or S.shape[1] != self.sensory_dim:
            raise ValueError(f"sensations must be (T, {self.sensory_dim}), got {S.shape}")
        if not np.all(np.isfinite(S)):
            raise ValueError("sensations contain NaN or inf")
        use_motor = motors is not None and self.motor_dim > 0
        if use_motor:
            M = np.ascontiguousarray(motors, dtype=np.float64)
            if M.shape != (S.shape[0], self.motor_dim):
                raise ValueError(f"motors must be ({S.shape[0]}, {self.motor_dim}), got {M.shape}")
        else:
            if motors is not None:
                raise ValueError("motors given but motor_dim is 0")
            M = np.zeros((S.shape[0], self.motor.shape[2]))
        p = self.params
        _fit_kernel(
            S,
            M,
            use_motor,
            self.sensory,
            self.error,
            self.active,
            self.neighbors,
            self._reverse,
            self._row_end,
            self.age,
            self.weight,
            self.motor,
            self._last_motor,
            self._counters,
            self._error_scale,
            p.eps_b,
            p.eps_n,
            p.eps_m,
            p.lam,
            p.max_age,
            p.alpha,
            p.decay,
            p.max_nodes,
            _RULES[p.edge_rule],
            float(anneal_to),
        )
        self.version += 1
        return self

    def learn(self, sensation, motor=None) -> int:
        """Learn one sample (per-sample path of :meth:`fit`); returns the winner."""
        s = np.asarray(sensation, dtype=np.float64).reshape(1, -1)
        m = None if motor is None else np.asarray(motor, dtype=np.float64).reshape(1, -1)
        self.fit(s, m)
        return int(self._counters[_PREV])

    def break_sequence(self) -> None:
        """Forget the previous winner: the next sample does not continue a transition."""
        self._counters[_PREV] = -1

    def remove_edges_longer_than(self, length: float) -> int:
        """Remove every connection whose neurons are more than ``length`` apart (in sensory
        space), and neurons left isolated; returns the number removed.

        For a traversal map, a connection longer than a move plus the quantization of both
        ends cannot stand for one move: it was made while the region was still covered by a
        few far-apart neurons, and where the robot rarely comes back it is never aged out.
        """
        src, dst, _, _ = self.directed()
        d = np.linalg.norm(self.sensory[src] - self.sensory[dst], axis=1)
        removed = 0
        for i, j in zip(src[d > length], dst[d > length]):
            if i < j:
                k = np.nonzero(self.neighbors[i] == j)[0]
                if k.size:
                    _remove_edge(
                        i,
                        int(k[0]),
                        self.neighbors,
                        self._reverse,
                        self._row_end,
                        self.age,
                        self.active,
                        self.error,
                        self._counters,
                        self._pen(),
                        True,
                    )
                    removed += 1
        self.version += 1
        return removed

    def remove_edges(self, pairs) -> int:
        """Remove the connections i–j of ``pairs`` ((E, 2) neuron indices; missing ones are
        skipped) and neurons left isolated; returns the number removed. Used when the world
        showed a connection to be blocked."""
        removed = 0
        for i, j in np.asarray(pairs, dtype=np.int64).reshape(-1, 2):
            k = np.nonzero(self.neighbors[i] == j)[0]
            if k.size:
                _remove_edge(
                    int(i),
                    int(k[0]),
                    self.neighbors,
                    self._reverse,
                    self._row_end,
                    self.age,
                    self.active,
                    self.error,
                    self._counters,
                    self._pen(),
                    True,
                )
                removed += 1
        self.version += 1
        return removed

    def _pen(self) -> np.ndarray:
        # The kernels' penalty scratch (see _scratch), for removals outside a fit.
        return np.where(self.active, 0.0, np.inf)

    # ---- queries --------------------------------------------------------------------
    @property
    def accumulated_error(self) -> np.ndarray:
        """Fritzke's accumulated (and decayed) error of every neuron."""
        return self.error * self._error_scale[0]

    @property
    def n_nodes(self) -> int:
        return int(self._counters[_NACT])

    @property
    def n_steps(self) -> int:
        return int(self._counters[_STEP])

    @property
    def used(self) -> int:
        """Slots 0..used-1 may be active (the high-water mark); arrays may be cut there."""
        return int(self._counters[_HWM])

    def nearest_two(self, X):
        """Winner and second winner of each row of X: (i1, i2, d1, d2), distances not squared."""
        X = np.ascontiguousarray(np.atleast_2d(X), dtype=np.float64)
        return _nearest_two_batch(X, self.sensory, self.active, self.used)

    def winner(self, x) -> int:
        return int(self.nearest_two(np.asarray(x, dtype=np.float64).reshape(1, -1))[0][0])

    def quantization_error(self, X) -> float:
        """Mean Euclidean distance from each sample to its winner's sensory weight."""
        return float(np.mean(self.nearest_two(X)[2]))

    def topographic_error(self, X) -> float:
        """Fraction of samples whose winner and second winner are not connected."""
        i1, i2, _, _ = self.nearest_two(X)
        connected = np.any(self.neighbors[i1] == i2[:, None], axis=1)
        return float(1.0 - connected.mean())

    def edges(self) -> np.ndarray:
        """Undirected connections as an (E, 2) array of neuron indices, i < j."""
        i, k = np.nonzero(self.neighbors >= 0)
        j = self.neighbors[i, k]
        keep = i < j
        return np.stack([i[keep], j[keep]], axis=1)

    def directed(self):
        """All directed connections: (src, dst, weight W_src,dst, motor m_src→dst)."""
        i, k = np.nonzero(self.neighbors >= 0)
        return i, self.neighbors[i, k], self.weight[i, k], self.motor[i, k, : self.motor_dim]

    def motor_weight(self, i: int, j: int) -> np.ndarray:
        """m_ij: the learnt command that moves from neuron i's region to j's."""
        k = np.nonzero(self.neighbors[i] == j)[0]
        if k.size == 0:
            raise KeyError(f"neurons {i} and {j} are not connected")
        return self.motor[i, k[0], : self.motor_dim].copy()

    # ---- save / load ----------------------------------------------------------------
    _ARRAYS = (
        "sensory",
        "error",
        "active",
        "neighbors",
        "age",
        "weight",
        "motor",
        "_last_motor",
        "_counters",
        "_error_scale",
    )

    def to_arrays(self) -> dict:
        """The whole map as plain arrays (``np.savez``-ready, no pickling needed).

        Keys: the state arrays, plus ``"params"`` (a JSON string as a 0-d unicode array) and
        ``"format_version"``, ``"dims"`` (sensory_dim, motor_dim, capacity).
        """
        out = {name.lstrip("_"): getattr(self, name).copy() for name in self._ARRAYS}
        out["params"] = np.array(json.dumps(self.params.to_dict()))
        out["format_version"] = np.array(FORMAT_VERSION)
        out["dims"] = np.array([self.sensory_dim, self.motor_dim, self.capacity])
        return out

    @classmethod
    def from_arrays(cls, arrays) -> "GrowingMap":
        """Rebuild a map from :meth:`to_arrays` output (or an ``np.load`` of it); checked."""
        try:
            version = int(arrays["format_version"])
            dims = [int(v) for v in np.asarray(arrays["dims"])]
            params = GNGParams.from_dict(json.loads(str(arrays["params"])))
        except KeyError as e:
            raise ValueError(f"not a saved GrowingMap: missing {e.args[0]!r}") from None
        if version != FORMAT_VERSION:
            raise ValueError(f"GrowingMap format version {version}, this code reads {FORMAT_VERSION}")
        g = cls(dims[0], dims[1], dims[2], params)
        for name in cls._ARRAYS:
            want = getattr(g, name)
            got = np.asarray(arrays[name.lstrip("_")])
            if got.shape != want.shape:
                raise ValueError(
                    f"saved GrowingMap array {name.lstrip('_')!r} has shape {got.shape}, expected {want.shape}"
                )
            want[...] = got.astype(want.dtype, copy=False)
        _rebuild_reverse(g.neighbors, g._reverse, g._row_end)
        # The kernel indexes a connection's mirror slot without a check (a −1 would wrap to the
        # row's last slot): a saved map whose connections are not symmetric is refused here.
        one_way = (g.neighbors >= 0) & (g._reverse < 0)
        if one_way.any():
            i, k = map(int, np.argwhere(one_way)[0])
            raise ValueError(
                f"saved GrowingMap has {int(one_way.sum())} one-way connections "
                f"(neuron {i} lists {int(g.neighbors[i, k])}, which does not list it back)"
            )
        return g

    def copy(self) -> "GrowingMap":
        return GrowingMap.from_arrays(self.to_arrays())

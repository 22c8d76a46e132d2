"""The growing sensorimotor map's compiled kernels (:mod:`gnosys_drake.sms.growing_map`).

One kernel over a whole sequence of samples (``_fit_kernel``: the nearest-two search,
adaptation, ageing and insertion of section 17.4.1's growing neural gas), and the small
functions it calls, over the map's fixed-capacity arrays. They are written in the subset of
Python that numba compiles (``gnosys_drake._jit``), as :mod:`gnosys_drake.pmp._kernel` is for
the PMP; the class in ``growing_map`` owns the arrays and calls them.
"""

from __future__ import annotations

import numpy as np

from gnosys_drake._jit import njit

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

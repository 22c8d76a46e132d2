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
whole sequence (``fit``; the kernels are in :mod:`gnosys_drake.sms._kernel`); ``learn`` feeds one
sample through the same kernel.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass

import numpy as np

from gnosys_drake._jit import warn_if_slow

from ._kernel import (
    _HWM,
    _NACT,
    _PREV,
    _STEP,
    _fit_kernel,
    _nearest_two_batch,
    _rebuild_reverse,
    _remove_edge,
)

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

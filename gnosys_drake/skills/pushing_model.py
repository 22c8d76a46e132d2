"""The pushing internal model: a sensorimotor space of the ball in the groove (section 17.4).

Sensation S: the ball's place along the groove (world x, metres). Motor M: where the stick is
relative to the ball and how far it is pushed, as the vector (SIDE_SCALE · side, displacement)
with side −1 (stick left of the ball) or +1 (right of it) and the signed displacement in metres
(Fig. 17.5). The map (a :class:`~gnosys_drake.sms.growing_map.GrowingMap` with the traversal
rule) is learnt only from sequences of real pushes; its connections carry the commands that
moved the ball from one neuron's region to another's. A push from the wrong side never moved
the ball, so no connection conducts for it, and the model anticipates that the ball stays.

* anticipation (17.13): the drive Σ_j M_kj W_kj x_j of every neuron under a command, with a
  weak self-connection so that a command no connection conducts for anticipates "no move".
  ``anticipation="population"`` (the default, by measurement: docs/decisions.md, "The
  chapter's dynamics in the loop") decodes it as the drive-weighted mean of the connections'
  moves (a population vector), each scaled by how much of its push the command contains
  (17.11's inner product: the map is locally linear in the push); ``"chapter"`` is 17.13's
  k = argmax, S_anticip = s_k, smoothed among the neurons next to k; ``"argmax"`` the raw s_k;
* the bifurcation parameter β (17.12) from anticipated and sensed ball positions;
* the value field (17.16–17.20) over the map graph, from a reward per neuron, with the places
  where a loss is expected absorbing, and the planned command (17.14): the motor weight of the
  connection toward the best neighbour.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from ..sms.dynamics import SMSDynamics, SMSParams, bifurcation
from ..sms.growing_map import GNGParams, GrowingMap
from ..sms.value_field import DEFAULT_GAMMA, ValueGraph

SIDE_SCALE = 0.05  # m: a side mismatch is as far in motor space as a 10 cm difference of push
MAX_STEP = 0.05  # m: the largest push increment of exploration
# Learning has two phases (docs/decisions.md, "Pushing SMS"): the neurons grow over the ball
# positions seen, by Fritzke's winner/second-winner rule (a push moves the ball only a neuron or
# two, or not at all, so consecutive winners alone would never make the map grow); then the
# pushes' sequences are replayed under the traversal rule, which adds the connections the
# pushes actually made, with their motor weights, and stops growth and ageing.
PUSH_GNG_GROWTH = GNGParams(
    eps_b=0.1,
    eps_n=0.004,
    lam=10,
    max_age=60,
    alpha=0.5,
    decay=0.995,
    max_nodes=110,
    eps_m=0.2,
    edge_rule="gng",
    max_degree=24,
)
PUSH_GNG_MOTOR = GNGParams(
    eps_b=0.01,
    eps_n=0.0,
    lam=10**9,
    max_age=10**6,
    alpha=0.5,
    decay=0.995,
    max_nodes=110,
    eps_m=0.2,
    edge_rule="traversal",
    max_degree=24,
)
# 17.10–17.12 widths in metres: neurons ≈ 1.2 cm apart, pushes of a few centimetres; σ_s spans
# a few neurons, so that a place with no learnt push of its own borrows its neighbours'.
PUSH_SMS = SMSParams(sigma_s=0.015, sigma_m=0.01, sigma_beta=0.025, tau_x=1.0, exploration=0.02)
SELF_DRIVE = 0.02  # weight of the implicit "no move" connection, relative to a conducting one
CONDUCTS = 0.05  # a connection conducting less than this (of a perfect 1) does not apply here
GAP_SIGMA = 0.05  # m: how far around a place with no learnt push the model looks for one
REPLAYS = 8  # passes over the pushing data (growth needs more samples than pushes were made)
POOL_SIGMA = 0.02  # m: the width of the activity that 17.14 sums the planned commands over
# A push that moved the ball less than this left it where it was (its winner may still change
# when the ball sits between two neurons): it makes no connection, or a command that did not
# move the ball would be learnt as one that did.
STAY = 0.003  # m
RATIO_MAX = 1.5  # the most of a connection's move that a longer push of its kind anticipates
R_NET = 50.0  # 17.21's net reward of a success (learning/pushing.py gives it)
# A net reward below −LOST_BELOW (half of R_net: a loss penalty of R_net at at least half
# relevance) marks a place where the ball is expected to be lost (see value_field).
LOST_BELOW = R_NET / 2
MIN_MOVE = 0.008  # m: a push anticipated to move the ball less than this is not planned
# 17.13's decoding (docs/decisions.md, "The chapter's dynamics in the loop"): "population" (the
# drive decoded as a population vector of moves, each scaled by the part of its push the
# command contains; the default, by measurement), "chapter" (argmax, smoothed among the
# neurons next to it) or "argmax" (the chapter's s_k as it stands).
ANTICIPATIONS = ("population", "chapter", "argmax")
ANTICIPATION = "population"
SMOOTH_RADIUS = 0.02  # m: the neurons next to 17.13's argmax that its smoothing averages over


def motor_vector(side, displacement) -> np.ndarray:
    side = np.where(np.asarray(side) < 0, -1.0, 1.0)
    return np.stack([SIDE_SCALE * side, np.asarray(displacement, float)], axis=-1)


@dataclass
class PushPlan:
    """One planned increment: the command and what the model anticipates."""

    side: int
    displacement: float
    anticipated_x: float
    neuron: int


class PushingSMS:
    """The learnt pushing model: map, anticipation, value field and planning."""

    def __init__(self, growing_map: GrowingMap, params: SMSParams = PUSH_SMS, anticipation: str = ANTICIPATION):
        if anticipation not in ANTICIPATIONS:
            raise ValueError(f"anticipation must be one of {ANTICIPATIONS}, got {anticipation!r}")
        self.map = growing_map
        self.params = params
        self.anticipation = anticipation
        self.dynamics = SMSDynamics(growing_map, params)
        self._graph = None

    # -- learning ---------------------------------------------------------------------------

    @classmethod
    def learn(cls, episodes, rng: np.random.Generator | None = None, capacity: int = 256) -> "PushingSMS":
        """Learn from ``episodes`` of pushes: arrays ``before``, ``after`` (the ball's x around
        each push), ``side`` and ``displacement`` (see ``learning.pushing.explore_pushing``)."""
        rng = rng or np.random.default_rng(0)
        positions = np.concatenate([np.r_[ep["before"], ep["after"]] for ep in episodes]).astype(float)
        g = GrowingMap(1, 2, capacity=capacity, params=PUSH_GNG_GROWTH)
        for _ in range(REPLAYS):
            g.fit(rng.permutation(positions)[:, None])
            g.break_sequence()
        arrays = g.to_arrays()
        arrays["params"] = np.array(json.dumps(PUSH_GNG_MOTOR.to_dict()))
        g = GrowingMap.from_arrays(arrays)
        for _ in range(2):
            for ep in episodes:
                m = motor_vector(ep["side"], ep["displacement"])
                for x0, x1, mk in zip(ep["before"], ep["after"], m):
                    if abs(x1 - x0) < STAY:
                        continue
                    # Each push is its own transition (the stick's repositioning between two
                    # pushes is not part of either); the pad after it is "no move".
                    g.fit(np.array([[x0], [x1]]), np.vstack([mk, np.zeros(2)]))
                    g.break_sequence()
        return cls(g)

    def refresh(self) -> None:
        self.dynamics.refresh()
        self._graph = None
        self._edges_version = None

    # -- anticipation (17.10, 17.13) and β (17.12) ------------------------------------------

    @property
    def sensory(self) -> np.ndarray:
        return self.map.sensory[:, 0]

    @property
    def active(self) -> np.ndarray:
        return self.map.active

    def winner(self, x: float) -> int:
        return self.map.winner(np.array([x]))

    def anticipate(self, x: float, side: int, displacement: float, mode: str | None = None) -> float:
        """Where the model expects the ball after pushing it from ``x`` with this command (17.13).

        ``mode`` (default the model's ``anticipation``): ``"population"`` (below),
        ``"chapter"`` (17.13's argmax, smoothed among the neurons next to it:
        :meth:`anticipate_chapter`) or ``"argmax"`` (17.13's s_k as it stands).
        """
        mode = self.anticipation if mode is None else mode
        if mode == "population":
            return self.anticipate_population(x, side, displacement)
        if mode in ("chapter", "argmax"):
            return self.anticipate_chapter(x, side, displacement, smooth=mode == "chapter")[1]
        raise ValueError(f"anticipation must be one of {ANTICIPATIONS}, got {mode!r}")

    def lateral_drive(self, x: float, side: int, displacement: float, sigma: float | None = None) -> np.ndarray:
        """Σ_j (M_kj W_kj) x_j of 17.13 for every neuron k: the activity x_j of 17.10 at the
        sensed place (width ``sigma``, default σ_s; peak 1) carried along each learnt
        connection j→k as far as its motor weight matches the command (17.11), plus the
        implicit "no move" connection k→k of weight SELF_DRIVE. (N,), 0 for inactive slots."""
        return self._drive(x, side, displacement, self.params.sigma_s if sigma is None else sigma)[0]

    def _drive(self, x, side, displacement, sigma) -> tuple[np.ndarray, float]:
        """(17.13's drive per neuron, the strongest single connection's conduction)."""
        g = self.map
        src, dst, m = self._transitions()
        act = self._activity(x, sigma)
        drive = SELF_DRIVE * act
        strongest = 0.0
        if len(src):
            M = motor_vector(side, displacement)
            sm = self.params.sigma_m
            match = np.exp(-np.sum((m - M) ** 2, axis=1) / (2 * sm * sm))
            w = match * g.weight[src, self._slots] * act[src]
            drive = drive + np.bincount(dst, weights=w, minlength=g.capacity)
            strongest = float(w.max())
        return np.where(self.active, drive, 0.0), strongest

    def anticipate_chapter(self, x: float, side: int, displacement: float, smooth: bool = True) -> tuple[int, float]:
        """17.13: k = argmax_k Σ_j (M_kj W_kj) x_j and S_anticip = s_k; returns (k, S_anticip).

        The argmax quantizes the anticipation to the neurons (≈ 1.2 cm apart here), so a
        right anticipation is off by up to half a spacing and a push shorter than a neuron's
        region anticipates either no move or a whole neuron. ``smooth``: S_anticip is the
        drive-weighted mean of s_k over the argmax and the neurons within SMOOTH_RADIUS of it
        (a local average among the top neurons, which keeps it a neighbour's place: never a
        blend of two far destinations, as a global soft-argmax of a two-peaked drive would
        give). Where nothing conducts within σ_s the activity is widened to GAP_SIGMA first,
        as in :meth:`anticipate_population`.
        """
        for sigma in (self.params.sigma_s, GAP_SIGMA):
            drive, strongest = self._drive(x, side, displacement, sigma)
            if strongest >= CONDUCTS:
                break
        k = int(np.argmax(np.where(self.active, drive, -np.inf)))
        s = self.sensory
        if not smooth:
            return k, float(s[k])
        near = self.active & (np.abs(s - s[k]) <= SMOOTH_RADIUS)
        w = np.where(near, drive, 0.0)
        return k, float(w @ s / w.sum()) if w.sum() > 0 else float(s[k])

    def anticipate_population(self, x: float, side: int, displacement: float) -> float:
        """The population-vector anticipation (our deviation from 17.13; docs/decisions.md).

        Every learnt connection i→j conducts in proportion to the activity of i at the sensed
        place (17.10) and to how well its motor weight matches the command (17.11, a Gaussian of
        σ_m); the anticipated move is the conduction-weighted mean of the connections' moves
        s_j − s_i (a population vector over the anticipated activity), against an implicit "no
        move" connection of weight SELF_DRIVE. Each connection contributes its move scaled by the
        part of its own push that the command contains (17.11's inner product on the
        displacement, ⟨d_ij, d⟩ / d_ij², clipped to [0, RATIO_MAX]): the map is locally linear in
        the push, a shorter push of the same kind moves the ball less and a push the other way
        does not move it along this connection at all. Without it every command near a learnt
        one anticipated that one's whole move (only pushes that carried the ball over to another
        neuron leave a connection, so short pushes were over-anticipated by ~1 cm). Where the
        robot never pushed that way nearby (nothing conducts within σ_s), the activity is
        looked at over GAP_SIGMA before concluding that the ball stays.
        """
        src, dst, m = self._transitions()
        if len(src) == 0:
            return float(x)
        M = motor_vector(side, displacement)
        sm = self.params.sigma_m
        match = np.exp(-np.sum((m - M) ** 2, axis=1) / (2 * sm * sm))
        d_k = m[:, 1]
        known = np.abs(d_k) > 1e-3  # a connection whose push had a length to compare with
        ratio = np.where(known, float(displacement) / np.where(known, d_k, 1.0), 1.0)
        move = (self.sensory[dst] - self.sensory[src]) * np.clip(ratio, 0.0, RATIO_MAX)
        for sigma in (self.params.sigma_s, GAP_SIGMA):
            w = match * np.exp(-((self.sensory[src] - x) ** 2) / (2 * sigma**2))
            if w.max(initial=0.0) >= CONDUCTS:
                break
        total = w.sum() + SELF_DRIVE
        return float(x + (w @ move) / total)

    def _transitions(self):
        """The learnt connections with a known motor weight: (from, to, command) arrays."""
        if getattr(self, "_edges_version", None) != self.map.version:
            g = self.map
            src, slot = np.nonzero(self.known_moves)
            self._edges = (src, g.neighbors[src, slot], g.motor[src, slot, : g.motor_dim])
            self._slots = slot
            self._edges_version = g.version
        return self._edges

    def beta(self, anticipated_x: float, sensed_x: float) -> float:
        return bifurcation([anticipated_x], [sensed_x], self.params.sigma_beta)

    # -- value field (17.16–17.20) and the plan (17.14) --------------------------------------

    @property
    def known_moves(self) -> np.ndarray:
        """(N, K): the robot knows a command that moved the ball from i to its k-th neighbour.

        The growth phase's connections carry no motor weight, and a traversed connection only in
        the direction it was traversed (every learnt command has a side component, never 0)."""
        g = self.map
        return (g.neighbors >= 0) & np.any(g.motor[:, :, : g.motor_dim] != 0.0, axis=2)

    @property
    def graph(self) -> ValueGraph:
        if self._graph is None:
            self._graph = ValueGraph(self.map.neighbors, self.map.weight)
        return self._graph

    def value_field(self, reward, gamma: float = DEFAULT_GAMMA) -> np.ndarray:
        """v* of 17.20 over the map graph for a reward per neuron (17.17, 17.22).

        Where the net reward is below −LOST_BELOW, a relevant experience's loss penalty outweighs
        every reward there: the robot expects to lose the ball at that place, and a lost ball
        goes nowhere, so those neurons are absorbing (v_i = R_i, no γ max_j W_ij v_j term).
        Otherwise a large reward beyond a trap would flow back through it (17.20 subtracts a
        penalty only once along a path) and the plan would push the ball across the hole toward
        it. (The far tails of experiences of other traps, a little below zero, are not losses.)
        """
        reward = np.where(self.active, np.asarray(reward, float), 0.0)
        lost = reward < -LOST_BELOW
        if not lost.any():
            return self.graph.solve(reward, gamma)
        return ValueGraph(np.where(lost[:, None], -1, self.map.neighbors), self.map.weight).solve(reward, gamma)

    def planned_commands(self, values, pool_sigma: float = POOL_SIGMA) -> tuple[np.ndarray, np.ndarray]:
        """Per neuron i, m_(i→k_i) of 17.14 with k_i = argmax_j W_ij v_j, and whether it climbs.

        Among the connections a push has traversed (their motor weight is known), the best one
        that climbs gives its own command. A neuron none of whose known pushes climbs follows
        the best connection of any kind (the growth phase's carry no motor weight); its command
        is then the mean of the known pushes from the neurons around it (a Gaussian of
        ``pool_sigma``) that moved the ball the same way.
        """
        g = self.map
        v = np.asarray(values, float)
        nbr = g.neighbors
        rows = np.arange(g.capacity)
        vj = v[np.maximum(nbr, 0)]
        known = self.known_moves
        out = np.zeros((g.capacity, g.motor_dim))
        # Known pushes first.
        score_k = np.where(known, g.weight * vj, -np.inf)
        kk = np.argmax(score_k, axis=1)
        best_k = nbr[rows, kk]
        direct = known[rows, kk] & (v[np.maximum(best_k, 0)] > v) & self.active
        out[direct] = g.motor[rows[direct], kk[direct], : g.motor_dim]
        # Then any connection, with a borrowed command.
        valid = nbr >= 0
        score = np.where(valid, g.weight * vj, -np.inf)
        k = np.argmax(score, axis=1)
        best = nbr[rows, k]
        borrow = ~direct & valid[rows, k] & (v[np.maximum(best, 0)] > v) & self.active
        direction = np.sign(g.sensory[np.maximum(best, 0), 0] - g.sensory[:, 0])
        src, slot = np.nonzero(known)
        move = g.sensory[nbr[src, slot], 0] - g.sensory[src, 0]
        cmds = g.motor[src, slot, : g.motor_dim]
        for i in np.nonzero(borrow)[0]:
            same = np.sign(move) == direction[i]
            w = np.exp(-((g.sensory[src[same], 0] - g.sensory[i, 0]) ** 2) / (2 * pool_sigma**2))
            if w.sum() < 1e-12:
                borrow[i] = False
                continue
            out[i] = (w / w.sum()) @ cmds[same]
        return out, direct | borrow

    def plan(self, x: float, values, policy=None) -> PushPlan | None:
        """The planned increment from ``x`` up the value field.

        17.14 proposes the winner's planned command m_(k_i, i) (``policy``: the
        :meth:`planned_commands` of these values, when planning many steps on one field); the
        robot also considers the pushes it knows from around ``x`` and plain pushes of each side
        and direction, imagines each (17.13) and takes the one whose anticipated place has the
        highest value — so it never plans a push its own model says will not move the ball.
        None at the top of the value field (no push is expected to climb), the equilibrium.
        """
        commands, climbs = policy if policy is not None else self.planned_commands(values)
        here = self.winner(x)
        v = np.asarray(values, float)
        v_here = self._value_at(x, v)
        candidates = [(-1 if c[0] < 0 else 1, float(c[1])) for c in commands[[here]] if climbs[here]]
        src, _, m = self._transitions()
        near = np.abs(self.sensory[src] - x) < POOL_SIGMA
        candidates += [(-1 if c[0] < 0 else 1, float(c[1])) for c in m[near]]
        candidates += [
            (side, step) for side in (-1, 1) for step in (-MAX_STEP, -0.6 * MAX_STEP, 0.6 * MAX_STEP, MAX_STEP)
        ]
        best, best_v, best_x = None, v_here + 1e-9 * max(1.0, abs(v_here)), x
        for side, step in candidates:
            step = float(np.clip(step, -MAX_STEP, MAX_STEP))
            xa = self.anticipate(x, side, step)
            if abs(xa - x) < MIN_MOVE:
                continue
            va = self._value_at(xa, v)
            if va > best_v:
                best, best_v, best_x = (side, step), va, xa
        if best is None:
            return None
        return PushPlan(best[0], best[1], best_x, here)

    def _activity(self, x: float, sigma: float) -> np.ndarray:
        """17.10's bottom-up input at width ``sigma``, peak 1."""
        a = np.exp(-((self.sensory - x) ** 2) / (2 * sigma**2))
        return np.where(self.active, a, 0.0)

    def value_at(self, x: float, values) -> float:
        """The value field read at a place (see :meth:`_value_at`)."""
        return self._value_at(x, values)

    def _value_at(self, x: float, values) -> float:
        """The value field read at a place: the activity-weighted (17.10) mean over neurons."""
        a = self._activity(x, self.params.sigma_s)
        total = a.sum()
        return float(a @ values / total) if total > 0 else float(values[self.winner(x)])

    # -- storage ----------------------------------------------------------------------------

    def to_arrays(self) -> dict:
        return self.map.to_arrays()

    @classmethod
    def from_arrays(cls, arrays) -> "PushingSMS":
        return cls(GrowingMap.from_arrays(arrays))

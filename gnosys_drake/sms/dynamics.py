"""Activation dynamics of the sensorimotor space (equations 17.9–17.15).

To every neuron i of a :class:`~gnosys_drake.sms.growing_map.GrowingMap` belongs an
activation x_i with

* 17.9  τ_x ẋ_i = −x_i + S_i + β Σ_j (M_ij W_ij) x_j          (:meth:`SMSDynamics.step`)
* 17.10 S_i = exp(−‖s_i − S‖² / 2σ_s²) / (√(2π) σ_s)            (:meth:`SMSDynamics.bottom_up`)
* 17.11 M_ij: the match of the current motor command M with the connection's motor weight
  (:meth:`SMSDynamics.motor_match`)
* 17.13 k = argmax_k Σ_j (M_kj W_kj) x_j,  S_anticip = s_k     (:meth:`SMSDynamics.anticipate`)
* 17.12 β = exp(−‖S_anticip − S‖² / 2σ_β²)                     (:func:`bifurcation`)
* 17.14 a = β Σ_i x̂_i m_(k_i, i) + (1 − β) r                   (:meth:`SMSDynamics.action`)
* 17.15 x(t) = x(t−1) + (1/τ_x) F(x(t−1))                      (Euler, time in update steps)

Index conventions. The map stores ``motor[i, slot of j]`` = the command that moved the robot
from i's region to j's. In 17.9 the input to i from j travels along j→i, so M_ij matches M
against m_j→i (``m_in``). In 17.14, m_(k_i, i) is "the command that leads from i toward more
value", i.e. m_i→k_i in our storage.

Choices the chapter leaves open (and why):

* 17.11 as a Gaussian tuning M_ij = exp(−‖m_j→i − M‖² / 2σ_m²). For commands of equal norm
  this is exp((⟨m̂, M̂⟩ − 1)‖M‖²/σ_m²), a monotone function of the chapter's dot product
  ⟨m_ij, M⟩ with a maximum of 1 on a perfect match; unlike the raw dot product it also tells
  a 5 cm from a 14 cm move apart, which anticipation needs, and it never goes negative.
* Anticipation also considers "no move" (an implicit self-connection with motor weight 0):
  with M ≈ 0 the robot anticipates staying where it is, not a jump to some neighbour.
* β is normalised to a peak of 1 (the chapter's 1/(√(2π)σ) factor would make β exceed 1
  for σ < 0.4 and the exploration share 1 − β of 17.14 negative). 17.10 keeps the
  chapter's normalisation: in the linear 17.9 it only scales all activations alike.
* τ_x = 1 update step by default: one SMS update is one sensorimotor step, so 17.15 gives
  x(t) = S(t) + β Σ M W x(t−1) — the previous activity carried across exactly one move by the
  motor-modulated connections, plus the new sensation. τ_x > 1 adds memory of older steps.
* In 17.14 the activations are normalised (x̂ = x / Σx) so that the command has the scale of
  the motor weights whatever the activation level, and neuron i contributes only if its
  best neighbour really climbs (v_k_i > v_i): at the top of the value field the planned
  command is zero, which is the equilibrium the chapter's loop ends in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SMSParams:
    """Widths and time constants of 17.9–17.14, in the units of S and M.

    Defaults suit a map whose neighbouring neurons are ~0.1 units apart and whose moves are
    ~0.1 units long (the spatial map: metres); use :meth:`for_scales` otherwise.
    """

    sigma_s: float = 0.05
    """17.10 width: half a neuron spacing, so the winner dominates but neighbours see it."""
    sigma_m: float = 0.05
    """17.11 tuning width: half a typical move, so a connection conducts only for commands
    within ~±30° and ±50 % of its own."""
    sigma_beta: float = 0.1
    """17.12 width: one neuron spacing. S_anticip = s_k is quantized to the neurons, so even a
    right anticipation is off by up to half a spacing (β ≥ 0.88); one spacing off gives
    β ≈ 0.61, two (a move that did not happen as predicted) β ≈ 0.14."""
    tau_x: float = 1.0
    """17.9 time constant in update steps (see the module doc)."""
    exploration: float = 0.05
    """Scale of the random command r of 17.14 (standard deviation per motor component)."""

    def __post_init__(self):
        for name in ("sigma_s", "sigma_m", "sigma_beta", "exploration"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be > 0")
        if self.tau_x < 1.0:
            raise ValueError("tau_x must be >= 1 update step (a larger Euler step overshoots)")

    @classmethod
    def for_scales(cls, neuron_spacing: float, move_length: float, **kw) -> "SMSParams":
        """Parameters scaled to a map's neuron spacing and typical move length."""
        d = dict(
            sigma_s=0.5 * neuron_spacing,
            sigma_m=0.5 * move_length,
            sigma_beta=neuron_spacing,
            exploration=0.5 * move_length,
        )
        d.update(kw)
        return cls(**d)


def bifurcation(anticipated, sensation, sigma_beta: float) -> float:
    """β of 17.12 (peak 1): agreement of the anticipated and the real sensation."""
    d = np.asarray(anticipated, dtype=np.float64) - np.asarray(sensation, dtype=np.float64)
    return float(np.exp(-float(d @ d) / (2.0 * sigma_beta**2)))


class SMSDynamics:
    """17.9–17.15 on a snapshot of a map (sensory weights, connections, motor weights).

    Call :meth:`refresh` after the map has learnt (it is cheap: O(N·K²) once, no per-step
    cost). All methods are vectorized over the map's (N, K) neighbour table.
    """

    def __init__(self, growing_map, params: SMSParams | None = None):
        self.params = params or SMSParams()
        self.map = growing_map
        self.refresh()

    def refresh(self) -> None:
        g = self.map
        n = g.capacity
        self.n = n
        self.sensory = g.sensory.copy()
        self.active = g.active.copy()
        self.neighbors = g.neighbors.copy()
        self.weight = g.weight.copy()
        self.m_out = g.motor[:, :, : g.motor_dim].copy()
        nbr = self.neighbors
        valid = nbr >= 0
        j = np.where(valid, nbr, 0)
        # mirror[i, k] = slot of i in row j = nbr[i, k]: the incoming connection j→i.
        match = g.neighbors[j] == np.arange(n)[:, None, None]
        mirror = np.argmax(match, axis=2)
        self.valid = valid & match.any(axis=2)
        self.m_in = self.m_out[j, mirror]  # m_j→i, (N, K, dm)
        self.version = g.version

    # ---- 17.10 ----------------------------------------------------------------------
    def bottom_up(self, sensation) -> np.ndarray:
        """S_i of 17.10 for every neuron (0 for inactive slots)."""
        s = self.params.sigma_s
        d2 = np.sum((self.sensory - np.asarray(sensation, dtype=np.float64)) ** 2, axis=1)
        out = np.exp(-d2 / (2.0 * s * s)) / (np.sqrt(2.0 * np.pi) * s)
        return np.where(self.active, out, 0.0)

    # ---- 17.11 ----------------------------------------------------------------------
    def motor_match(self, motor) -> np.ndarray:
        """M_ij of 17.11 as an (N, K) table: input to i from its k-th neighbour j."""
        sm = self.params.sigma_m
        d2 = np.sum((self.m_in - np.asarray(motor, dtype=np.float64)) ** 2, axis=2)
        return np.where(self.valid, np.exp(-d2 / (2.0 * sm * sm)), 0.0)

    def lateral(self, x, motor) -> np.ndarray:
        """Σ_j (M_ij W_ij) x_j of 17.9 for every neuron."""
        x = np.asarray(x, dtype=np.float64)
        xj = x[np.maximum(self.neighbors, 0)]
        return np.sum(self.motor_match(motor) * self.weight * xj, axis=1)

    # ---- 17.9 / 17.15 ---------------------------------------------------------------
    def step(self, x, sensation, motor, beta: float) -> np.ndarray:
        """One Euler step (17.15) of 17.9: x + (1/τ_x)(−x + S_i + β Σ_j M_ij W_ij x_j)."""
        x = np.asarray(x, dtype=np.float64)
        F = -x + self.bottom_up(sensation) + beta * self.lateral(x, motor)
        return np.where(self.active, x + F / self.params.tau_x, 0.0)

    # ---- 17.13 ----------------------------------------------------------------------
    def anticipate(self, x, motor):
        """(k, S_anticip = s_k) of 17.13: the neuron the command M is expected to lead to.

        The implicit self-connection (motor weight 0) lets a neuron anticipate itself when M
        is close to "no move".
        """
        x = np.asarray(x, dtype=np.float64)
        M = np.asarray(motor, dtype=np.float64)
        sm = self.params.sigma_m
        drive = self.lateral(x, M) + np.exp(-float(M @ M) / (2.0 * sm * sm)) * x
        drive = np.where(self.active, drive, -np.inf)
        k = int(np.argmax(drive))
        return k, self.sensory[k].copy()

    def beta(self, anticipated, sensation) -> float:
        """β of 17.12 with this dynamics' σ_β."""
        return bifurcation(anticipated, sensation, self.params.sigma_beta)

    # ---- 17.14 ----------------------------------------------------------------------
    def planned_commands(self, values) -> np.ndarray:
        """m_i→k_i per neuron with k_i = argmax_j W_ij v_j (zero where nothing climbs)."""
        v = np.asarray(values, dtype=np.float64)
        vj = v[np.maximum(self.neighbors, 0)]
        score = np.where(self.valid, self.weight * vj, -np.inf)
        k = np.argmax(score, axis=1)
        rows = np.arange(self.n)
        best = self.neighbors[rows, k]
        climbs = self.valid[rows, k] & (v[np.maximum(best, 0)] > v)
        cmd = self.m_out[rows, k]
        return np.where(climbs[:, None], cmd, 0.0)

    def action(self, x, values, beta: float, rng: np.random.Generator | None = None, noise=None) -> np.ndarray:
        """a of 17.14: β Σ_i x̂_i m_(k_i, i) + (1 − β) r.

        r is ``noise`` if given (a motor vector), else drawn from ``rng`` (normal, standard
        deviation ``params.exploration``); with neither, r = 0.
        """
        x = np.clip(np.asarray(x, dtype=np.float64), 0.0, None)
        total = x.sum()
        planned = (x / total) @ self.planned_commands(values) if total > 0 else 0.0 * self.m_out[0, 0]
        if noise is None:
            dm = self.m_out.shape[2]
            noise = rng.normal(0.0, self.params.exploration, dm) if rng is not None else np.zeros(dm)
        return beta * planned + (1.0 - beta) * np.asarray(noise, dtype=np.float64)

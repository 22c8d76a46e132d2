"""Time-base generator (TBG): the one clock that times every PMP force field.

Equations (``EQUATIONS.md`` §1):

- (17.8)  ξ(t) = 6 (t/τ)⁵ − 15 (t/τ)⁴ + 10 (t/τ)³, a minimum-jerk ramp from 0 to 1 over the
  duration τ (clamped to 0 before the start and to 1 after τ);
- (17.7)  Γ(t) = ξ̇ / (α − ξ), the terminal-attractor gain, guarded with α slightly above 1 so that
  it stays finite at t = τ (the chapter's form is α = 1).

The relaxation (17.6) q̇ = Γ(t) A_int Jᵀ F is, after the change of variable ds = Γ(t) dt, the
autonomous gradient flow dq/ds = A_int Jᵀ F run over the *relaxation time*

    s(t) = ∫₀ᵗ Γ dt' = ln(α / (α − ξ(t))),   s(τ) = S = ln(α / (α − 1)) ≈ 11.5 for α = 1.00001.

This identity is exact; :mod:`gnosys_drake.pmp.relaxation` uses it to integrate stably where Γ is
large (just before τ) and to place the output samples at the times t that the TBG prescribes. For a
field whose workspace gain is κ (F shrinks like e^{−κ s}) the remaining distance is
(1 − ξ/α)^κ · d₀, so κ = 1 gives exactly the minimum-jerk path of (17.8).

All functions are vectorized: ``t`` may be a scalar or an array of any shape.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DEFAULT_ALPHA = 1.00001


def _phase(t, tau: float) -> np.ndarray:
    if tau <= 0.0:
        raise ValueError(f"TBG duration tau must be positive, got {tau}")
    return np.clip(np.asarray(t, dtype=float) / tau, 0.0, 1.0)


def xi(t, tau: float = 1.0) -> np.ndarray:
    """Minimum-jerk time base ξ(t) of (17.8): 0 at t ≤ 0, 1 at t ≥ τ."""
    r = _phase(t, tau)
    return r * r * r * (10.0 + r * (-15.0 + 6.0 * r))


def xi_dot(t, tau: float = 1.0) -> np.ndarray:
    """dξ/dt = 30 r²(1 − r)² / τ with r = t/τ; zero outside [0, τ] (the motion is over)."""
    r = _phase(t, tau)
    return 30.0 * r * r * (1.0 - r) ** 2 / tau


def gamma(t, tau: float = 1.0, alpha: float = DEFAULT_ALPHA) -> np.ndarray:
    """Guarded TBG gain Γ(t) = ξ̇ / (α − ξ) of (17.7); α > 1 keeps it finite at t = τ."""
    if alpha <= 1.0:
        raise ValueError(f"TBG alpha must be > 1 (it guards the 1/(1 − ξ) pole), got {alpha}")
    return xi_dot(t, tau) / (alpha - xi(t, tau))


def relaxation_time(t, tau: float = 1.0, alpha: float = DEFAULT_ALPHA) -> np.ndarray:
    """s(t) = ∫₀ᵗ Γ = ln(α / (α − ξ(t))): how far the gradient flow dq/ds has run by time t."""
    if alpha <= 1.0:
        raise ValueError(f"TBG alpha must be > 1, got {alpha}")
    return np.log(alpha / (alpha - xi(t, tau)))


def time_of_relaxation(s, tau: float = 1.0, alpha: float = DEFAULT_ALPHA) -> np.ndarray:
    """Inverse of :func:`relaxation_time`: the time t at which the flow has run for s.

    ξ = α (1 − e^{−s}); t is then found by Newton's method on the monotone quintic (17.8).
    """
    target = np.clip(alpha * (1.0 - np.exp(-np.asarray(s, dtype=float))), 0.0, 1.0)
    # Bisection-safe Newton: start from the cubic-free guess, a handful of iterations suffice.
    r = np.clip(target, 0.0, 1.0)
    for _ in range(60):
        f = r * r * r * (10.0 + r * (-15.0 + 6.0 * r)) - target
        df = 30.0 * r * r * (1.0 - r) ** 2
        step = np.where(df > 1e-12, f / np.maximum(df, 1e-12), 0.0)
        r_new = np.clip(r - step, 0.0, 1.0)
        if np.all(np.abs(r_new - r) < 1e-15):
            r = r_new
            break
        r = r_new
    # Where Newton stalls (df ≈ 0 at the ends), fall back to bisection.
    lo, hi = np.zeros_like(r), np.ones_like(r)
    bad = np.abs(r * r * r * (10.0 + r * (-15.0 + 6.0 * r)) - target) > 1e-12
    if np.any(bad):
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            above = mid * mid * mid * (10.0 + mid * (-15.0 + 6.0 * mid)) > target
            hi = np.where(above, mid, hi)
            lo = np.where(above, lo, mid)
        r = np.where(bad, 0.5 * (lo + hi), r)
    return r * tau


@dataclass(frozen=True)
class TimeBaseGenerator:
    """The TBG of one motion: duration τ (s) and guard α (> 1)."""

    tau: float = 1.0
    alpha: float = DEFAULT_ALPHA

    def __post_init__(self):
        if self.tau <= 0.0:
            raise ValueError(f"TBG duration tau must be positive, got {self.tau}")
        if self.alpha <= 1.0:
            raise ValueError(f"TBG alpha must be > 1, got {self.alpha}")

    def xi(self, t):
        """ξ(t) of (17.8)."""
        return xi(t, self.tau)

    def xi_dot(self, t):
        """ξ̇(t)."""
        return xi_dot(t, self.tau)

    def gamma(self, t):
        """Γ(t) of (17.7), guarded."""
        return gamma(t, self.tau, self.alpha)

    def relaxation_time(self, t):
        """s(t) = ∫Γ dt."""
        return relaxation_time(t, self.tau, self.alpha)

    @property
    def total_relaxation(self) -> float:
        """S = s(τ) = ln(α / (α − 1))."""
        return float(np.log(self.alpha / (self.alpha - 1.0)))

    def time_of_relaxation(self, s):
        """t(s), the inverse of :meth:`relaxation_time`."""
        return time_of_relaxation(s, self.tau, self.alpha)

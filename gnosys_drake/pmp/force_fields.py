"""Composite PMP force fields, batched over N tasks (``EQUATIONS.md`` §1, "Composite PMP").

Every field yields a joint torque; they are weighted and summed, and one TBG times the sum
(17.6). Per task the fields are:

1. **target** (17.1–17.2): F = K_ext (x_T − x) at the controlled point x (the hand's TCP, or the
   tool's tip when a tool is held); torque Jᵀ F.
2. **orientation** (wrist): a unit axis u fixed in the TCP frame is turned toward a desired
   direction d in the base frame by the moment M = K_ori (R u × d); torque J_ωᵀ M. The KATANA has
   5 joints, so besides a 3-D position only one more orientation degree (e.g. the approach pitch
   in the arm's plane, or the wrist roll) can be met exactly; the field then settles as near as
   it can, a soft preference.
3. **joint_limits** (internal constraint): a soft stop. Inside a margin m of a limit it scales the
   admittance of a joint that moves toward the limit by d/m, d being the distance left, and the
   other joints take up its share (:func:`gnosys_drake.pmp.relaxation.admitted_motion`); so a
   joint slows as it nears the stop and never crosses it, moves freely away from it, and no
   equilibrium more than m from every limit is biased.
4. **posture**: T = K_post (q_rest − q), a soft pull toward a rest posture (redundancy
   resolution); it trades a little target accuracy, so its default weight is 0.
5. **hand**: with a tool held, field 1 acts on the tool tip and this one on the hand (TCP):
   F_h = K_hand (x_hand − p_TCP), e.g. to keep the hand behind the tip along a push direction.

The weights are per task (N, 5) in the order :data:`FIELD_NAMES`; 0 switches a field off.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .kinematics import ChainState, SerialChain, tip_offsets

FIELD_NAMES = ("target", "orientation", "joint_limits", "posture", "hand")


@dataclass(frozen=True)
class FieldWeights:
    """Weights of the composite PMP's fields (0 = off)."""

    target: float = 1.0
    orientation: float = 0.0
    joint_limits: float = 1.0
    posture: float = 0.0
    hand: float = 0.0

    def as_array(self) -> np.ndarray:
        return np.array([self.target, self.orientation, self.joint_limits, self.posture, self.hand])

    @classmethod
    def from_array(cls, w) -> "FieldWeights":
        w = np.asarray(w, dtype=float).ravel()
        if w.shape != (len(FIELD_NAMES),):
            raise ValueError(f"field weights are {len(FIELD_NAMES)} numbers {FIELD_NAMES}, got shape {w.shape}")
        return cls(*map(float, w))


@dataclass(frozen=True)
class FieldGains:
    """Stiffnesses and admittances shared by all tasks (reasons in docs/decisions.md, "PMP").

    ``k_target`` K_ext of (17.1) (per m); ``k_orientation`` the wrist field's stiffness (per rad,
    so 0.01 weighs 1 rad of misalignment like 0.1 m of target error); ``k_hand`` the hand field's;
    ``k_posture`` the joint-space posture stiffness (per rad); ``admittance`` the per-joint share
    a_i of A_int (17.3); ``damping`` μ, the admittance's floor near singularities (m²);
    ``limit_margin`` (rad) where the joint-limit soft stop acts; ``normalized`` chooses A_int:
    True (default) A_int = (H + μ diag(1/a))⁻¹, the admittance that normalises the fields'
    stiffness H so that every achievable direction relaxes at the same unit rate in s (hence
    along the minimum-jerk profile of the TBG); False the classic constant A_int = diag(a).
    ``polar`` expresses the target field's error in cylindrical coordinates about the first
    joint's axis (for pan-first arms like the KATANA; :func:`polar_error`), so the hand swings
    round the base instead of cutting through it.
    """

    k_target: float = 1.0
    k_orientation: float = 0.01
    k_posture: float = 1e-3
    k_hand: float = 1.0
    admittance: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0, 1.0)
    damping: float = 1e-4
    damping_growth: float = 0.3
    limit_margin: float = 0.05
    normalized: bool = True
    polar: bool = True

    def admittance_array(self, n: int) -> np.ndarray:
        a = np.asarray(self.admittance, dtype=float)
        if a.shape != (n,):
            raise ValueError(f"admittance needs {n} entries, got {a.shape}")
        if np.any(a <= 0):
            raise ValueError("admittances must be positive")
        return a


@dataclass
class Task:
    """What N relaxations are asked to do, as batched arrays (see :func:`make_task`)."""

    target: np.ndarray  # (N,3) controlled-point target, base frame
    tip: np.ndarray  # (N,3) controlled point in the TCP frame (zeros: the TCP itself)
    weights: np.ndarray  # (N,5)
    axis: np.ndarray  # (N,3) orientation field: unit axis in the TCP frame
    direction: np.ndarray  # (N,3) orientation field: desired unit direction, base frame
    hand_target: np.ndarray  # (N,3) hand field target, base frame
    rest: np.ndarray  # (N,n) posture field's rest posture
    lower: np.ndarray = field(default=None)  # (n,)
    upper: np.ndarray = field(default=None)  # (n,)

    @property
    def size(self) -> int:
        return self.target.shape[0]

    def take(self, index) -> "Task":
        """The sub-batch ``index`` (indices or a mask)."""
        return Task(
            self.target[index],
            self.tip[index],
            self.weights[index],
            self.axis[index],
            self.direction[index],
            self.hand_target[index],
            self.rest[index],
            self.lower,
            self.upper,
        )


def _unit(v: np.ndarray, what: str) -> np.ndarray:
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, norm, out=np.zeros_like(v), where=norm > 1e-12)


def make_task(
    chain: SerialChain,
    target,
    *,
    tool=None,
    weights=None,
    orientation=None,
    hand_target=None,
    rest=None,
    batch: int | None = None,
) -> Task:
    """Broadcast the user's arguments to a batched :class:`Task`.

    ``target`` (3,) or (N,3); ``tool`` None, a Tool, or tip offsets (3,)/(N,3); ``weights`` a
    FieldWeights, (5,) or (N,5) (default: target + joint limits, plus orientation / hand when their
    goals are given); ``orientation`` (axis_tcp, direction) as (2,3) or (N,6); ``hand_target``
    (3,)/(N,3); ``rest`` (n,)/(N,n), default the middle of the joint ranges.
    """
    target = np.atleast_2d(np.asarray(target, dtype=float))
    if target.shape[-1] != 3:
        raise ValueError(f"a target is a 3-D position, got shape {target.shape}")
    sizes = [target.shape[0], batch or 1]
    tip = tip_offsets(tool)
    if tip.ndim == 2:
        sizes.append(tip.shape[0])
    N = max(sizes)

    if weights is None:
        w = FieldWeights(
            orientation=1.0 if orientation is not None else 0.0,
            hand=1.0 if hand_target is not None else 0.0,
        ).as_array()
    elif isinstance(weights, FieldWeights):
        w = weights.as_array()
    else:
        w = np.asarray(weights, dtype=float)
    if w.shape[-1] != len(FIELD_NAMES):
        raise ValueError(f"field weights are {len(FIELD_NAMES)} numbers {FIELD_NAMES}, got shape {w.shape}")

    if orientation is None:
        ori = np.zeros((N, 6))
    else:
        ori = np.asarray(orientation, dtype=float).reshape(-1, 6)
    axis = _unit(np.broadcast_to(ori[:, :3], (N, 3)).copy(), "axis")
    direction = _unit(np.broadcast_to(ori[:, 3:], (N, 3)).copy(), "direction")

    hand = np.zeros((N, 3)) if hand_target is None else np.asarray(hand_target, dtype=float)
    mid = 0.5 * (chain.lower + chain.upper)
    rest = mid if rest is None else np.asarray(rest, dtype=float)

    def b(a, shape):
        try:
            return np.ascontiguousarray(np.broadcast_to(a, shape), dtype=float)
        except ValueError as err:
            raise ValueError(f"cannot broadcast an argument of shape {np.shape(a)} to the batch {shape}") from err

    return Task(
        target=b(target, (N, 3)),
        tip=b(tip, (N, 3)),
        weights=b(w, (N, len(FIELD_NAMES))),
        axis=axis,
        direction=direction,
        hand_target=b(hand, (N, 3)),
        rest=b(rest, (N, chain.n)),
        lower=chain.lower,
        upper=chain.upper,
    )


def _wrap(a):
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def polar_error(x: np.ndarray, x_t: np.ndarray, pan: np.ndarray, pan_lo: float, pan_hi: float) -> np.ndarray:
    """The target error x_T − x measured in cylindrical coordinates about the pan axis (base z).

    The hand is (ρ, θ, z) with θ its azimuth taken modulo π nearest the pan angle, so ρ is signed
    (negative when the arm leans back over its base); the target is (±r_T, θ_T) on the branch whose
    pan angle ``pan + Δθ`` lies inside the pan limits, preferring the forward branch. The error
    vector is Δρ ê_ρ + ρ Δθ ê_θ + Δz ê_z: it is x_T − x to first order near the target (so the
    equilibrium and the Jacobian stiffness are those of 17.1), but far from it the pull is along
    arcs round the base, so the hand swings round rather than through the arm's own base, and
    the pan turns the short way that stays inside its range.
    """
    r = np.hypot(x[:, 0], x[:, 1])
    phi = np.arctan2(x[:, 1], x[:, 0])
    back = np.abs(_wrap(phi - pan)) > 0.5 * np.pi
    theta = np.where(back, phi + np.pi, phi)
    theta = pan + _wrap(theta - pan)
    rho = np.where(back, -r, r)
    r_t = np.hypot(x_t[:, 0], x_t[:, 1])
    phi_t = np.arctan2(x_t[:, 1], x_t[:, 0])

    def branch(theta_t):
        d = _wrap(theta_t - theta)
        ok = (pan + d >= pan_lo) & (pan + d <= pan_hi)
        for shift in (-2.0 * np.pi, 2.0 * np.pi):
            alt = d + shift
            alt_ok = (pan + alt >= pan_lo) & (pan + alt <= pan_hi)
            d = np.where(~ok & alt_ok, alt, d)
            ok = ok | alt_ok
        return d, ok

    d_fwd, ok_fwd = branch(phi_t)
    d_back, ok_back = branch(phi_t + np.pi)
    use_back = ~ok_fwd & ok_back
    dtheta = np.where(use_back, d_back, d_fwd)
    rho_t = np.where(use_back, -r_t, r_t)
    e_rho = np.stack([np.cos(theta), np.sin(theta), np.zeros_like(theta)], axis=1)
    e_theta = np.stack([-np.sin(theta), np.cos(theta), np.zeros_like(theta)], axis=1)
    dz = x_t[:, 2] - x[:, 2]
    return (rho_t - rho)[:, None] * e_rho + (rho * dtheta)[:, None] * e_theta + dz[:, None] * np.array([0.0, 0.0, 1.0])


class FieldEval(NamedTuple):
    """The composite field at a batch of configurations.

    ``torque`` (N,n) the weighted sum of fields 1, 2, 4, 5 (17.2); ``stiffness`` (N,n,n) its
    Gauss-Newton stiffness Σ wₖ Kₖ JₖᵀJₖ (what a stable implicit step needs); ``force`` (N,3)
    the target field F of (17.1); ``state`` the FK.
    """

    torque: np.ndarray
    stiffness: np.ndarray
    force: np.ndarray
    state: ChainState


def composite_field(chain: SerialChain, q: np.ndarray, task: Task, gains: FieldGains) -> FieldEval:
    """Evaluate the composite field (all fields except the joint-limit soft stop, which shapes the
    admittance: :func:`gnosys_drake.pmp.relaxation.admitted_motion`)."""
    st = chain.state(q, task.tip)
    w = task.weights
    # 1. target field at the controlled point (17.1), mapped by Jᵀ (17.2).
    J = st.jacobian()
    if gains.polar:
        F = gains.k_target * polar_error(st.point, task.target, q[:, 0], task.lower[0], task.upper[0])
    else:
        F = gains.k_target * (task.target - st.point)
    wt = w[:, 0, None]
    T = wt * np.einsum("nkj,nk->nj", J, F)
    H = (wt * gains.k_target)[:, :, None] * np.einsum("nki,nkj->nij", J, J)
    # 2. wrist orientation: moment turning R·u toward d, mapped by J_ωᵀ.
    wo = w[:, 1]
    if np.any(wo != 0.0):
        Jw = st.angular_jacobian()
        u = np.einsum("nij,nj->ni", st.R_tcp, task.axis)
        M = gains.k_orientation * np.cross(u, task.direction)
        T = T + wo[:, None] * np.einsum("nkj,nk->nj", Jw, M)
        # Its stiffness about the current axis: rotations orthogonal to u change u × d.
        P = np.eye(3) - u[:, :, None] * u[:, None, :]
        H = H + (wo * gains.k_orientation)[:, None, None] * np.einsum("nki,nkl,nlj->nij", Jw, P, Jw)
    # 4. posture field in joint space.
    wp = w[:, 3]
    if np.any(wp != 0.0):
        T = T + (wp * gains.k_posture)[:, None] * (task.rest - q)
        H = H + (wp * gains.k_posture)[:, None, None] * np.eye(chain.n)
    # 5. hand field at the TCP (meaningful when a tool is held).
    wh = w[:, 4]
    if np.any(wh != 0.0):
        Jh = st.jacobian(st.p_tcp)
        Fh = gains.k_hand * (task.hand_target - st.p_tcp)
        T = T + wh[:, None] * np.einsum("nkj,nk->nj", Jh, Fh)
        H = H + (wh * gains.k_hand)[:, None, None] * np.einsum("nki,nkj->nij", Jh, Jh)
    return FieldEval(torque=T, stiffness=H, force=F, state=st)

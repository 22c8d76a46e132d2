"""Closed-form kinematics of a serial chain of revolute joints, batched over configurations.

This is the PMP's forward model x = k(q) and its Jacobian J(q) (``EQUATIONS.md`` §1, the terms
of 17.2 and 17.4): each joint frame sits at a fixed (xyz, rpy) origin in its parent's frame and
turns about its own local z axis; a fixed transform puts the tool centre point (TCP) on the last
link. The *controlled point* is the TCP, or, when a tool is held, the tool's tip: a point fixed
in the TCP frame (:class:`Tool`). Everything is numpy over a leading batch axis of N
configurations, because the planner relaxes many targets or many candidate tools at once.

Frames: positions are in the chain's base frame (for the KATANA, ``katana_base``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple, Sequence

import numpy as np


def rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) (fixed axes), the SDFormat/URDF convention."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def transform(xyz: Sequence[float] = (0.0, 0.0, 0.0), rpy: Sequence[float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """A 4x4 homogeneous transform from a translation and roll-pitch-yaw."""
    X = np.eye(4)
    X[:3, :3] = rpy_matrix(rpy)
    X[:3, 3] = np.asarray(xyz, dtype=float)
    return X


@dataclass(frozen=True)
class RevoluteJoint:
    """One joint: its origin in the parent frame, and its limits (rad, rad/s)."""

    name: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    lower: float
    upper: float
    velocity: float = np.inf

    def __post_init__(self):
        if not self.lower < self.upper:
            raise ValueError(f"joint {self.name}: lower limit {self.lower} must be below upper {self.upper}")


@dataclass(frozen=True)
class Tool:
    """A rigid tool held in the hand, e.g. a stick.

    ``X_TS`` is the pose of the tool frame S in the TCP frame T (4x4, the grasp); ``p_S_tip`` is the
    tool's tip in S. Wherever along the stick it was grasped, the chain's controlled point becomes
    the tip, ``p_T_tip = X_TS · p_S_tip``.
    """

    X_TS: np.ndarray = field(default_factory=lambda: np.eye(4))
    p_S_tip: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def tip_in_tcp(self) -> np.ndarray:
        """The tip in the TCP frame (3,)."""
        X = np.asarray(self.X_TS, dtype=float)
        return X[:3, :3] @ np.asarray(self.p_S_tip, dtype=float) + X[:3, 3]

    @classmethod
    def stick(cls, length: float, grasp_from_tip: float, axis_tcp: Sequence[float] = (1.0, 0.0, 0.0)) -> "Tool":
        """A straight stick of ``length`` along its own z axis (S at its centre), held with that axis
        along ``axis_tcp`` (default: the TCP's approach axis x), grasped at ``grasp_from_tip`` metres
        from the tip that points away from the hand."""
        if not 0.0 <= grasp_from_tip <= length:
            raise ValueError(f"grasp_from_tip must lie on the stick (0 … {length}), got {grasp_from_tip}")
        a = np.asarray(axis_tcp, dtype=float)
        a = a / np.linalg.norm(a)
        # Rotation taking S's z onto a (any completion of the frame will do for a point tool).
        helper = np.array([0.0, 0.0, 1.0]) if abs(a[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        x = np.cross(helper, a)
        x /= np.linalg.norm(x)
        y = np.cross(a, x)
        X = np.eye(4)
        X[:3, :3] = np.column_stack([x, y, a])
        # The grasp point is the TCP and the tip lies grasp_from_tip beyond it along a, so the
        # stick's centre is at a · (grasp_from_tip − L/2).
        X[:3, 3] = a * (grasp_from_tip - 0.5 * length)
        return cls(X_TS=X, p_S_tip=np.array([0.0, 0.0, 0.5 * length]))


def tip_offsets(tool, batch: int | None = None) -> np.ndarray:
    """Normalise a tool argument to tip offsets in the TCP frame: None → zeros, Tool → its tip,
    array (3,) or (N, 3) → itself."""
    if tool is None:
        tip = np.zeros(3)
    elif isinstance(tool, Tool):
        tip = tool.tip_in_tcp
    else:
        tip = np.asarray(tool, dtype=float)
        if tip.shape[-1] != 3:
            raise ValueError(f"a tool tip must be a 3-vector in the TCP frame, got shape {tip.shape}")
    if batch is not None:
        tip = np.broadcast_to(tip, (batch, 3))
    return tip


class ChainState(NamedTuple):
    """FK of a batch: everything the force fields need, all in the base frame.

    ``point`` (N,3) controlled point; ``R_tcp`` (N,3,3) TCP rotation; ``p_tcp`` (N,3);
    ``axes`` (N,n,3) joint axes; ``origins`` (N,n,3) joint origins.
    """

    point: np.ndarray
    R_tcp: np.ndarray
    p_tcp: np.ndarray
    axes: np.ndarray
    origins: np.ndarray

    def jacobian(self, point: np.ndarray | None = None) -> np.ndarray:
        """Position Jacobian (N,3,n) of a point fixed to the last link (default: the controlled
        point): column i is zᵢ × (p − oᵢ) for revolute joint i."""
        p = self.point if point is None else point
        return np.cross(self.axes, p[:, None, :] - self.origins).transpose(0, 2, 1)

    def angular_jacobian(self) -> np.ndarray:
        """Angular-velocity Jacobian (N,3,n): the joint axes, for the wrist-orientation field."""
        return self.axes.transpose(0, 2, 1)


class SerialChain:
    """A serial chain of revolute joints about local z, a fixed TCP, and a controlled point."""

    def __init__(self, joints: Sequence[RevoluteJoint], X_last_tcp: np.ndarray, name: str = "chain"):
        if not joints:
            raise ValueError("a chain needs at least one joint")
        self.name = name
        self.joints = tuple(joints)
        self.X_last_tcp = np.asarray(X_last_tcp, dtype=float).copy()
        self._R0 = np.stack([rpy_matrix(j.rpy) for j in self.joints])  # (n,3,3)
        self._p0 = np.array([j.xyz for j in self.joints], dtype=float)  # (n,3)

    # ---- description -------------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joints)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def lower(self) -> np.ndarray:
        return np.array([j.lower for j in self.joints])

    @property
    def upper(self) -> np.ndarray:
        return np.array([j.upper for j in self.joints])

    @property
    def velocity_limits(self) -> np.ndarray:
        return np.array([j.velocity for j in self.joints])

    @property
    def joint_origins(self) -> np.ndarray:
        """(n,3) joint origin translations in the parent frame (for compiled kernels)."""
        return self._p0.copy()

    @property
    def joint_rotations(self) -> np.ndarray:
        """(n,3,3) joint origin rotations in the parent frame (for compiled kernels)."""
        return self._R0.copy()

    def within_limits(self, q, tol: float = 0.0) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        return np.all((q >= self.lower - tol) & (q <= self.upper + tol), axis=-1)

    def random_configurations(self, rng: np.random.Generator, count: int, margin: float = 0.0) -> np.ndarray:
        """``count`` joint vectors uniform inside the limits shrunk by ``margin`` (rad)."""
        lo, hi = self.lower + margin, self.upper - margin
        return lo + (hi - lo) * rng.random((count, self.n))

    # ---- forward kinematics --------------------------------------------------------------------
    def state(self, q, tool=None) -> ChainState:
        """Batched FK. ``q`` (n,) or (N,n); ``tool`` None, a :class:`Tool`, or tip offsets in the TCP
        frame (3,) / (N,3). Always returns batched arrays (N ≥ 1)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        N, n = q.shape
        if n != self.n:
            raise ValueError(f"{self.name}: expected {self.n} joint angles, got {n}")
        R = np.broadcast_to(np.eye(3), (N, 3, 3))
        p = np.zeros((N, 3))
        axes = np.empty((N, n, 3))
        origins = np.empty((N, n, 3))
        c, s = np.cos(q), np.sin(q)
        for i in range(n):
            p = p + R @ self._p0[i]
            M = R @ self._R0[i]  # joint frame before it turns
            axes[:, i] = M[:, :, 2]
            origins[:, i] = p
            # M · Rz(qᵢ) written out by columns: cheaper than a batched 3x3 product.
            ci, si = c[:, i, None], s[:, i, None]
            R = np.stack([M[:, :, 0] * ci + M[:, :, 1] * si, -M[:, :, 0] * si + M[:, :, 1] * ci, M[:, :, 2]], axis=2)
        R_tcp = R @ self.X_last_tcp[:3, :3]
        p_tcp = p + R @ self.X_last_tcp[:3, 3]
        tip = tip_offsets(tool, N)
        point = p_tcp + np.einsum("nij,nj->ni", R_tcp, tip)
        return ChainState(point=point, R_tcp=R_tcp, p_tcp=p_tcp, axes=axes, origins=origins)

    def point(self, q, tool=None) -> np.ndarray:
        """The controlled point k(q): (3,) for a single q, (N,3) for a batch."""
        x = self.state(q, tool).point
        return x[0] if np.ndim(q) == 1 else x

    def rotation(self, q) -> np.ndarray:
        """The TCP rotation in the base frame: (3,3) or (N,3,3)."""
        R = self.state(q).R_tcp
        return R[0] if np.ndim(q) == 1 else R

    def jacobian(self, q, tool=None) -> np.ndarray:
        """Position Jacobian of the controlled point: (3,n) or (N,3,n)."""
        J = self.state(q, tool).jacobian()
        return J[0] if np.ndim(q) == 1 else J

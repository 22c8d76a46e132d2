"""The physical world's camera: object poses and trap positions as the robot sees them, noisy.

:class:`PoseCamera` is a discrete system that takes a frame ``rate`` times a second (the
scenario's ``perception:`` section, :class:`~gnosys_drake.world.scenario.Perception`; default
25 Hz) and holds it until the next. The noise model (docs/decisions.md, "Perception with
noise"): in every frame, independently of the other frames and objects,

- each object's position is the true one plus a Gaussian error of σ_p (default 3 mm) on each
  world axis;
- its orientation is the true one turned by exp([ω]×), ω a Gaussian rotation vector of σ_θ
  (default 1°) on each world axis;
- each trap's x along the groove is the true one plus a Gaussian error of σ_p.

Frame k has its noise from ``numpy.random.default_rng([seed, k])``: the same seed gives the
same perception whatever else evaluates the ports, and every fresh context (a learning episode
that starts from the world's initial state) sees the same frames again, so an episode depends
on nothing before it and worker processes reproduce the serial run exactly (an episode counter
made the pushing exploration depend on the number of workers). Frame 0 is taken at
initialization, frame k at t = k / rate.

The Mind gets only these frames (and averages them: robot/perception_filter.py); the exact poses
stay on the world's ``object_poses_true`` port, for tests, reports and the supervisor.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from .ports import pose_to_vector
from .scenario import Perception


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products of (…, 4) quaternions (w, x, y, z)."""
    aw, ax, ay, az = np.moveaxis(np.asarray(a, float), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.asarray(b, float), -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def quat_from_rotation_vectors(w: np.ndarray) -> np.ndarray:
    """(…, 4) unit quaternions of (…, 3) rotation vectors (axis × angle)."""
    w = np.asarray(w, float)
    angle = np.linalg.norm(w, axis=-1, keepdims=True)
    half = 0.5 * angle
    # sin(θ/2)/θ, with its limit 1/2 at θ = 0.
    scale = np.where(angle > 1e-12, np.sin(half) / np.where(angle > 1e-12, angle, 1.0), 0.5)
    return np.concatenate([np.cos(half), scale * w], axis=-1)


def quat_angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The angle (rad) of the rotation between unit quaternions ``a`` and ``b`` (…, 4)."""
    dot = np.abs(np.sum(np.asarray(a, float) * np.asarray(b, float), axis=-1))
    return 2.0 * np.arccos(np.clip(dot, 0.0, 1.0))


def canonical(q: np.ndarray) -> np.ndarray:
    """Quaternions with w ≥ 0 (q and −q are the same rotation)."""
    q = np.asarray(q, float)
    return np.where(q[..., :1] < 0.0, -q, q)


class PoseCamera(LeafSystem):
    """Frames of the scenario's object poses and trap positions, with seeded Gaussian noise.

    Input ``body_poses`` (the plant's); outputs ``object_poses`` (7n: x, y, z, qw, qx, qy, qz
    per object, in the scenario's order) and ``traps`` (k: x of each trap's centre), both held
    between frames (discrete state, a periodic update at ``perception.rate``)."""

    def __init__(self, body_indices, trap_x, perception: Perception, seed: int):
        super().__init__()
        if perception.rate <= 0.0:
            raise ValueError(f"the camera's rate must be positive, got {perception.rate!r}")
        self._indices = [int(i) for i in body_indices]
        self._traps = np.asarray(trap_x, float).reshape(-1)
        self._perception = perception
        self._seed = int(seed)
        if self._seed < 0:
            raise ValueError(f"the camera's seed must be a non-negative integer, got {seed!r}")
        n = len(self._indices)
        self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        # State: object poses (7n) and traps (k); a trap-less or object-less scenario keeps a
        # zero-size part.
        self.objects_index = self.DeclareDiscreteState(np.tile([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], n))
        self.traps_index = self.DeclareDiscreteState(self._traps.copy())
        self.DeclareStateOutputPort("object_poses", self.objects_index)
        self.DeclareStateOutputPort("traps", self.traps_index)
        period = 1.0 / perception.rate
        self.DeclareInitializationDiscreteUpdateEvent(self._take)
        self.DeclarePeriodicDiscreteUpdateEvent(period, period, self._take)

    @property
    def period(self) -> float:
        return 1.0 / self._perception.rate

    def frame_number(self, t: float) -> int:
        return int(round(t * self._perception.rate))

    def noisy(self, true_poses: np.ndarray, frame: int) -> tuple[np.ndarray, np.ndarray]:
        """Frame ``frame``'s perception of (n, 7) true poses and of the traps: (n, 7), (k,)."""
        rng = np.random.default_rng([self._seed, int(frame)])
        p = self._perception
        n = len(true_poses)
        poses = np.array(true_poses, float).reshape(n, 7)
        dp = rng.normal(0.0, p.position_sigma, (n, 3)) if p.position_sigma > 0 else np.zeros((n, 3))
        dw = rng.normal(0.0, p.orientation_sigma, (n, 3)) if p.orientation_sigma > 0 else np.zeros((n, 3))
        dt = rng.normal(0.0, p.position_sigma, len(self._traps)) if p.position_sigma > 0 else 0.0
        poses[:, :3] += dp
        # The error turns the object in the world frame: q = q_err ⊗ q_true.
        poses[:, 3:] = canonical(quat_multiply(quat_from_rotation_vectors(dw), poses[:, 3:]))
        return poses, self._traps + dt

    def _take(self, context, discrete_state) -> None:
        poses = self.get_input_port(0).Eval(context)
        true = np.array([pose_to_vector(poses[i]) for i in self._indices], float).reshape(-1, 7)
        objects, traps = self.noisy(true, self.frame_number(context.get_time()))
        discrete_state.get_mutable_vector(self.objects_index).SetFromVector(objects.reshape(-1))
        discrete_state.get_mutable_vector(self.traps_index).SetFromVector(traps)

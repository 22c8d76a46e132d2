"""The Mind's perception of the objects and traps: running means of the camera's noisy frames.

The camera (world/perception.py) reports every object pose with σ ≈ 3 mm and 1° of noise, new
in every frame. What the skills read (``GnosysDiagram.output("object_poses")`` and
``"traps"`` in the physical world) is this filter's estimate, made by re-perceiving:

- an object lying still is the mean of its frames since it last moved, up to ``window`` frames
  (then an exponential mean of that span): after k frames its error is σ/√k (16 frames, 0.64 s
  at 25 Hz: 0.75 mm and 0.25°);
- an object starts a new mean when the mean of its last (up to) 3 frames is farther from the
  running mean than GATE standard deviations of their difference would be (a 3-D Gaussian is
  beyond 4.5 σ once in ~4000 frames), or its newest frame alone JUMP standard deviations: it
  moved. The new mean starts from the newest frame (the older ones show where it was: a ball
  put 12 cm along the groove was seen 8 cm off for two frames when the mean restarted from the
  last 3), so a false alarm costs σ;
- the object in the hand is averaged in the hand's (TCP) frame, which the robot knows from its
  own joint angles and base pose (proprioception, exact), while the hand holds still: its pose
  relative to the hand (the tool) is then as good as that of an object lying still. While the
  hand moves (more than HAND_STILL between frames) the object may turn in the grip (a pair of
  joined sticks turns ~3° as it is lifted, slower than the gate sees), so only its last 3
  frames count; the mean grows again once the hand is still. So for every object within
  NEAR_HAND of the moving hand: the robot may be pushing, drawing or lifting it (a stick joined
  to the held one rose 3 cm in a second, too slowly for the gate, and its mean lagged 4.5 mm);
- the traps never move: the mean of all their frames.

With no noise (both sigmas 0) the filter passes the frames through. The filter samples the
camera half a frame after each frame is taken.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import BasicVector, LeafSystem

from ..pmp.katana import katana_chain
from ..skills.reach import arm_base_pose
from ..world.perception import canonical, quat_angle
from ..world.scenario import Perception

WINDOW = 16  # frames averaged at most (then an exponential mean of that span)
RECENT = 3  # frames in the short mean that detects a motion
GATE = 4.5  # standard deviations of (short mean − running mean) that mean "it moved"
JUMP = 6.0  # standard deviations of (newest frame − running mean) that mean "it moved"
HAND_STILL = (0.001, np.deg2rad(0.5))  # m, rad the TCP may move between frames and be still
NEAR_HAND = 1.0  # m: objects whose centre is this close to a moving hand may be moving with it


def _pose(v) -> RigidTransform:
    v = np.asarray(v, float)
    return RigidTransform(Quaternion(v[3:] / np.linalg.norm(v[3:])), v[:3])


def _vector(X: RigidTransform) -> np.ndarray:
    q = X.rotation().ToQuaternion()
    return np.concatenate([X.translation(), canonical([q.w(), q.x(), q.y(), q.z()])])


def _mean(poses: np.ndarray) -> np.ndarray:
    """The mean of a few close (m, 7) poses: positions averaged, quaternions sign-aligned to the
    first, averaged and normalised (exact enough for rotations a few degrees apart)."""
    poses = np.asarray(poses, float).reshape(-1, 7)
    q = poses[:, 3:] * np.where(poses[:, 3:] @ poses[0, 3:] < 0.0, -1.0, 1.0)[:, None]
    qm = q.mean(axis=0)
    return np.concatenate([poses[:, :3].mean(axis=0), canonical(qm / np.linalg.norm(qm))])


class PerceptionFilter(LeafSystem):
    """Inputs ``object_poses`` (the camera's frame), ``traps``, ``held_object``, ``base_pose``,
    ``arm_position_measured``; outputs ``object_poses`` and ``traps`` (the estimates) and
    ``object_frames`` (per object, how many frames its estimate averages: 0 before the first)."""

    def __init__(self, n_objects: int, n_traps: int, perception: Perception, window: int = WINDOW):
        super().__init__()
        self.n, self.k = int(n_objects), int(n_traps)
        self.sigma_p, self.sigma_theta = perception.position_sigma, perception.orientation_sigma
        self.exact = self.sigma_p == 0.0 and self.sigma_theta == 0.0
        self.window = int(window)
        self.chain = katana_chain()
        n, k = self.n, self.k
        self.frame_in = self.DeclareVectorInputPort("object_poses", 7 * n)
        self.traps_in = self.DeclareVectorInputPort("traps", k)
        self.held_in = self.DeclareVectorInputPort("held_object", 1)
        self.base_in = self.DeclareVectorInputPort("base_pose", 3)
        self.arm_in = self.DeclareVectorInputPort("arm_position_measured", 5)
        unit = np.tile([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], n)
        # Per object: its mean (7), the frames it averages, the last RECENT frames (newest
        # first) and how many of them there are, all in its frame of reference: the world, or
        # while it is held, the TCP's. ``held`` which object that is (−1: none).
        self.mean_index = self.DeclareDiscreteState(unit)
        self.count_index = self.DeclareDiscreteState(np.zeros(n))
        self.recent_index = self.DeclareDiscreteState(np.tile(unit, RECENT))
        self.held_index = self.DeclareDiscreteState(np.array([-1.0]))
        self.tcp_index = self.DeclareDiscreteState(np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]))  # at the last frame
        self.traps_index = self.DeclareDiscreteState(np.zeros(k))
        self.traps_count_index = self.DeclareDiscreteState(np.zeros(1))
        period = 1.0 / perception.rate
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.5 * period, self._update)
        self.DeclareVectorOutputPort("object_poses", 7 * n, self._calc_objects)
        self.DeclareVectorOutputPort("traps", k, self._calc_traps)
        self.DeclareStateOutputPort("object_frames", self.count_index)

    # -- frames --------------------------------------------------------------------------------

    def _tcp(self, context) -> RigidTransform:
        """X_WT from the robot's own joint angles and base pose."""
        st = self.chain.state(np.asarray(self.arm_in.Eval(context), float))
        X_AT = RigidTransform(RotationMatrix(st.R_tcp[0]), st.p_tcp[0])
        return arm_base_pose(self.base_in.Eval(context)) @ X_AT

    def _gates(self, m: int, c: int) -> tuple[float, float]:
        spread = np.sqrt(1.0 / m + 1.0 / max(c, 1))
        return GATE * self.sigma_p * spread, GATE * self.sigma_theta * spread

    def _update(self, context, discrete_state) -> None:
        n = self.n
        frame = np.asarray(self.frame_in.Eval(context), float).reshape(n, 7)
        held = int(round(self.held_in.Eval(context)[0]))
        was = int(round(context.get_discrete_state(self.held_index).get_value()[0]))
        mean = context.get_discrete_state(self.mean_index).get_value().reshape(n, 7).copy()
        count = context.get_discrete_state(self.count_index).get_value().copy()
        recent = context.get_discrete_state(self.recent_index).get_value().reshape(RECENT, n, 7).copy()
        X_WT = self._tcp(context)
        tcp = _vector(X_WT)
        last = context.get_discrete_state(self.tcp_index).get_value()
        hand_moved = np.linalg.norm(tcp[:3] - last[:3]) > HAND_STILL[0] or quat_angle(tcp[3:], last[3:]) > HAND_STILL[1]
        # The hand took or let go of an object: its mean and recent frames change frame.
        if was != held:
            for i, to_hand in ((was, False), (held, True)):
                if i < 0:
                    continue
                X = X_WT.inverse() if to_hand else X_WT
                mean[i] = _vector(X @ _pose(mean[i]))
                for r in range(min(int(count[i]), RECENT)):
                    recent[r, i] = _vector(X @ _pose(recent[r, i]))
        for i in range(n):
            z = frame[i] if i != held else _vector(X_WT.inverse() @ _pose(frame[i]))
            z = np.concatenate([z[:3], canonical(z[3:])])
            c = int(count[i])
            if c == 0 or self.exact:
                mean[i], count[i] = z, 1
                recent[:, i] = z
                continue
            recent[1:, i] = recent[:-1, i].copy()
            recent[0, i] = z
            m = min(c + 1, RECENT)
            short = _mean(recent[:m, i])
            gate_p, gate_theta = self._gates(m, c)
            jump_p, jump_theta = (JUMP / GATE) * np.array(self._gates(1, c))
            moved = (
                np.linalg.norm(short[:3] - mean[i, :3]) > gate_p
                or quat_angle(short[3:], mean[i, 3:]) > gate_theta
                or np.linalg.norm(z[:3] - mean[i, :3]) > jump_p
                or quat_angle(z[3:], mean[i, 3:]) > jump_theta
            )
            if moved:
                mean[i], count[i] = z, 1
                recent[:, i] = z
                continue
            near = i == held or np.linalg.norm(frame[i, :3] - tcp[:3]) < NEAR_HAND
            if hand_moved and near and (i != held or was == held):
                mean[i], count[i] = short, m
                continue
            c = min(c + 1, self.window)
            q = z[3:] if z[3:] @ mean[i, 3:] >= 0.0 else -z[3:]
            mean[i, :3] += (z[:3] - mean[i, :3]) / c
            qm = mean[i, 3:] + (q - mean[i, 3:]) / c
            mean[i, 3:] = canonical(qm / np.linalg.norm(qm))
            count[i] = c
        traps = np.asarray(self.traps_in.Eval(context), float)
        tc = context.get_discrete_state(self.traps_count_index).get_value()[0] + 1.0
        tm = context.get_discrete_state(self.traps_index).get_value()
        tm = traps if self.exact else tm + (traps - tm) / tc
        discrete_state.get_mutable_vector(self.mean_index).SetFromVector(mean.reshape(-1))
        discrete_state.get_mutable_vector(self.count_index).SetFromVector(count)
        discrete_state.get_mutable_vector(self.recent_index).SetFromVector(recent.reshape(-1))
        discrete_state.get_mutable_vector(self.held_index).SetFromVector([float(held)])
        discrete_state.get_mutable_vector(self.tcp_index).SetFromVector(tcp)
        discrete_state.get_mutable_vector(self.traps_index).SetFromVector(tm)
        discrete_state.get_mutable_vector(self.traps_count_index).SetFromVector([tc])

    # -- estimates -----------------------------------------------------------------------------

    def _calc_objects(self, context, output: BasicVector) -> None:
        n = self.n
        count = context.get_discrete_state(self.count_index).get_value()
        mean = context.get_discrete_state(self.mean_index).get_value().reshape(n, 7).copy()
        frame = np.asarray(self.frame_in.Eval(context), float).reshape(n, 7)
        held = int(round(context.get_discrete_state(self.held_index).get_value()[0]))
        for i in range(n):
            if count[i] == 0:
                mean[i] = frame[i]  # before the first sample: the camera's frame as it is
            elif i == held:
                mean[i] = _vector(self._tcp(context) @ _pose(mean[i]))
        output.SetFromVector(mean.reshape(-1))

    def _calc_traps(self, context, output: BasicVector) -> None:
        if context.get_discrete_state(self.traps_count_index).get_value()[0] == 0:
            output.SetFromVector(self.traps_in.Eval(context))
        else:
            output.SetFromVector(context.get_discrete_state(self.traps_index).get_value())

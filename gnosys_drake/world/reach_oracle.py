"""Ground truth for reach: closest-approach IK on the shipped KATANA model, by least squares.

This is the experimenter's instrument, never the robot's: tests, benchmarks and the scenario
generator (``generate.py``) use it to say what the arm can physically reach, computed
from Drake's own forward kinematics of ``katana.sdf`` and its joint limits, independently of the
PMP that the Mind reaches with. The Mind must never import it.

:class:`ArmOracle` answers "how close can the tool centre point (or a point on a held tool)
come to this target from this base pose"; :meth:`ArmOracle.reach_radius` turns that into the
horizontal distance from the arm's pan axis within which a target at a given height is reached
(the arm pans nearly all round, so facing the target, reach depends on distance and height).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from scipy.optimize import least_squares

from ..models import add_package, ensure_offline_parsing, package_url
from .plant import ARM_JOINTS
from .scenario import ARM_MOUNT_XYZ, BASE_LENGTH, BASE_WIDTH

# How much a unit of approach-axis error weighs against a metre of position error, when a
# target also fixes the hand's approach direction (e.g. down, to grasp from above).
ORIENTATION_WEIGHT = 0.1
CHASSIS_CLEARANCE = 0.03  # m: the links' radius (2.8-3 cm); their axes keep this from the chassis


class ArmOracle:
    """FK of the KATANA on a base at (x, y, θ), and closest-approach IK by least squares."""

    def __init__(self):
        ensure_offline_parsing()
        self.plant = MultibodyPlant(0.0)
        parser = Parser(self.plant)
        add_package(parser)
        (self.arm,) = parser.AddModelsFromUrl(package_url("katana.sdf"))
        self.plant.WeldFrames(self.plant.world_frame(), self.plant.GetFrameByName("katana_base"))
        self.plant.Finalize()
        self.context = self.plant.CreateDefaultContext()
        self.tcp = self.plant.GetFrameByName("katana_tcp")
        self.lower = np.array([self.plant.GetJointByName(n).position_lower_limits()[0] for n in ARM_JOINTS])
        self.upper = np.array([self.plant.GetJointByName(n).position_upper_limits()[0] for n in ARM_JOINTS])
        self._n = len(ARM_JOINTS)
        self._pad = np.zeros(self.plant.num_positions() - self._n)

    def mount(self, base_pose) -> RigidTransform:
        x, y, th = base_pose
        X_WB = RigidTransform(RotationMatrix.MakeZRotation(th), [x, y, 0.0])
        return X_WB @ RigidTransform(list(ARM_MOUNT_XYZ))

    def _set(self, q) -> None:
        self.plant.SetPositions(self.context, np.concatenate([q, self._pad]))

    def tcp_in_world(self, base_pose, q, offset=(0.0, 0.0, 0.0)) -> np.ndarray:
        """The point at ``offset`` in the TCP frame (the TCP itself by default), in the world."""
        self._set(q)
        # The arm's base is welded at the world origin of this plant: its world is the mount frame.
        return self.mount(base_pose) @ (self.tcp.CalcPoseInWorld(self.context) @ np.asarray(offset, float))

    def closest(
        self,
        base_pose,
        target,
        starts=12,
        seed=0,
        fixed_pan=None,
        offset=(0.0, 0.0, 0.0),
        approach=None,
        avoid_chassis: bool = False,
    ):
        """Joint angles (within limits) whose TCP (or the point ``offset`` in the TCP frame, e.g. a
        held stick's tip) comes closest to ``target``; and that distance. ``approach``: a world
        direction the TCP's approach axis (x) should also point along, weighed by
        ORIENTATION_WEIGHT (the distance returned is the position's alone). ``avoid_chassis``: a
        posture that folds a link into the robot's chassis does not count (:meth:`strikes_chassis`)."""
        rng = np.random.default_rng(seed)
        X_WM = self.mount(base_pose)
        R_WM = X_WM.rotation().matrix()
        local = X_WM.inverse() @ np.asarray(target, float)
        offset = np.asarray(offset, float)
        want = None if approach is None else R_WM.T @ (np.asarray(approach, float) / np.linalg.norm(approach))
        world = self.plant.world_frame()

        def residual(q):
            self._set(q)
            X = self.tcp.CalcPoseInWorld(self.context)
            r = X @ offset - local
            if want is not None:
                r = np.concatenate([r, ORIENTATION_WEIGHT * (X.rotation().matrix()[:, 0] - want)])
            return r

        def jacobian(q):
            self._set(q)
            J = self.plant.CalcJacobianTranslationalVelocity(
                self.context, JacobianWrtVariable.kQDot, self.tcp, offset, world, world
            )[:, : self._n]
            if want is None:
                return J
            Jw = self.plant.CalcJacobianSpatialVelocity(
                self.context, JacobianWrtVariable.kQDot, self.tcp, np.zeros(3), world, world
            )[:3, : self._n]
            x_axis = self.tcp.CalcPoseInWorld(self.context).rotation().matrix()[:, 0]
            # d(x_axis)/dt = ω × x_axis = −[x_axis]× ω
            skew = np.array([[0, -x_axis[2], x_axis[1]], [x_axis[2], 0, -x_axis[0]], [-x_axis[1], x_axis[0], 0]])
            return np.vstack([J, ORIENTATION_WEIGHT * (-skew @ Jw)])

        lo, hi = self.lower.copy(), self.upper.copy()
        if fixed_pan is not None:
            lo[0], hi[0] = fixed_pan - 1e-9, fixed_pan + 1e-9
        found = []
        for _ in range(starts):
            q0 = rng.uniform(self.lower, self.upper)
            if fixed_pan is not None:
                q0[0] = fixed_pan
            result = least_squares(residual, q0, jac=jacobian, bounds=(lo, hi), xtol=1e-12, ftol=1e-12)
            found.append((float(np.linalg.norm(result.fun[:3])), result.x))
        # Of the postures that come as close as the best (to a micrometre), the least bent one
        # (smallest joint angles): a stable choice among the arm's several solutions.
        if avoid_chassis:
            # A posture with a link in the robot's own chassis is not a reach (the wrist would press
            # on it): those solutions come no closer than infinity.
            found = [(d if not self.strikes_chassis(q) else np.inf, q) for d, q in found]
        best_d = min(d for d, _ in found)
        d, q = min(((d, q) for d, q in found if d <= best_d + 1e-6), key=lambda dq: float(np.linalg.norm(dq[1])))
        return q, d

    def strikes_chassis(self, q) -> bool:
        """Whether the links from the elbow to the TCP (their axes, sampled) come within
        CHASSIS_CLEARANCE (the links' radius) of the chassis box, in the mount frame."""
        self._set(q)
        names = ("katana_motor3_link", "katana_motor4_link", "katana_motor5_link")
        frames = [self.plant.GetFrameByName(n) for n in names]
        joints = np.array([f.CalcPoseInWorld(self.context).translation() for f in frames + [self.tcp]])
        t = np.linspace(0.0, 1.0, 6)[:, None, None]
        pts = (joints[:-1] * (1.0 - t) + joints[1:] * t).reshape(-1, 3)
        c = CHASSIS_CLEARANCE
        front = BASE_LENGTH / 2 - ARM_MOUNT_XYZ[0]
        return bool(np.any((pts[:, 0] < front + c) & (np.abs(pts[:, 1]) < BASE_WIDTH / 2 + c) & (pts[:, 2] < c)))

    def reach_band(self, height: float, tolerance: float = 0.005, offset=(0.0, 0.0, 0.0), approach=None):
        """(inner, outer): the horizontal distances from the arm's pan axis between which a
        target at world ``height`` (the base on the floor) is reached within ``tolerance``,
        facing it; to 2 mm. (0, 0) if nowhere. Cached per process (a scan and two bisections,
        about 35 closest-approach solves, 1-2 s)."""
        return _reach_band(
            self,
            round(float(height), 4),
            float(tolerance),
            tuple(round(float(v), 4) for v in offset),
            None if approach is None else tuple(float(v) for v in approach),
        )


SCAN_STEP = 0.06  # m between the distances tried before bisecting (narrower bands would be missed)


@lru_cache(maxsize=256)
def _reach_band(oracle: ArmOracle, height: float, tolerance: float, offset, approach) -> tuple[float, float]:
    # Facing +x from the origin, the target straight ahead of the pan axis at distance rho.
    def reached(rho, starts=8):
        target = np.array([ARM_MOUNT_XYZ[0] + rho, 0.0, height])
        closest = oracle.closest(
            (0.0, 0.0, 0.0), target, starts=starts, offset=offset, approach=approach, avoid_chassis=True
        )
        return closest[1] <= tolerance

    scan = np.arange(0.0, 1.3, SCAN_STEP)
    hits = [rho for rho in scan if reached(rho, starts=6)]
    if not hits:
        return 0.0, 0.0

    def edge(inside, outside):
        while abs(outside - inside) > 0.002:
            mid = 0.5 * (inside + outside)
            inside, outside = (mid, outside) if reached(mid) else (inside, mid)
        return inside

    first, last = hits[0], hits[-1]
    inner = first if first == 0.0 else edge(first, first - SCAN_STEP)
    return float(inner), float(edge(last, last + SCAN_STEP))


@lru_cache(maxsize=1)
def shared_oracle() -> ArmOracle:
    """One oracle per process (building the plant takes a fraction of a second)."""
    return ArmOracle()

"""The imagined run drawn beside the real one (issue 12 item 4): a see-through ghost in the recording.

While the physical world acts a step, the ghost (the mental world's models under ``/drake/imagined``,
drawn at :data:`~gnosys_drake.viz.meshcat.GHOST_OPACITY`) plays what the plan imagined of that step,
over the same stretch of recorded time: the base walks the spatial map's path to the stand the value
field chose (17.19/17.20), the arm goes where the PMP relaxes it for a grasp (17.1–17.5), a pushed ball
slides to where the pushing SMS anticipates it (17.13), a drawn stick to where the draw was imagined,
a held object moves with the hand, a released one rests below it. A reader sees where imagination and
world part; the report's ``steps`` give the same comparison in numbers (mind/outcomes.py).

The ghost starts from the scene as perceived (never the truth) and starts again from what is perceived
when the executive replans. Its keyframes go into the Meshcat recording at the physical world's times
(Meshcat records a transform whenever it is given a time), so ``StaticHtml`` plays both together.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from ..diagram import build_diagram
from ..skills.move import walk_navigation
from ..skills.push_posture import PUSH_TIP_IN_TCP, pushing_postures, pushing_stand_y
from ..world.hand import _quat
from ..world.plant import HOME_POSTURE, initial_object_pose
from ..world.ports import pose_to_vector
from ..world.scenario import Scenario
from .imagination import Imagination

GHOST_PREFIX = "imagined"


def _pose(vector) -> RigidTransform:
    return RigidTransform(_quat(vector[3:7]), vector[:3])


class ImaginedGhost:
    """The mental world's diagram drawn under ``/drake/imagined``, stepped through a plan as imagined."""

    def __init__(self, scenario: Scenario, im: Imagination, meshcat):
        self.im = im
        self.gd = build_diagram(scenario, "mental", meshcat=meshcat, prefix=GHOST_PREFIX)
        self.system = self.gd.world.system
        self.names = scenario.object_names()
        self.keyframes = 0
        self.start_from(scenario)
        self.show(0.0)  # drawn once before the recording begins

    def start_from(self, scenario: Scenario, im: Imagination | None = None) -> None:
        """The imagined state at a plan's start: the scene as perceived, the arm folded, nothing held."""
        self.im = im or self.im
        self.base = np.array(scenario.robot.pose, float)
        self.arm = np.array(HOME_POSTURE, float)
        self.objects = (
            np.concatenate([pose_to_vector(initial_object_pose(scenario, s)) for s in scenario.objects])
            if scenario.objects
            else np.zeros(0)
        )
        self.held: dict[int, RigidTransform] = {}  # object index → its pose in the TCP frame

    def show(self, time: float) -> None:
        """Publish the imagined state as the recording's frame at ``time``."""
        self.gd.context.SetTime(float(time))
        self.gd.world.set_state(self.gd.world_context, base=self.base, arm=self.arm, objects=self.objects)
        self.gd.diagram.ForcedPublish(self.gd.context)
        self.keyframes += 1

    def play(self, step, t0: float, t1: float) -> None:
        """The step as imagined, from ``t0`` (the state before it) to ``t1`` (its imagined outcome)."""
        self.show(t0)
        for fraction, base, arm in self._motion(step):
            if base is not None:
                self.base = base
            if arm is not None:
                self.arm = arm
            self._carry()
            if fraction < 1.0:
                self.show(t0 + fraction * (t1 - t0))
        self._outcome(step)
        self.show(t1)

    # -- what a step does in imagination ------------------------------------------------------

    def _motion(self, step):
        """(fraction of the step's time, base, arm) along the imagined motion; the last at 1.0."""
        if step.skill == "move":
            to = np.asarray(step.args["to"], float)
            # The arm folds for a walk (the Actor folds it too), unless a stick is carried as gripped.
            arm = np.array(HOME_POSTURE, float) if not self._holds_a_stick() else None
            nav = walk_navigation(self.im.spatial, self.base, to[:2])
            way = nav.waypoints if nav.reachable and len(nav.waypoints) > 1 else np.array([self.base[:2], to[:2]])
            legs = np.linalg.norm(np.diff(way, axis=0), axis=1)
            total = float(legs.sum()) or 1.0
            done, heading0 = 0.0, self.base[2]
            for k, leg in enumerate(legs[:-1]):
                done += leg
                a = done / total
                yield a, np.array([way[k + 1][0], way[k + 1][1], heading0 + a * _turn(heading0, to[2])]), arm
            yield 1.0, to.copy(), arm
        elif step.skill in ("grasp", "reach", "place"):
            yield 1.0, None, self._relaxed(step.args["at"])
        elif step.skill == "push" and "path" in step.args:
            yield from self._push(step)
        else:
            yield 1.0, None, None

    def _push(self, step):
        """The pushes as the pushing SMS anticipated them (17.13): the base beside the ball's x
        after each, the stick in the pushing grip (skills/push_posture.py, the PMP's posture),
        its tip behind the ball; lifted out of the groove at the end."""
        a, k = step.args, self._index(step.object)
        facing, end = int(a.get("facing", 1)), int(a.get("to_end") or 1)
        low, high = pushing_postures(self.gd, facing=facing)
        stick = self._index(a["with"])
        if stick is not None and stick in self.held:
            # The pushing grip: the stick along the TCP's −z, its tip GRIP_FROM_TIP from the hand.
            length = self.gd.world.scenario.objects[stick].length
            tip = np.asarray(PUSH_TIP_IN_TCP, float)
            self.held[stick] = RigidTransform(
                RotationMatrix.MakeYRotation(np.pi / 2), tip - 0.5 * length * tip / np.linalg.norm(tip)
            )
        path = [float(x) for x in a["path"]]
        objects = self.gd.world.scenario.objects
        half = 0.5 * objects[stick].thickness if stick is not None else 0.0
        behind = end * (objects[k].radius + half) if k is not None else 0.0
        stand_y = pushing_stand_y(self.gd.world.scenario, facing)
        for i, x in enumerate(path):
            if k is not None:
                self.objects[7 * k] = x
            yield i / len(path), np.array([x - behind, stand_y, facing * np.pi / 2]), low
        yield 1.0, None, high

    def _outcome(self, step) -> None:
        a, k = step.args, self._index(step.object)
        if step.skill == "grasp" and k is not None:
            self.held[k] = self._tcp().inverse() @ _pose(self.objects[7 * k : 7 * k + 7])
        elif step.skill == "push" and k is not None and "anticipated_x" in a:
            self.objects[7 * k] = float(a["anticipated_x"])
        elif step.skill == "push" and k is not None and "draw_to" in a:
            self.objects[7 * k : 7 * k + 3] = np.asarray(a["draw_to"], float)[:3]
        elif step.skill == "couple" and k is not None:
            other = self._index(a.get("with"))
            if other is not None:
                self.held[other] = self._tcp().inverse() @ _pose(self.objects[7 * other : 7 * other + 7])
        elif step.skill == "regrasp" and k is not None:
            # The stick laid down turned (skills/grip.py ``regrasp``), the base at the stand beside it.
            yaw = float(a.get("yaw", 0.0))
            at = np.asarray(a["at"], float)
            self.objects[7 * k : 7 * k + 7] = pose_to_vector(RigidTransform(RotationMatrix.MakeZRotation(yaw), at))
            self.held.pop(k, None)
            self.base = np.asarray(a["stand"], float)
            self.arm = np.array(HOME_POSTURE, float)
        elif step.skill == "drag" and k is not None:
            # The stick dragged nearer on the table (skills/drag.py), the base back where it stood.
            at = np.asarray(a["at"], float)
            self.objects[7 * k : 7 * k + 7] = pose_to_vector(
                RigidTransform(RotationMatrix.MakeZRotation(float(a.get("yaw", 0.0))), at)
            )
            self.arm = np.array(HOME_POSTURE, float)
        elif step.skill == "release":
            for index in list(self.held):
                X_WO = self._tcp() @ self.held.pop(index)
                self.objects[7 * index : 7 * index + 7] = pose_to_vector(self.system.rest_pose(X_WO, index))
        self._carry()

    def _relaxed(self, point) -> np.ndarray:
        """The PMP's posture for the hand at ``point`` from the imagined stand (the executive's forward model)."""
        trials = self.im.trials  # drawing is not imagining: the report's mental trials stay the plan's
        q = self.im.relax_from(tuple(self.base), np.asarray(point, float)[None, :3]).q[0]
        self.im.trials = trials
        return np.asarray(q, float)

    def _carry(self) -> None:
        X_WT = self._tcp()
        for index, X_TO in self.held.items():
            self.objects[7 * index : 7 * index + 7] = pose_to_vector(X_WT @ X_TO)

    def _tcp(self) -> RigidTransform:
        return self.system.tcp_pose(self.base, self.arm)

    def _index(self, name) -> int | None:
        return self.names.index(name) if name in self.names else None

    def _holds_a_stick(self) -> bool:
        return any(self.gd.world.scenario.objects[k].type == "stick" for k in self.held)


def _turn(a: float, b: float) -> float:
    """The signed shortest turn from heading ``a`` to ``b``."""
    return float((b - a + np.pi) % (2.0 * np.pi) - np.pi)

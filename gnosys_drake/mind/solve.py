"""Imagine, then act: ``gnosys-drake solve``.

1. Imagination: the executive composes a plan with the internal models (no physical action).
   An "impossible" outcome is decided here, with its reason, and nothing moves.
2. Action: the plan's skills run in the physical world (the same diagram, the true plant),
   in order. A push watches β; when the world contradicts the pushing model (a trap the robot
   has not experienced), it explores, succeeds or loses the ball, learns an experience field,
   and the executive imagines again from what is now perceived.
3. The report (DESIGN.md's contract): outcome, reason, plan, mental, physical, final.

Success is checked physically, by the robot's own perception: for a grasp, the object is in the
closed gripper and lifted above where it lay; for a stack, the object rests on the other; for a
push, the ball is where the hand reaches it. The robot perceives objects and traps through a
noisy camera (world/perception.py) and its perception filter: it imagines from the scene as it
perceives it (:func:`perceived_scenario`); the report's final state is the truth.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..diagram import build_diagram
from ..robot.affordance import ACTING, JoinAffordance
from ..robot.mind import Mind
from ..skills.couple import ENDS_MET, couple
from ..skills.drag import drag
from ..skills.draw import DRAW_GRIP_FROM_END, draw_in
from ..skills.grip import grasp_for_drawing, grasp_stick, regrasp
from ..skills.move import move
from ..skills.push import GroovePusher
from ..skills.push_by_value import push_to_an_end
from ..skills.reach import BLOCKED, ball_half_gap, object_pose, preshape, reach, ready_approach, release, tcp_pose
from ..world.plant import HOME_POSTURE
from ..world.ports import object_positions
from ..world.scenario import RobotStart, Scenario
from .executive import (
    DOWN,
    REACH_ABOVE,
    Executive,
    Plan,
    _object_point,
    approach_points,
    hand_point,
    joined_tip,
    plan_to_dicts,
)
from .ghost import ImaginedGhost
from .imagination import FLOOR_REACH_START, Imagination, floor_object_boxes, goal_places
from .outcomes import physical_outcome, step_record

MAX_REPLANS = 3
LIFT = 0.12  # m the hand lifts a grasped object to show it is held
ARM_FOLD_SECONDS = 1.0  # to fold the empty arm home before a walk
PLACE_TARGET_MOVED = 0.02  # m: an object to stack on seen this far from where the plan put it has moved
# The robot looks at the scene this long before it imagines: 17 camera frames at 25 Hz, which
# the perception filter averages to σ/4 (0.75 mm, 0.25°; docs/decisions.md "Perception with noise").
LOOK_SECONDS = 0.7


@dataclass
class PhysicalLog:
    actions: int = 0
    explorations: int = 0
    contradictions: int = 0
    sim_seconds: float = 0.0
    wall_seconds: float = 0.0
    failed_attempts: int = 0  # skills that failed in the world and sent the robot back to imagine
    failures: list = field(default_factory=list)  # what the world said each time, in plain words
    resets: list = field(default_factory=list)  # state writes during the task (world/physical.py)
    # The deepest an object sank into the table, groove, floor or walls, sampled every 40 ms
    # (world/penetration.py): m, and which object.
    max_penetration: float = 0.0
    max_penetration_object: str | None = None
    # Each step acted: its imagined outcome beside the physical one (mind/outcomes.py).
    steps: list = field(default_factory=list)
    grasps: list = field(default_factory=list)  # the world's holds and let-gos, with their reasons


class ActionFailed(RuntimeError):
    pass


def imagine(scenario: Scenario, memory) -> tuple[Plan, Imagination]:
    """Plan ``scenario`` (as the robot perceives it: :func:`perceived_scenario`) in imagination."""
    im = Imagination.from_memory(scenario, memory)
    plan = Executive(scenario, im, JoinAffordance.from_memory(memory)).plan()
    return plan, im


def perceived_scenario(scenario: Scenario, gd) -> Scenario:
    """The scenario as the robot perceives it in ``gd`` now: each object's place (x, y) and yaw,
    and each trap's place along the groove, from the Mind's perception (the camera's noisy
    frames, averaged: robot/perception_filter.py); kinds, sizes and colours as the scenario says
    (perceived exactly, for now). The imagination starts from this, never from the true poses."""
    poses = np.asarray(gd.output("object_poses"), float).reshape(-1, 7)
    specs = []
    for spec, (x, y, _, qw, qx, qy, qz) in zip(scenario.objects, poses):
        # A ball has no yaw to see; a stick's or a cylinder's is the perceived one.
        yaw = (
            spec.pose[2]
            if spec.type == "ball"
            else math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        )
        specs.append(replace(spec, pose=(float(x), float(y), float(yaw))))
    traps = np.asarray(gd.output("traps"), float)
    seen_traps = tuple(replace(t, at=float(scenario.table.groove_fraction(x))) for t, x in zip(scenario.traps, traps))
    return replace(scenario, objects=tuple(specs), traps=seen_traps)


def first_look(scenario: Scenario, perception_seed: int | None = None) -> Scenario:
    """What the robot sees of ``scenario`` standing at its start for LOOK_SECONDS (a physical
    world of its own: for imagining only)."""
    gd = build_diagram(scenario, "physical", perception_seed=perception_seed)
    gd.advance(LOOK_SECONDS)
    return perceived_scenario(scenario, gd)


def solve(
    scenario: Scenario,
    memory,
    imagine_only: bool = False,
    seed: int | None = None,
    meshcat=None,
    record: bool = False,
    trace=None,
) -> dict:
    """Imagine, then (unless ``imagine_only``) act; the report as a dict. With ``meshcat`` and
    ``record``, the physical run is recorded (publish it, then ``meshcat.StaticHtml()``). A
    :class:`~gnosys_drake.mind.trace.PhysicalTrace` as ``trace`` receives the physical run's
    samples and step times."""
    rng = np.random.default_rng(scenario.seed if seed is None else seed)
    perception_seed = scenario.seed if seed is None else seed
    log = PhysicalLog()
    # The robot first looks (the physical world's camera, through its perception filter): the
    # imagination starts from the scene as perceived. The report's states are the truth.
    actor = None
    if imagine_only:
        seen = first_look(scenario, perception_seed)
    else:
        actor = Actor(scenario, memory, rng, log, meshcat, trace, perception_seed)
        seen = actor.scenario
    t0 = time.perf_counter()
    plan, im = imagine(seen, memory)
    mental = {"trials": im.trials, "seconds": round(time.perf_counter() - t0, 4)}
    final = {
        "objects": {s.name: [round(v, 4) for v in _initial_xyz(scenario, s.name)] for s in scenario.objects},
        "held": None,
    }
    if not plan.feasible:
        return _report("impossible", plan.reason, plan, mental, log, final)
    if imagine_only:
        return _report("success", plan.reason + " (imagined only)", plan, mental, log, final, imagined=True)
    actor.im = im
    if meshcat is not None:
        actor.ghost = ImaginedGhost(seen, im, meshcat)
    # From here on the physical world changes only by simulation (a write raises).
    actor.gd.begin_task(f"the solve of {scenario.name}")
    if record and actor.gd.visualizers:
        actor.gd.visualizers[0].StartRecording(False)
    outcome, reason = "failed", ""
    current = plan
    wall0 = time.perf_counter()
    for attempt in range(MAX_REPLANS):
        try:
            actor.run(current, attempt)
            ok, why = actor.check_goal()
            outcome, reason = ("success", plan.reason) if ok else ("failed", why)
            break
        except ActionFailed as exc:
            reason = str(exc)
            log.failed_attempts += 1
            log.failures.append(reason)
            replanned = actor.replan()
            if replanned is None or not replanned.feasible:
                outcome = "failed"
                reason = reason if replanned is None else f"{reason}; then {replanned.reason}"
                break
            mental["trials"] += actor.im.trials
            current = replanned
    actor.gd.end_task()
    log.wall_seconds = time.perf_counter() - wall0
    log.sim_seconds = actor.gd.context.get_time()
    log.resets = list(actor.gd.world.resets)
    log.grasps = [f"{t:.2f} s {what}: {why}" for t, what, _, why in actor.gd.world.grasp.events]
    log.max_penetration, _, log.max_penetration_object = actor.gd.world.max_penetration(actor.gd.world_context)
    if record and actor.gd.visualizers:
        actor.gd.visualizers[0].StopRecording()
        actor.gd.visualizers[0].PublishRecording()
    final = actor.final_state()
    return _report(outcome, reason, plan, mental, log, final)


def _initial_xyz(scenario, name):
    return _object_point(scenario, name)


def _report(outcome, reason, plan: Plan, mental, log: PhysicalLog, final, imagined: bool = False) -> dict:
    return {
        "outcome": outcome,
        "reason": reason,
        "plan": plan_to_dicts(plan),
        "mental": mental,
        "physical": {
            "actions": log.actions,
            "explorations": log.explorations,
            "contradictions": log.contradictions,
            "sim_seconds": round(log.sim_seconds, 3),
            "wall_seconds": round(log.wall_seconds, 3),
            "failed_attempts": log.failed_attempts,
            "failures": list(log.failures),
            # Writes of the world's state during the task: 0, the guard refuses them (issue 13).
            "resets": len(log.resets),
            "reset_what": list(log.resets),
            # How deep any object went into a static surface (contact geometry's judge).
            "max_penetration_mm": round(1000.0 * log.max_penetration, 3),
            "max_penetration_object": log.max_penetration_object,
            # Grasps by contact (world/grasp.py): when the hand held and let go, and why.
            "grasps": list(log.grasps),
        },
        # Per step acted, imagined beside real and their difference (issue 12 item 4).
        "steps": list(log.steps),
        "final": final,
        **({"imagined_only": True} if imagined else {}),
    }


class Actor:
    """Runs a plan's skills in the physical world."""

    def __init__(
        self, scenario: Scenario, memory, rng, log: PhysicalLog, meshcat=None, trace=None, perception_seed=None
    ):
        """Build the physical world of ``scenario`` (the truth: only the world is made from it)
        and look for LOOK_SECONDS: ``self.scenario`` is then the scene as perceived, which the
        caller imagines with and sets ``self.im`` from."""
        self.memory, self.rng, self.log = memory, rng, log
        self.im: Imagination | None = None
        self.ghost: ImaginedGhost | None = None  # the imagined run beside the real one, when recorded
        self.gd = build_diagram(
            scenario, "physical", mind=Mind(), meshcat=meshcat, prefix="real", perception_seed=perception_seed
        )
        self.pusher = None
        self.last_plan = None
        # Tools made by coupling (skills/couple.py): name "a+b" -> (the stick the hand holds,
        # the sticks joined to it).
        self.joined_tools: dict[str, tuple[str, tuple[str, ...]]] = {}
        self.draws = []  # skills.draw.DrawResult of each draw, in order
        self._step_base: tuple | None = None  # the base pose the current step began from (run)
        # What the robot knows of joining; a couple the world refuses is learnt from here (the
        # caller's memory is not changed, like the pushing model's experiences in ``im``).
        self.affordance = JoinAffordance.from_memory(memory)
        self.trace = trace
        if trace is not None:
            trace.attach(self.gd)
        self.gd.advance(LOOK_SECONDS)
        self.scenario = perceived_scenario(scenario, self.gd)

    # -- perception -------------------------------------------------------------------------

    def positions(self) -> dict:
        xyz = object_positions(self.gd.output("object_poses"))
        return {s.name: xyz[i] for i, s in enumerate(self.scenario.objects)}

    def held(self) -> str | None:
        i = int(self.gd.output("held_object")[0])
        return None if i < 0 else self.scenario.objects[i].name

    def final_state(self) -> dict:
        """The report's final state: the TRUE object positions (never the Mind's)."""
        xyz = object_positions(self.gd.output("object_poses_true"))
        return {
            "objects": {s.name: [round(float(v), 4) for v in xyz[i]] for i, s in enumerate(self.scenario.objects)},
            "held": self.held(),
        }

    # -- the plan ---------------------------------------------------------------------------

    def run(self, plan: Plan, attempt: int = 0) -> None:
        self.last_plan = plan
        for step in plan.steps:
            start = self.gd.context.get_time()
            self._step_base = tuple(float(v) for v in self.gd.output("base_pose"))
            try:
                getattr(self, f"_do_{step.skill}")(step)
            except ActionFailed as exc:
                self._record(step, start, attempt, exc)
                raise
            self._record(step, start, attempt, None)
            self.log.actions += 1

    def _record(self, step, start: float, attempt: int, failure: ActionFailed | None) -> None:
        """The step's trace mark, its report entry and its ghost. The ghost is only a picture:
        when the step failed, a ghost that cannot be drawn is noted on the failure rather than
        replacing it (the solve must see what the world said)."""
        end = self.gd.context.get_time()
        if self.trace is not None:
            self.trace.mark(step.skill, step.object, start, end)
        self.log.steps.append(self._outcome(step, attempt, None if failure is None else str(failure)))
        if self.ghost is None:
            return
        try:
            self.ghost.play(step, start, end)
        except Exception as exc:
            if failure is None:
                raise
            failure.add_note(f"the imagined ghost of this step could not be drawn: {exc!r}")

    def _outcome(self, step, attempt: int, failed: str | None) -> dict:
        """The step's imagined outcome beside the physical one (mind/outcomes.py): the report's
        side, read from the true poses."""
        names = self.scenario.object_names()
        kind = self.scenario.object(step.object).type if step.object in names else None
        physical = physical_outcome(
            step,
            names,
            self.gd.output("object_poses_true"),
            self.gd.output("base_pose"),
            self.held(),
            self.joined_tools,
        )
        return step_record(step, attempt, physical, kind, failed)

    def replan(self) -> Plan | None:
        """Imagine again from what is perceived now (object places, traps, the robot's pose)."""
        pos = self.positions()
        specs = []
        for s in self.scenario.objects:
            x, y, z = pos[s.name]
            if s.place == "groove" and z < self.scenario.table.groove_floor_z - 0.01:
                return None  # the ball is lost in a trap: nothing more to do
            specs.append(replace(s, pose=(float(x), float(y), s.pose[2])))
        base = tuple(float(v) for v in self.gd.output("base_pose"))
        # The traps as perceived now (the filter's mean of every frame so far).
        traps = perceived_scenario(self.scenario, self.gd).traps
        scenario = replace(self.scenario, objects=tuple(specs), robot=RobotStart(pose=base), traps=traps)
        blocked = self.im.blocked
        self.im = Imagination(scenario, self.im.spatial, self.im.pushing)
        self.im.blocked = blocked  # what the world refused stays refused
        if self.ghost is not None:
            self.ghost.start_from(scenario, self.im)
        self.see_floor()  # as perceived: a stick laid aside on the floor is there now
        return Executive(scenario, self.im, self.affordance).plan()

    def see_floor(self) -> None:
        """Show the spatial map the objects lying on the floor now, for the walks to go round."""
        self.im.spatial.see(floor_object_boxes(self.scenario, self.gd.output("object_poses"), held=self.held()))
        self.im.spatial.keep(goal_places(self.scenario, self.positions(), held=self.held()))

    def check_goal(self) -> tuple[bool, str]:
        goal = self.scenario.goal
        pos = self.positions()
        if goal.type == "grasp":
            z0 = _initial_xyz(self.scenario, goal.object)[2]
            held = self.held() == goal.object
            lifted = (
                pos[goal.object][2]
                > max(z0, self.scenario.table.height if self.scenario.object(goal.object).place != "floor" else 0.0)
                + 0.03
            )
            return (held and lifted), (
                ""
                if held and lifted
                else f"the {goal.object} is {'held but not lifted' if held else 'not in the hand'}"
            )
        if goal.type == "stack":
            o, t = pos[goal.object], pos[goal.target]
            so, st = self.scenario.object(goal.object), self.scenario.object(goal.target)
            on = np.hypot(*(o[:2] - t[:2])) < 0.02 and abs(o[2] - t[2] - so.rest_height() - st.rest_height()) < 0.01
            return on and self.held() is None, "" if on else f"the {goal.object} is not resting on the {goal.target}"
        if goal.type == "push":
            end = self.im.graspable_end(pos[goal.object][0])
            return end != 0, "" if end else "the ball is not within reach at an end"
        if goal.type == "reach":
            d = np.linalg.norm(tcp_pose(self.gd).translation() - pos[goal.object])
            return d < 0.05, "" if d < 0.05 else f"the hand ended {d:.2f} m from the {goal.object}"
        if goal.type == "fetch":
            d = np.hypot(*(pos[goal.object][:2] - np.asarray(goal.place)))
            return (
                d < 0.05 and self.held() is None,
                "" if d < 0.05 else f"the {goal.object} is {d:.2f} m from the place",
            )
        return False, f"unknown goal {goal.type}"

    # -- skills -------------------------------------------------------------------------------

    def _do_move(self, step) -> None:
        to = step.args["to"]
        held = self.held()
        if held is None:
            # Walk with the arm folded: left out over the table where it let go of a tool, the
            # hand sweeps the groove as the base turns round the table's end and knocks the
            # ball out of the place the push brought it to.
            self.gd.command(arm_position=np.array(HOME_POSTURE, float), gripper=[0.0])
            self.gd.advance(ARM_FOLD_SECONDS)
        elif self.scenario.object(held).type != "stick":
            # Carry a ball or a cylinder folded in, the fingers kept closed on it: held out at the
            # grasp's lift, 0.3–0.4 m ahead of the chassis, it struck the walls and the table as
            # the base turned in the passages (a stack across the playground: 13 contradictions
            # and no arrival). A stick cannot be folded in; it is carried as it was grasped.
            self.gd.command(arm_position=np.array(HOME_POSTURE, float))
            self.gd.advance(ARM_FOLD_SECONDS)
        self.see_floor()
        result = move(self.gd, self.im.spatial, to[:2], heading=to[2], rng=self.rng)
        self.log.contradictions += result.contradictions
        self.log.explorations += result.exploration_moves
        if not result.reached:
            raise ActionFailed(f"could not walk to ({to[0]:.2f}, {to[1]:.2f}): {result.reason}")

    def _do_grasp(self, step) -> None:
        name = step.object
        spec = self.scenario.object(name)
        p = self.positions()[name]
        if spec.type == "stick":
            # Across its axis at its perceived yaw (skills/grip.py), chosen so that the grip the
            # stick is for next (pushing, alone or joined to another) follows by moving the arm.
            use, toward = self._stick_use(step)
            index = self.scenario.object_names().index(name)
            if self.held() is None:
                # From the ready posture (the PMP's usual start), not from wherever the arm was
                # left after letting go of another tool: the grasp is imagined and made from it.
                self.gd.command(arm_position=np.array(HOME_POSTURE, float), gripper=[0.0])
                self.gd.advance(ARM_FOLD_SECONDS)
            if use == "draw":
                r, grasp = grasp_for_drawing(self.gd, index, DRAW_GRIP_FROM_END)
            else:
                r, grasp = grasp_stick(self.gd, index, use == "push", toward)
            if grasp is None:
                raise ActionFailed(f"no grasp across the {name} is within the arm's reach from where the robot stands")
            if self.held() != name:
                raise ActionFailed(f"the hand did not close on the {name} ({r.status}, {r.error:.3f} m off)")
            return
        orient = DOWN if spec.type == "cylinder" else None
        if spec.place == "groove":
            # With the lean the PMP takes from the ready posture, where the graspable zone was
            # judged (skills/reach.py ``ready_approach``); None keeps the free wrist.
            orient = ready_approach(self.gd, p)
        grip = hand_point(spec, p)
        self._unfold(grip)
        stopped = self._approach(grip, orient)
        if spec.type == "ball":  # the fingers pre-shaped to go round it (skills/reach.py)
            preshape(self.gd, ball_half_gap(spec, self.scenario.table, spec.place == "groove"))
        r = reach(self.gd, grip, orientation=orient, corrections=1)
        if self.held() != name:
            raise ActionFailed(self._missed(f"the hand did not close on the {name}", r, stopped, grip))
        reach(self.gd, grip + [0.0, 0.0, LIFT], orientation=orient, close_gripper=False, grasp=False)

    def _unfold(self, point) -> None:
        """Before a reach on the floor, bring the arm from the folded walking posture to the PMP's
        own start (imagination.py FLOOR_REACH_START), a joint move straight up and out of the way:
        the reach from there is the one the imagination judged the stand with."""
        if self.im.off_table(point):
            self.gd.command(arm_position=np.asarray(FLOOR_REACH_START, float))
            self.gd.advance(ARM_FOLD_SECONDS)

    def _approach(self, grip, orient):
        """Bring the hand over ``grip`` by the points the imagination judged the stand with
        (executive.py ``approach_points``). Returns the first of those reaches the world stopped
        short ("blocked"), or None: the hand goes on from there (a few cm behind, the last reach
        still gets there), and the step's failure, if it fails, says so."""
        stopped = None
        for point in approach_points(grip, orient, self.scenario.table.height):
            r = reach(self.gd, point, orientation=orient, close_gripper=False, grasp=False)
            stopped = stopped or (r if r.status == BLOCKED else None)
        return stopped

    def _missed(self, what: str, r, stopped, point) -> str:
        """The failure of a step whose last reach ``r`` (to ``point``) missed, in words; if the world
        stopped the arm on the way (``stopped``) or there (``r`` blocked), the imagination is told
        that this stand does not reach ``point`` (the replan then stands elsewhere)."""
        why = f"{what} ({r.status}, {r.error:.3f} m off)"
        if stopped is not None:
            why += f"; the arm was stopped {stopped.error:.3f} m short on its way there (blocked)"
        # On the floor only: by the table a stand is one of few (the groove's, the pushing grip's)
        # and a grasp there that missed was made again from it (docs/decisions.md).
        if (stopped is not None or r.status == BLOCKED) and self.im.off_table(point):
            # Where the step began: pressing on something, the arm pushed the base 3 cm back
            # (floor_reach_000 of seed 101), and the stand refused must be the one walked to.
            self.im.refuse_stand(self._step_base, point)
        return why

    def _do_regrasp(self, step) -> None:
        """Turn the stick on the table so that a grasp of it gives the pushing grip (skills/grip.py
        ``regrasp``: grasped, swung round the pan axis lifted, laid down level, let go), and walk
        along the table to the stand from which it lies across the arm. Planned again from what
        is perceived now, the imagined swing first."""
        self._move_stick_on_table(step, "turn", regrasp, "swing_deg")

    def _do_drag(self, step) -> None:
        """Drag the stick nearer on the table (skills/drag.py: grasped across with the approach
        pitched, pulled along the arm's radial, let go), where the drawing grasp then works.
        Planned again from what is perceived now, the imagined pitch first."""
        self._move_stick_on_table(step, "drag", drag, "pitch_deg")

    def _move_stick_on_table(self, step, verb: str, skill, angle_key: str) -> None:
        """What the regrasp and the drag share: an empty hand, the arm first brought to the ready
        posture (both are imagined from it), the skill given the imagined angle (degrees in the
        plan), and the world's refusal (a RuntimeError of the skill) the step's failure."""
        name = step.object
        if self.held() is not None:
            raise ActionFailed(f"the hand holds the {self.held()}: it cannot {verb} the {name}")
        self.gd.command(arm_position=np.array(HOME_POSTURE, float), gripper=[0.0])
        self.gd.advance(ARM_FOLD_SECONDS)
        angle = step.args.get(angle_key)
        try:
            skill(self.gd, self.scenario.object_names().index(name), None if angle is None else math.radians(angle))
        except RuntimeError as exc:
            raise ActionFailed(str(exc)) from None

    def _stick_use(self, grasp_step) -> tuple[str | None, np.ndarray | None]:
        """What the plan does next with the stick this step grasps: ("push", "draw" or None, the
        perceived far end of the stick it is first joined to, or None)."""
        steps = list(self.last_plan.steps) if self.last_plan else []
        after = steps[steps.index(grasp_step) + 1 :] if grasp_step in steps else []
        name, toward = grasp_step.object, None
        for s in after:
            if s.skill == "couple" and s.object == name and toward is None:
                # The joined tool's far end (executive.py ``joined_tip``), as the plan judged it.
                other = s.args["with"]
                X = object_pose(self.gd, self.scenario.object_names().index(name))
                axis = X.rotation().matrix()[:, 0] * [1.0, 1.0, 0.0]
                toward = joined_tip(
                    X.translation(),
                    axis / np.linalg.norm(axis),
                    self.scenario.object(name).length,
                    self.positions()[other],
                    self.scenario.object(other).length,
                )
            tool = s.args.get("with", "") if s.skill == "push" else ""
            if tool == name or name in tool.split("+"):
                return ("draw" if "draw_to" in s.args else "push"), toward
            if s.skill == "grasp" and s.object == name:
                break
        return None, None

    def _do_reach(self, step) -> None:
        p = self.positions()[step.object]
        # Closed loop once (skills/reach.py ``corrections``): the PD arm sags a centimetre or two
        # held out low, and a place is reached within REACHED_WITHIN or it is not reached.
        point = p + [0.0, 0.0, REACH_ABOVE]
        self._unfold(point)
        r = reach(self.gd, point, close_gripper=False, grasp=False, corrections=1)
        if not r.reached:
            raise ActionFailed(self._missed(f"the hand did not get to the {step.object}", r, None, point))

    def _do_place(self, step) -> None:
        spec = self.scenario.object(step.object)
        place = np.asarray(step.args["at"], float)
        target = step.args.get("on")
        if target is not None:
            # Re-perceived before putting anything on it: a walk may have knocked it away (the
            # place was imagined where it lay then), and the object would be let go onto the floor.
            moved = float(np.hypot(*(self.positions()[target][:2] - place[:2])))
            if moved > PLACE_TARGET_MOVED:
                raise ActionFailed(f"the {target} is not where the plan put the {step.object} ({moved:.2f} m away now)")
        grip = hand_point(spec, place)  # the hand where it holds the object with its centre at the place
        orient = DOWN if spec.type == "cylinder" else None
        self._unfold(grip)
        stopped = self._approach(grip, orient)
        r = reach(self.gd, grip, orientation=orient, close_gripper=False, grasp=False)
        if not r.reached and r.error > 0.01:
            raise ActionFailed(self._missed(f"could not bring the {step.object} to its place", r, stopped, grip))

    def _do_release(self, step) -> None:
        if self.pusher is not None and self.held() == self.joined_tools.get(step.object, (step.object,))[0]:
            self.pusher.put_down()  # lying flat on the table in front, as it was grasped
            self.pusher = None
        release(self.gd)
        self.gd.advance(0.3)
        # Lift the hand clear of what it let go.

        up = tcp_pose(self.gd).translation() + [0.0, 0.0, 0.08]
        reach(self.gd, up, close_gripper=False, grasp=False)

    def _do_couple(self, step) -> None:
        """Join the held stick to another lying on the table, end to end (skills/couple.py), and
        check by their poses that the other comes along: the hand then holds one long tool."""
        held, other = step.object, step.args["with"]
        if self.held() != held:
            raise ActionFailed(f"the hand does not hold the {held}")
        # The grasp's lift may have tilted the stick in the air: first bring the hand back above
        # where it gripped the stick, fingers across the line the stick lay on (its posture at the
        # grip), so the stick hangs level for the carry.
        names = self.scenario.object_names()
        spec = self.scenario.object(held)
        grip = next(
            (
                s.args["at"]
                for s in (self.last_plan.steps if self.last_plan else ())
                if s.skill == "grasp" and s.object == held
            ),
            _initial_xyz(self.scenario, held),
        )
        axis = np.array([np.cos(spec.pose[2]), np.sin(spec.pose[2]), 0.0])
        along = (object_pose(self.gd, names.index(held)).inverse() @ tcp_pose(self.gd).translation())[0]
        hand_at = np.asarray(grip, float) + along * axis + [0.0, 0.0, 0.05]
        # The fingers stay across the stick with the TCP's z as the grasp set it (skills/grip.py
        # chooses its sense so that the joined tool's tip will be on the −z side).
        if np.dot(tcp_pose(self.gd).rotation().matrix()[:2, 2], axis[:2]) < 0.0:
            axis = -axis
        out = couple(self.gd, other, level=(hand_at, axis))
        if not out.joined:
            said = (
                f"the {held} did not join the {other}: with their ends {1000 * out.miss:.0f} mm apart, the {other} "
                f"rose {100 * out.other_rise:.1f} cm as the hand lifted {100 * out.hand_rise:.1f} cm"
            )
            if out.miss <= ENDS_MET:
                # The ends met and did not hold: the world contradicts the expected join. It is
                # evidence like a play trial's; the rule it refutes is gone from the replan.
                self.affordance.add(spec, self.scenario.object(other), False, ACTING)
                self.log.contradictions += 1
                said += "; the robot learns that such sticks need not join"
            raise ActionFailed(said)
        # A join as expected is evidence too (the rule it confirms stands).
        self.affordance.add(spec, self.scenario.object(other), True, ACTING)
        self.joined_tools[f"{held}+{other}"] = (held, (other,))

    def _do_push(self, step) -> None:
        if "draw_to" in step.args:
            self._do_draw(step)
            return
        stick = step.args["with"]
        stick, joined = self.joined_tools.get(stick, (stick, ()))  # a coupled tool: the held part
        if self.held() != stick:
            raise ActionFailed(f"the hand does not hold the {stick}")
        # From the side of the table the plan pushes from (the one the robot holds the stick on);
        # a plan without it pushes from the −y side, where pushing was learnt.
        facing = int(step.args.get("facing", 1))
        self.pusher = GroovePusher(self.gd, stick, step.object, joined=joined, facing=facing)
        try:
            self.pusher.take_stick(in_hand=True)
        except RuntimeError as exc:  # the PMP refused the grip (pushing_postures): a reason, not a crash
            raise ActionFailed(f"the {stick} could not be brought into the pushing grip: {exc}") from None
        # The plan may push toward the end that costs less walking rather than the value field's
        # own choice; then the physical push is driven toward that end, as it was imagined.
        traps_x = self.scenario.trap_x()
        to_end = step.args.get("to_end")
        ball_x = float(self.positions()[step.object][0])
        same = to_end is None or self.im.imagine_push(ball_x, traps_x, facing=facing).end == to_end
        toward = None if same else to_end
        pm = self.im.pushing
        ep = push_to_an_end(
            self.pusher, pm.model, self.im.push_reward(traps_x, toward, facing), self.im.graspable_end, self.rng
        )
        self.log.explorations += ep.explorations
        self.log.contradictions += ep.contradictions
        if ep.lost:
            raise ActionFailed(
                f"the {step.object} fell into a trap at x={ep.path[-1]:.2f}: the world contradicted the pushing model"
            )
        if not ep.end:
            why = f"pushing did not bring the {step.object} within reach ({ep.pushes} pushes)"
            if self.held() != stick:  # the pushes went on without it: say what the world did
                why += f": the {stick} fell from the hand while pushing"
            raise ActionFailed(why)
        if to_end is not None and ep.end != to_end:
            # Exploration after a contradiction took it to the other end: walk there instead.
            raise ActionFailed(
                f"pushing brought the {step.object} to the {'left' if ep.end < 0 else 'right'} end, not the planned one"
            )

    def _do_draw(self, step) -> None:
        """The two-stick paradigm's middle: with the held stick, draw the far stick in until the
        hand reaches it (skills/draw.py), then lay the held stick aside for the release."""
        tool = step.args["with"]
        if self.held() != tool:
            raise ActionFailed(f"the hand does not hold the {tool}")
        try:
            result = draw_in(self.gd, tool, step.object, step.args["draw_to"], avoid=self.scenario.object_names())
        except RuntimeError as exc:  # the drawing grip out of reach, or the stick fell while turning into it
            raise ActionFailed(str(exc)) from None
        self.draws.append(result)
        # Each extra time the tip had to be put down is the world disagreeing with the plan's
        # one smooth draw (the stick slipped away or turned): counted as a contradiction.
        self.log.contradictions += result.placements - 1
        if not result.drawn:
            raise ActionFailed(f"drawing the {step.object} in with the {tool} failed: {result.reason}")

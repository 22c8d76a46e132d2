"""The executive: a goal in, a plan of skills out, composed by mental simulation (section 17.5).

The goal names objects only (grasp the green ball). The executive does not know a script per
scenario: it asks the internal models, through :class:`~gnosys_drake.mind.imagination.Imagination`,

* the PMP: can the hand get to the object from some place the body can stand? If not, by how
  much does it fall short (case b)? — that is the length a tool must add;
* the spatial map: can the body get to that place, and at what walking cost?
* the pushing SMS: where would pushing take a ball in the groove, and is it lost on the way
  over a trap the robot has learnt to fear?

and searches over the ways the world offers: reaching directly; pushing the ball with a stick
long enough (the held stick's reach from the PMP), to an end the value field and the traps
allow, then walking there and reaching; joining two sticks that the robot found join in play;
using a stick that is in reach to bring a longer one within reach. The cheapest plan (fewest
skills, then least walking) wins. When no way works, the outcome is "impossible" with the reason
read off what the models said, decided before any physical action.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..learning.play import GRIP_SIDE
from ..robot.affordance import JoinAffordance
from ..skills.grip import CLOSING_STEEPEST
from ..skills.reach import arm_base_pose
from ..world.scenario import Scenario
from .imagination import Imagination, ImaginedDraw, Stand

DOWN = ((1.0, 0.0, 0.0), (0.0, 0.0, -1.0))  # the hand's approach axis (TCP x) pointing down
GRIP_BELOW_TOP = 0.02  # m: a cylinder is held from above this far below its top (the fingers' middle)
REACH_ABOVE = 0.03  # m over an object's centre the hand goes for a reach goal (the Actor's reach)
REACH_TOLERANCE = 0.005  # m: a PMP that ends this close counts as a reach (the grasp closes over 2 cm)
APPROACH_ABOVE = 0.06  # m: the hand comes to this far above a grip or a place, then goes straight to it
ABOVE_TABLE = 0.10  # m over the table's top: where a hand coming from above turns down


@dataclass
class Step:
    skill: str  # reach, grasp, release, push, move, couple, place, regrasp, drag
    object: str | None = None
    args: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"skill": self.skill, "object": self.object, **_plain(self.args)}


@dataclass
class Plan:
    outcome: str  # "feasible" or "impossible"
    reason: str
    steps: list = field(default_factory=list)
    cost: tuple = (0, 0)

    @property
    def feasible(self) -> bool:
        return self.outcome == "feasible"


def _plain(value):
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_plain(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return round(float(value), 4)
    if isinstance(value, (np.integer,)):
        return int(value)
    return value


def _object_point(scenario: Scenario, name: str, positions=None) -> np.ndarray:
    spec = scenario.object(name)
    if positions is not None and name in positions:
        return np.asarray(positions[name], float)
    x, y, _ = spec.pose
    support = {"floor": 0.0, "table": scenario.table.height, "groove": scenario.table.groove_floor_z}[spec.place]
    return np.array([x, y, support + spec.rest_height()])


def hand_point(spec, centre) -> np.ndarray:
    """Where the hand (TCP) is when it holds the object ``spec`` with its centre at ``centre``:
    a cylinder is gripped from above GRIP_BELOW_TOP under its top, a ball at its centre. The
    imagined reaches and the Actor's grasps and placements use the same point, so a place the
    imagination reaches is the place the hand goes to."""
    centre = np.asarray(centre, float)
    if spec.type == "cylinder":
        return centre + [0.0, 0.0, spec.rest_height() - GRIP_BELOW_TOP]
    return centre


def joined_tip(centre, axis, length: float, other_centre, other_length: float) -> np.ndarray:
    """The far end of the tool that holding the stick (``centre``, horizontal unit ``axis``,
    ``length``) and putting it end to end with the other (``other_centre``, ``other_length``) makes,
    in the frame of the stick as it lies now (skills/couple.py: the held stick's facing end meets
    the other's, collinear): along its axis, its length / 2 + the other's length from its centre on
    the other's side. What a grasp for coupling is judged with (the end on the TCP's −z side, the
    pushing postures for that tip), by the executive and the Actor alike. The other's far end where
    it lies now is farther by the gap between the two: two sticks 0.30 m apart gave a tip 0.30 m
    too far for the pushing postures, and no grasp from where the plan stood (magnetic_sticks_002
    of seed 15)."""
    centre, axis = np.asarray(centre, float), np.asarray(axis, float)
    side = 1.0 if float(np.dot((np.asarray(other_centre, float) - centre)[:2], axis[:2])) >= 0.0 else -1.0
    return centre + side * (length / 2 + other_length) * axis


def approach_points(grip, orientation, table_height: float) -> list[np.ndarray]:
    """Where the hand goes, in order, before it goes straight to ``grip`` (the Actor's grasps and
    placements; the imagination relaxes through the same points from the folded arm): APPROACH_ABOVE
    over it; from above (``orientation`` DOWN), first turned down high over it, at least ABOVE_TABLE
    over the table's top: turned low, the fingers sweep an arc out of the folded posture, and beside
    the table (a cylinder on the floor 11 cm from its edge) they came down on its top, the arm stuck
    0.44 m from the grip."""
    pre = np.asarray(grip, float) + [0.0, 0.0, APPROACH_ABOVE]
    if orientation is DOWN and pre[2] < table_height + ABOVE_TABLE:
        return [np.array([pre[0], pre[1], table_height + ABOVE_TABLE]), pre]
    return [pre]


def _outside(scenario: Scenario, name: str) -> bool:
    x, y, _ = scenario.object(name).pose
    half = scenario.playground.size / 2
    return abs(x) > half or abs(y) > half


class Executive:
    """Plans a scenario's goal with the robot's imagination."""

    def __init__(self, scenario: Scenario, imagination: Imagination, affordance: JoinAffordance | None = None):
        self.scenario = scenario
        self.im = imagination
        self.affordance = affordance if affordance is not None else JoinAffordance()

    # -- public -------------------------------------------------------------------------------

    def plan(self) -> Plan:
        goal = self.scenario.goal
        if goal is None:
            return Plan("impossible", "the scenario has no goal")
        for name in filter(None, (goal.object, goal.target)):
            if _outside(self.scenario, name):
                x, y, _ = self.scenario.object(name).pose
                return Plan(
                    "impossible",
                    f"the {name.replace('_', ' ')} lies outside the playground (at x={x:.2f}, y={y:.2f} m), beyond "
                    "the walls the robot cannot pass",
                )
        start = tuple(self.scenario.robot.pose)
        if goal.type in ("grasp", "reach"):
            return self._get(goal.object, start, close=goal.type == "grasp")
        if goal.type == "push":
            return self._get(goal.object, start, close=False, push_only=True)
        if goal.type == "stack":
            return self._stack(goal.object, goal.target, start)
        if goal.type == "fetch":
            return self._fetch(goal.object, goal.place, start)
        return Plan("impossible", f"unknown goal type {goal.type}")

    # -- getting an object into the hand ------------------------------------------------------

    def _direct(self, name: str, start, orientation=None, close: bool = True):
        """The stand from which the hand gets ``name`` (grasps it, or, ``close`` False, reaches
        it), and the object's point. On the floor, judged at the Actor's own points: a grasp through
        its approach, a reach REACH_ABOVE the object's centre (solve.py ``_do_reach``)."""
        point = _object_point(self.scenario, name)
        hand, via = hand_point(self.scenario.object(name), point), None
        if self.im.off_table(point):
            if close:
                via = approach_points(hand, orientation, self.scenario.table.height)
            else:
                hand = point + [0.0, 0.0, REACH_ABOVE]
        stand = self.im.best_stand(start, hand, orientation=orientation, via=via)
        return stand, point

    def _get(self, name: str, start, close: bool = True, push_only: bool = False) -> Plan:
        spec = self.scenario.object(name)
        # A cylinder is taken from above (the Actor's grasp): imagined with the hand turned down,
        # or a stand judged with a free wrist fell 8 mm short of it physically.
        above = close and spec.type == "cylinder"
        stand, point = self._direct(name, start, orientation=DOWN if above else None, close=close)
        if stand is None:
            return Plan("impossible", f"there is nowhere the robot can stand near the {name.replace('_', ' ')}")
        if stand.reach_distance <= REACH_TOLERANCE and not push_only:
            steps = [
                Step("move", None, {"to": stand.pose, "walk_neurons": stand.walk_neurons}),
                Step("grasp" if close else "reach", name, {"at": point, **({"from": "above"} if above else {})}),
            ]
            return Plan(
                "feasible",
                f"the {name.replace('_', ' ')} is within the hand's reach from a place the robot can walk to",
                steps,
                (len(steps), stand.walk_neurons),
            )
        if spec.place != "groove":
            return Plan(
                "impossible",
                f"the {name.replace('_', ' ')} is {stand.reach_distance:.2f} m beyond the hand's reach from every "
                "place the robot can stand",
            )
        return self._push_then_get(name, start, stand.reach_distance, close, push_only)

    def _push_then_get(self, ball: str, start, shortfall: float, close: bool, push_only: bool) -> Plan:
        """The ball lies in the groove out of reach: push it with a tool to an end, then get it."""
        traps = self.scenario.trap_x()
        ball_x = self.scenario.object(ball).pose[0]
        survey = self._survey_tools(start, exclude=ball)
        tools = survey.options
        if not tools:
            return Plan("impossible", self._no_tool_reason(ball, shortfall, survey))
        # Each tool is held on one side of the table, and the robot pushes from that side
        # (skills/push.py ``pushing_facing``): walking round the table with the stick is never
        # cheaper than not walking. Where can the ball be pushed from there? The value field's
        # choice first, then each end.
        facings = sorted({self.im.pushing_facing(t["stand"]) for t in tools})
        imagined_by = {}
        for facing in facings:
            imagined = [self.im.imagine_push(ball_x, traps, facing=facing)]
            for end in (-1, 1):
                if imagined[0].end != end:
                    imagined.append(self.im.imagine_push(ball_x, traps, toward=end, facing=facing))
            imagined_by[facing] = imagined
        imagined = [p for f in facings for p in imagined_by[f]]
        good = [(f, p) for f in facings for p in imagined_by[f] if p.end and not p.lost]
        if not good:
            lost = sorted({p.lost_at for p in imagined if p.lost})
            if len(lost) >= 2:
                fr = ", ".join(f"{self.scenario.table.groove_fraction(t):.2f}" for t in lost)
                return Plan(
                    "impossible",
                    f"traps at {fr} of the groove block both ends: pushing the {ball.replace('_', ' ')} either way "
                    "drops it into a trap",
                )
            return Plan(
                "impossible",
                f"pushing cannot bring the {ball.replace('_', ' ')} within reach at either end of the groove",
            )
        best = None
        for facing, push in good:
            end_stand = self.im.stands_at_ends[push.end]
            final = np.array(
                [
                    push.path[-1],
                    self.scenario.table.center[1],
                    self.scenario.table.groove_floor_z + self.scenario.object(ball).radius,
                ]
            )
            if self.im.hand_reach(end_stand, [final])[0] > REACH_TOLERANCE:
                continue
            # The walk to the end starts where the push leaves the robot: at the pushing stand
            # beside the ball's last place, on the side it pushed from (the spatial map says
            # what that walk costs from either side).
            walk_end = self.im.walk(self.im.pushing_stand(push.path[-1], facing), end_stand)
            if not walk_end.reachable:
                continue
            for tool in tools:
                if self.im.pushing_facing(tool["stand"]) != facing:
                    continue
                cost = (len(tool["steps"]) + 3, tool["walk"] + len(walk_end.neurons))
                # Away from the traps first (the chapter's rule, Fig. 17.13): a push toward a trap
                # that the pushing SMS anticipates stopping short of it is taken only when no push
                # away from every trap is possible; the walk's cost decides between equals (on a
                # map learnt by bumping, trap_case_3's walk from the −x end was 3 neurons shorter,
                # 4 cm longer, and the push went toward the trap and stopped 7 cm before it).
                rank = (any((t - ball_x) * push.end > 0 for t in traps), *cost)
                if best is None or rank < best[0]:
                    best = (rank, push, tool, end_stand, final, len(walk_end.neurons), facing)
        if best is None:
            return Plan(
                "impossible",
                f"after pushing, the robot can reach the {ball.replace('_', ' ')} from no end of the table it can "
                "walk to",
            )
        rank, push, tool, end_stand, final, walk, facing = best
        cost = rank[1:]
        side = "left (−x)" if push.end < 0 else "right (+x)"
        steps = list(tool["steps"])
        steps.append(
            Step(
                "push",
                ball,
                {
                    "with": tool["name"],
                    "to_end": push.end,
                    "pushes": push.pushes,
                    "anticipated_x": push.path[-1],
                    "path": push.path,  # the ball's x after each imagined push (the ghost plays it)
                    "facing": facing,
                    "stand": self.im.pushing_stand(ball_x, facing),
                },
            )
        )
        steps.append(Step("release", tool["name"]))
        if not push_only:
            steps.append(Step("move", None, {"to": end_stand, "walk_neurons": walk}))
            steps.append(Step("grasp" if close else "reach", ball, {"at": final}))
        trap_note = ""
        if traps and any(p.lost for p in imagined):
            lost = [p for p in imagined if p.lost][0]
            at = self.scenario.table.groove_fraction(lost.lost_at)
            trap_note = f"; pushing the other way would drop it into the trap at {at:.2f}"
        turn_note = ""
        if any(st.skill == "regrasp" for st in tool["steps"]):
            turn_note = " once it is turned on the table (no grasp of it as it lies gives the pushing grip)"
        dragged = next((st.object for st in tool["steps"] if st.skill == "drag"), None)
        if dragged is not None:
            turn_note = (
                f" once the {_words(dragged)}, too far in for the drawing grasp, is dragged nearer on the table and "
                "draws it in"
            )
        reason = (
            f"the {ball.replace('_', ' ')} is out of reach in the groove; the {tool['name'].replace('_', ' ')} "
            f"({tool['length']:.2f} m) can push it {side} to where the hand reaches it{turn_note}, from the table's "
            f"{'−y' if facing > 0 else '+y'} side{trap_note}"
        )
        return Plan("feasible", reason, steps, cost)

    def _survey_tools(self, start, exclude: str) -> "ToolSurvey":
        """Ways to hold a stick long enough to push with, the PMP of arm + tool deciding what is
        long enough (``Imagination.push_shortfall``, one batch for every stick and pair): one
        lying in reach; two sticks that join (if the robot learnt that they do); a long one drawn
        within reach by a short one (``Imagination.imagine_draw``). Also what was found on the
        way, for the reason when there is no way."""
        sticks = [s for s in self.scenario.objects if s.type == "stick" and s.name != exclude]
        survey = ToolSurvey(sticks)
        for s in sticks:
            stand, point = self._direct(s.name, start)
            if stand is not None:
                survey.reach[s.name] = (stand, point)
        pairs = list(itertools.combinations(sticks, 2))
        need = self.im.push_shortfall([s.length for s in sticks] + [a.length + b.length for a, b in pairs])
        survey.short = {s.name: float(need[k]) for k, s in enumerate(sticks)}
        survey.pair_short = {(a.name, b.name): float(need[len(sticks) + k]) for k, (a, b) in enumerate(pairs)}
        options = survey.options
        for s in sticks:
            if survey.long_enough(s.name) and survey.in_reach(s.name):
                option = self._pushing_grip_option(start, s, *survey.reach[s.name])
                if option is None:
                    survey.no_pushing_grasp.append(s)
                else:
                    options.append(option)
        for a, b in pairs:
            if survey.long_enough(a.name) or survey.long_enough(b.name):
                continue  # one alone will do
            if survey.pair_short[(a.name, b.name)] > REACH_TOLERANCE or not self._join_known(a, b):
                continue
            if survey.in_reach(a.name) and survey.in_reach(b.name):
                # Either stick may be the one carried to the other: the first order whose grasp
                # for coupling the Actor's planner finds (else neither is: no way to join them).
                way = None
                for x, y in ((a, b), (b, a)):
                    sx, px = survey.reach[x.name]
                    _, py = survey.reach[y.name]
                    found = (x, y, px, py, *self._coupling_stand(start, sx, x, px, py, y))
                    if found[-1]:
                        way = found
                        break
                if way is None:
                    survey.no_coupling_grasp.append((a, b))
                    continue
                a, b, pa, pb, grip_pose, grip_walk, _ = way
                sb = survey.reach[b.name][0]
                joined = f"{a.name}+{b.name}"
                options.append(
                    {
                        "name": joined,
                        "length": a.length + b.length,
                        "stand": sb.pose,
                        "walk": grip_walk + sb.walk_neurons,
                        "steps": [
                            Step("move", None, {"to": grip_pose, "walk_neurons": grip_walk}),
                            Step("grasp", a.name, {"at": pa}),
                            Step("couple", a.name, {"with": b.name, "at": pb, "length": a.length + b.length}),
                        ],
                    }
                )
        for short, long_ in itertools.permutations(sticks, 2):
            if not survey.long_enough(long_.name) or not survey.in_reach(short.name) or survey.in_reach(long_.name):
                continue  # nothing to draw with, nothing worth drawing, or no need: the single stick covers it
            point = _object_point(self.scenario, long_.name)
            found = self._drawing_way(start, short, long_, survey, point)
            if found is None:
                continue
            stand, drag, draw_stand, draw = found
            steps = [Step("move", None, {"to": stand.pose, "walk_neurons": stand.walk_neurons})]
            at = survey.reach[short.name][1]
            if drag is not None:  # too far in for the drawing grasp: dragged nearer on the table first
                at = np.array([drag.laid[0], drag.laid[1], at[2]])
                steps.append(
                    Step(
                        "drag",
                        short.name,
                        {
                            "grip": drag.grasp.at,
                            "to": drag.to,
                            "pitch_deg": math.degrees(drag.pitch),
                            "shift": drag.shift,
                            "at": at,
                            "yaw": drag.laid[2],
                        },
                    )
                )
            steps.append(Step("grasp", short.name, {"at": at}))
            walk = stand.walk_neurons
            if draw_stand is not stand:  # along the table's side, the short stick in the hand
                steps.append(Step("move", None, {"to": draw_stand.pose, "walk_neurons": draw_stand.walk_neurons}))
                walk += draw_stand.walk_neurons
            steps += [
                Step("push", long_.name, {"with": short.name, "draw_to": draw.drawn}),
                Step("release", short.name),
                Step("grasp", long_.name, {"at": draw.drawn}),
            ]
            options.append(
                {"name": long_.name, "length": long_.length, "stand": draw_stand.pose, "walk": walk, "steps": steps}
            )
        return survey

    def _pushing_grip_option(self, start, stick, stand: Stand, point) -> dict | None:
        """The steps that get ``stick`` into a grasp the pushing grip follows from
        (``Imagination.pushing_grip``, the Actor's own grasp planner): walk to its stand and grasp
        it; or walk to the stand along the table from which it lies across the arm; or, when no
        grasp of it as it lies gives the pushing grip (a stick pointing at the arm), turn it on the
        table first (a ``regrasp``), then grasp it again from where it lies across the arm. If
        none is found from its stand, the same from the other stands beside the table the body
        can walk to (:meth:`_other_grip_stand`); None if from none (the stick cannot be had)."""
        way = self._grip_from(start, stick, stand)
        if way is None:
            found = self._other_grip_stand(start, stick, stand, point)
            if found is None:
                return None
            stand, way = found
        if way.regrasp is None:
            if way.stand != tuple(stand.pose):
                stand = Stand(way.stand, len(self.im.walk(start, way.stand).neurons), 0.0, 0.0)
            return {
                "name": stick.name,
                "length": stick.length,
                "stand": stand.pose,
                "walk": stand.walk_neurons,
                "steps": [
                    Step("move", None, {"to": stand.pose, "walk_neurons": stand.walk_neurons}),
                    Step("grasp", stick.name, {"at": way.grasp.at}),
                ],
            }
        turn = way.regrasp
        nav = self.im.walk(stand.pose, way.stand)
        along = len(nav.neurons) if nav.reachable else 0
        laid = np.array([turn.laid[0], turn.laid[1], self.scenario.table.height + stick.rest_height()])
        steps = [
            Step("move", None, {"to": stand.pose, "walk_neurons": stand.walk_neurons}),
            Step(
                "regrasp",
                stick.name,
                {
                    "grasp": turn.first.family,
                    "swing_deg": math.degrees(turn.swing),
                    "out": turn.out,
                    "at": laid,
                    "yaw": turn.laid[2],
                    "stand": way.stand,
                    "walk_neurons": along,
                },
            ),
            Step("grasp", stick.name, {"at": way.grasp.at}),
        ]
        return {
            "name": stick.name,
            "length": stick.length,
            "stand": way.stand,
            "walk": stand.walk_neurons + along,
            "steps": steps,
        }

    def _grip_from(self, start, stick, stand: Stand):
        """``Imagination.pushing_grip`` of ``stick`` from ``stand``, if the body can walk from
        ``start`` to where that way grasps it from (a stand along the table the map connects no
        path to is no way); else None."""
        way = self.im.pushing_grip(stand.pose, stick)
        if way is None or way.regrasp is not None or way.stand == tuple(stand.pose):
            return way
        return way if self.im.walk(start, way.stand).reachable else None

    def _other_grip_stand(self, start, stick, stand: Stand, point):
        """When no grasp of ``stick`` that the pushing grip follows from is found from its own
        stand, the other stands beside the table round it the body can walk to, nearest walk
        first, the first from which one is (:meth:`_grip_from`): (Stand, ImaginedGrip), or None.
        The stand the PMP judged nearest for its middle is not always one from which the Actor's
        grasp across it exists: a 0.83 m stick 0.43 m in from the +y side, yawed 4°, is reached
        from there, but the grasp across it would close steeper than the fingers hold
        (two_traps_018 of seed 15: three attempts "no grasp across")."""
        hand = hand_point(stick, point)
        poses = [p for p in self.im.candidate_stands(hand) if not np.allclose(p, stand.pose)]
        for other in self.im.reaching_stands(start, poses, [hand], math.inf):
            way = self._grip_from(start, stick, other)
            if way is not None:
                return other, way
        return None

    def _drawing_way(self, start, short, long_, survey: "ToolSurvey", point):
        """Where to grasp the short stick for drawing the long one in, and where to draw from:
        (grasp stand, Drag or None, draw stand, ImaginedDraw), or None (what failed goes to
        ``survey``). First the short stick's own stand (the nearest walk); if the drawing grasp or
        the draw fails from there, the stands beside the table on the long stick's side, facing as
        its stand does, from which the hand reaches the short stick (generated layouts: a short
        stick by the table's end grasped from the end stand, the long one by the groove 0.5 m in
        from the side: the draw along the end's line never got behind it, "0.34 m short"). If none
        works, the short stick dragged nearer first from each of those stands (skills/drag.py: it
        lay 0.41–0.55 m from the pan axis, too far out for the drawing grasp), then grasped and
        drawn with where it is imagined to lie after."""
        stand, _ = survey.reach[short.name]
        stands = [stand, *self._stands_on_side(start, short, long_, survey, [stand.pose])]
        first = None  # what failed from the short stick's own stand: the reason's
        for grasp_stand in stands:
            found, failed = self._draw_from(grasp_stand, short, long_, point)
            if found is not None:
                return (grasp_stand, None, *found)
            first = first or failed
        for grasp_stand in stands:
            drag = self.im.drag_nearer(grasp_stand.pose, short)
            if drag is None:
                continue
            found, _ = self._draw_from(grasp_stand, replace(short, pose=drag.laid), long_, point)
            if found is not None:
                return (grasp_stand, drag, *found)
            survey.dragged.append((short, long_))
        if first[0] == "draw":
            survey.draws.append((short, long_, first[1]))
        else:
            survey.ungrippable.append((short, long_))
        return None

    def _draw_from(self, grasp_stand: Stand, short, long_, point):
        """The drawing grasp of ``short`` (as it lies) from ``grasp_stand`` and the draw of
        ``long_`` after it (:meth:`_draw_stand`): ((draw stand, ImaginedDraw), None), or (None,
        what failed: ("ungrippable", None) or ("draw", the ImaginedDraw))."""
        if self.im.drawing_grip(grasp_stand.pose, short) is None:
            return None, ("ungrippable", None)
        draw_stand, draw = self._draw_stand(grasp_stand, short, long_, point)
        if draw.drawn is None:
            return None, ("draw", draw)
        return (draw_stand, draw), None

    def _stands_on_side(self, start, short, long_, survey: "ToolSurvey", tried) -> list[Stand]:
        """Stands beside the table facing as the long stick's own stand does (on its side), from
        which the PMP reaches the short stick's grasp point and the body can walk: nearest walk
        first. Stands in ``tried`` are left out."""
        if long_.name not in survey.reach:
            return []
        heading = survey.reach[long_.name][0].pose[2]
        grip = survey.reach[short.name][1]
        hand = hand_point(short, grip)
        poses = [
            p
            for p in self.im.candidate_stands(hand)
            if abs(math.remainder(p[2] - heading, 2 * math.pi)) < 1e-6 and not any(np.allclose(p, t) for t in tried)
        ]
        return self.im.reaching_stands(start, poses, [hand], REACH_TOLERANCE)

    def _draw_stand(self, stand: Stand, short, long_, point) -> tuple[Stand, ImaginedDraw]:
        """Where to draw the long stick from, and the imagined draw: from where the robot grasps
        the short stick if the draw works from there (no walk); else from the nearest stand
        beside the table in front of the long stick, on the same side and facing the same way (a
        walk along the table's side with the short stick held: never round an end, where the
        held stick would sweep the table's corner). Returns the stand tried first and its draw
        when none works (its shortfall is the reason's)."""
        first = self.im.imagine_draw(stand.pose, short.length, point, long_.thickness, long_)
        if first.drawn is not None:
            return stand, first
        heading = stand.pose[2]
        along = 0 if abs(math.sin(heading)) > 0.5 else 1  # a side stand walks along x, an end stand along y
        ahead = [
            p
            for p in self.im.candidate_stands(point)
            if abs(math.remainder(p[2] - heading, 2 * math.pi)) < 1e-6
            and abs(p[1 - along] - stand.pose[1 - along]) < 1e-6
        ]
        for pose in sorted(ahead, key=lambda p: abs(p[along] - point[along])):
            draw = self.im.imagine_draw(pose, short.length, point, long_.thickness, long_)
            if draw.drawn is None:
                continue
            nav = self.im.walk(stand.pose, pose)
            if nav.reachable:
                return Stand(tuple(pose), int(len(nav.neurons)), float(nav.length), 0.0), draw
        return stand, first

    def _no_tool_reason(self, ball: str, shortfall: float, survey: "ToolSurvey") -> str:
        """Why no stick can push the ball, in what the PMP said: how far short of the pushing
        posture the best stick the robot can get leaves its tip; which long enough stick it
        cannot get, and why; which pair would do if it knew that they join."""
        said = f"the {_words(ball)} is {shortfall:.2f} m beyond the hand's reach"
        if not survey.sticks:
            return f"{said} and there is no stick to push it with"
        parts = []
        for s in survey.no_pushing_grasp:
            parts.append(
                f"the {_words(s.name)} ({s.length:.2f} m) is long enough and within the hand's reach, but from no "
                "place the robot can stand is there a grasp across it that the hand can turn into the pushing grip "
                f"(the fingers across it, closing no steeper than {math.degrees(CLOSING_STEEPEST):.0f}°): its "
                f"nearest point lies {self._pan_distance(s):.2f} m from the arm's pan axis beside the table (lay it "
                "nearer the table's edge)"
            )
        for a, b in survey.no_coupling_grasp:
            parts.append(
                f"the {_words(a.name)} and the {_words(b.name)} would join long enough ({a.length + b.length:.2f} m), "
                "but from no place the robot can stand with both within the hand's reach is there a grasp across "
                "either that keeps the other on the tool's side and the pushing grip after it (the fingers closing no "
                f"steeper than {math.degrees(CLOSING_STEEPEST):.0f}°; their nearest points lie "
                f"{self._pan_distance(a):.2f} and {self._pan_distance(b):.2f} m from the arm's pan axis beside the "
                "table)"
            )
        got = [s for s in survey.sticks if survey.in_reach(s.name) and s not in survey.no_pushing_grasp]
        if got:
            best = min(got, key=lambda s: (survey.short[s.name], -s.length))
            other = "other " if survey.no_pushing_grasp else ""
            how = " alone" if survey.no_coupling_grasp else ", alone or joined,"
            parts.append(
                f"no {other}stick{how} is long enough to push it: the longest stick it can get, the "
                f"{_words(best.name)} ({best.length:.2f} m), held in the pushing grip leaves its tip "
                f"{survey.short[best.name]:.2f} m short of the pushing posture (the PMP of arm + stick from the "
                "pushing stand)"
            )
            joined = [
                (a, b)
                for (na, nb), gap in survey.pair_short.items()
                for a, b in [(self.scenario.object(na), self.scenario.object(nb))]
                if gap > REACH_TOLERANCE and survey.in_reach(na) and survey.in_reach(nb) and self._join_known(a, b)
            ]
            if joined:
                a, b = min(joined, key=lambda ab: survey.pair_short[(ab[0].name, ab[1].name)])
                parts.append(
                    f"the {_words(a.name)} and the {_words(b.name)} joined ({a.length + b.length:.2f} m) leave it "
                    f"{survey.pair_short[(a.name, b.name)]:.2f} m short"
                )
        elif not survey.no_pushing_grasp:
            parts.append("no stick is within the hand's reach from anywhere the robot can stand")
        for s in survey.sticks:
            if not survey.long_enough(s.name) or survey.in_reach(s.name):
                continue
            where = survey.reach.get(s.name)
            why = (
                f"it is {where[0].reach_distance:.2f} m beyond the hand's reach from every place the robot can stand"
                if where is not None
                else "there is nowhere the robot can stand near it"
            )
            draws = [d for d in survey.draws if d[1].name == s.name]
            if draws:
                short, _, d = draws[0]
                if d.behind > 0.0:
                    how = f"the {_words(short.name)}'s tip ends {d.behind:.2f} m short of getting behind it"
                elif d.groove_between:
                    how = (
                        f"the groove lies between it and where the robot holds the {_words(short.name)}: drawn "
                        f"in as far as the groove, it stays {d.hand_short:.2f} m beyond the hand"
                    )
                else:
                    how = (
                        f"drawn in by the {_words(short.name)} as far as its tip reaches, it stays "
                        f"{d.hand_short:.2f} m beyond the hand"
                    )
                why += f", and {how}"
            elif any(lg.name == s.name for _, lg in survey.ungrippable):
                short = next(sh for sh, lg in survey.ungrippable if lg.name == s.name)
                why += (
                    f", and the {_words(short.name)} that could draw it in lies too far out for the hand to grasp it "
                    "across (the fingers would close along a line so steep that the lower one meets the table)"
                )
                if any(sh.name == short.name and lg.name == s.name for sh, lg in survey.dragged):
                    why += "; dragged nearer on the table, it would still draw nothing in"
                else:
                    why += ", nor to drag it nearer with the approach pitched down"
            elif not got:
                why += ", and no stick the robot can get could draw it in"
            parts.append(f"the {_words(s.name)} ({s.length:.2f} m) is long enough, but {why}")
        unknown = [
            (a, b)
            for (na, nb), gap in survey.pair_short.items()
            for a, b in [(self.scenario.object(na), self.scenario.object(nb))]
            if gap <= REACH_TOLERANCE
            and not (survey.long_enough(na) or survey.long_enough(nb))
            and not self._join_known(a, b)
        ]
        if unknown:
            a, b = unknown[0]
            rule = self.affordance.rule()
            if not self.affordance.has_evidence:
                why = "the robot has not found that they join (no coupling affordance from play in its memory)"
            elif rule:
                both = " and ".join(rule)
                why = f"nothing it found in play says they join (it found that objects join when both have {both})"
            elif self.affordance.contradicted():
                why = (
                    "nothing it found in play says they join (no perceived feature predicts joining since "
                    "the world refused a join it had planned)"
                )
            else:
                why = "nothing it found in play says they join (in play no perceived feature predicted joining)"
            parts.append(
                f"the {_words(a.name)} and the {_words(b.name)} end to end would be long enough "
                f"({a.length + b.length:.2f} m), but {why}"
            )
        return f"{said}; " + "; ".join(parts)

    def _pan_distance(self, stick) -> float:
        """The least horizontal distance from the arm's pan axis, at the stands beside the table
        round ``stick``, to any point of it (as perceived)."""
        x, y, yaw = stick.pose
        u = np.array([math.cos(yaw), math.sin(yaw)])
        c = np.array([x, y])
        best = math.inf
        for pose in self.im.candidate_stands(hand_point(stick, _object_point(self.scenario, stick.name))):
            pan = arm_base_pose(pose).translation()[:2]
            t = float(np.clip(np.dot(pan - c, u), -stick.length / 2, stick.length / 2))
            best = min(best, float(np.linalg.norm(pan - (c + t * u))))
        return best

    def _join_known(self, a, b) -> bool:
        """Whether the robot expects ``a`` and ``b`` to join end to end: both have every perceived
        feature its play found predicts joining (the memory's ``affordances``, robot/affordance.py)."""
        return self.affordance.expects_join(a, b)

    def _coupling_stand(self, start, stand, a, point_a, point_b, b) -> tuple[tuple, int, bool]:
        """:meth:`_couple_stand` from ``stand``, if the Actor's grasp for coupling (the far end of
        ``b`` on the TCP's −z side) is found from there; else from the other stands beside the
        table from which the hand reaches ``a`` and ``b`` (nearest walk first), the first whose
        grasp is found. A stick lying along the arm's reach from the table's end has no grasp across: the
        Actor found none three times (magnetic_sticks_003 of seed 101). Returns (pose, walk
        neurons, whether the grasp was found); not found, the first."""
        first = self._couple_stand(start, stand, a, point_a, point_b)
        axis = np.array([math.cos(a.pose[2]), math.sin(a.pose[2]), 0.0])
        toward = joined_tip(point_a, axis, a.length, point_b, b.length)
        if self.im.coupling_grip(first[0], a, toward) is not None:
            return (*first, True)
        # From the stand the couple is made from the hand must reach b's end too (no walk between).
        hand, hand_b = hand_point(a, point_a), hand_point(b, point_b)
        poses = [p for p in self.im.candidate_stands(hand) if not np.allclose(p, stand.pose)]
        others = self.im.reaching_stands(start, poses, [hand, hand_b], REACH_TOLERANCE)
        for other in others:
            found = self._couple_stand(start, other, a, point_a, point_b)
            if self.im.coupling_grip(found[0], a, toward) is not None:
                return (*found, True)
        # Then the stands themselves, the grip not GRIP_SIDE to the arm's side: a grasp across
        # with the pushing grip after it is found from some stands round a stick but from none
        # moved along its line (magnetic_sticks_022, 045 of seed 15).
        for other in [stand, *others]:
            if not np.allclose(other.pose, first[0]) and self.im.coupling_grip(other.pose, a, toward) is not None:
                return (other.pose, other.walk_neurons, True)
        return (*first, False)

    def _couple_stand(self, start, stand, a, point_a, point_b) -> tuple[tuple, int]:
        """Where to stand to grip stick ``a`` for coupling it to the stick at ``point_b``: the
        stand ``stand`` moved along a's line to GRIP_SIDE from the grip toward b. The 5-joint arm grips a stick
        level and across the fingers with the grip 0.10 m to the side of the arm, not straight in
        front (docs/decisions.md, Reach (b)); straight in front, the held end ended 17 mm from
        b's and the magnets did not catch. Falls back to ``stand`` when the body cannot stand or
        walk there or the hand does not reach ``a`` from there. Returns (pose, walk neurons)."""
        axis = np.array([np.cos(a.pose[2]), np.sin(a.pose[2])])
        d = 1.0 if axis @ (np.asarray(point_b[:2]) - np.asarray(point_a[:2])) >= 0 else -1.0
        x, y, heading = stand.pose
        # GRIP_SIDE from the grip, not from ``stand``: the best stand for a plain grasp is one
        # of several about as good (straight in front of the grip, or 0.10 m to either side),
        # and a millimetre of perception noise picked another (Betty's hook: −0.15 instead of
        # −0.25, so the couple stood at −0.05, the grip 0.20 m to the arm's side).
        shift = d * GRIP_SIDE - float(axis @ (np.array([x, y]) - np.asarray(point_a[:2])))
        pose = (x + shift * axis[0], y + shift * axis[1], heading)
        if not self.im.free.is_free(np.array([pose]))[0] or self.im.hand_reach(pose, [point_a])[0] > REACH_TOLERANCE:
            return stand.pose, stand.walk_neurons
        walk = self.im.walk(start, pose)
        if not walk.reachable:
            return stand.pose, stand.walk_neurons
        return pose, len(walk.neurons)

    # -- stack and fetch ----------------------------------------------------------------------

    def _stack(self, name: str, target: str, start) -> Plan:
        stand, point = self._direct(name, start, orientation=DOWN)
        if stand is None or stand.reach_distance > REACH_TOLERANCE:
            return Plan(
                "impossible",
                f"the hand cannot grasp the {name.replace('_', ' ')} from above from anywhere the robot can stand",
            )
        top = _object_point(self.scenario, target)
        spec_t, spec_o = self.scenario.object(target), self.scenario.object(name)
        place = np.array([top[0], top[1], top[2] + spec_t.rest_height() + spec_o.rest_height() + 0.004])
        steps = [
            Step("move", None, {"to": stand.pose, "walk_neurons": stand.walk_neurons}),
            Step("grasp", name, {"at": point, "from": "above"}),
        ]
        # Carrying: the object moves with the hand. Place it from where the robot stands if the
        # hand reaches above the target from there; else walk to a stand that does.
        hand = hand_point(spec_o, place)
        if self.im.hand_reach(stand.pose, [hand], orientation=DOWN)[0] <= REACH_TOLERANCE:
            place_stand = stand
            place_stand_walk = 0
        else:
            with self.im.carrying(name):
                via = approach_points(hand, DOWN, self.scenario.table.height)
                place_stand = self.im.best_stand(stand.pose, hand, orientation=DOWN, via=via)
            if place_stand is None or place_stand.reach_distance > REACH_TOLERANCE:
                return Plan(
                    "impossible",
                    f"the robot cannot put anything on top of the {target.replace('_', ' ')}: the hand does not "
                    "reach above it from anywhere",
                )
            place_stand_walk = place_stand.walk_neurons
            steps.append(Step("move", None, {"to": place_stand.pose, "walk_neurons": place_stand_walk}))
        steps += [Step("place", name, {"on": target, "at": place}), Step("release", name)]
        return Plan(
            "feasible",
            f"the {name.replace('_', ' ')} can be grasped from above and put on the {target.replace('_', ' ')}",
            steps,
            (len(steps), stand.walk_neurons + place_stand_walk),
        )

    def _fetch(self, name: str, place_xy, start) -> Plan:
        got = self._get(name, start, close=True)
        if not got.feasible:
            return got
        spec = self.scenario.object(name)
        place = np.array([place_xy[0], place_xy[1], spec.rest_height() + 0.02])
        last_stand = next((s.args["to"] for s in reversed(got.steps) if s.skill == "move"), start)
        orient = DOWN if spec.type == "cylinder" else None  # put down as it was taken: from above
        with self.im.carrying(name):
            hand = hand_point(spec, place)
            stand = self.im.best_stand(
                last_stand, hand, orientation=orient, via=approach_points(hand, orient, self.scenario.table.height)
            )
        if stand is None or stand.reach_distance > REACH_TOLERANCE:
            return Plan(
                "impossible",
                f"the robot can get the {name.replace('_', ' ')} but cannot reach the place ({place_xy[0]:.2f}, "
                f"{place_xy[1]:.2f}) to put it down",
            )
        steps = got.steps + [
            Step("move", None, {"to": stand.pose, "walk_neurons": stand.walk_neurons}),
            Step("place", name, {"at": place}),
            Step("release", name),
        ]
        return Plan(
            "feasible",
            got.reason + f"; then it carries it to ({place_xy[0]:.2f}, {place_xy[1]:.2f})",
            steps,
            (len(steps), got.cost[1] + stand.walk_neurons),
        )


def _words(name: str) -> str:
    return name.replace("_", " ")


@dataclass
class ToolSurvey:
    """What the executive found about the sticks for pushing: ``reach`` (name → (Stand, point),
    the hand's best stand and the stick's point), ``short`` (name → m the PMP's tip ends short
    of the pushing posture with that stick; 0 long enough), ``pair_short`` (the same for two
    sticks end to end), ``draws`` ((short, long, ImaginedDraw) that drew nothing), ``ungrippable`` ((short, long)
    whose drawing grasp the PMP does not find), ``dragged`` ((short, long) that drew nothing even dragged
    nearer first), ``options``
    the ways found."""

    sticks: list
    reach: dict = field(default_factory=dict)
    short: dict = field(default_factory=dict)
    pair_short: dict = field(default_factory=dict)
    draws: list = field(default_factory=list)
    ungrippable: list = field(default_factory=list)  # (short, long): the short stick cannot be grasped to draw
    dragged: list = field(default_factory=list)  # (short, long): dragged nearer, the short stick still draws nothing
    no_pushing_grasp: list = field(default_factory=list)  # in reach, long enough, no grasp the pushing grip follows
    no_coupling_grasp: list = field(default_factory=list)  # (a, b) expected to join, neither grasped to couple
    options: list = field(default_factory=list)

    def in_reach(self, name: str) -> bool:
        return name in self.reach and self.reach[name][0].reach_distance <= REACH_TOLERANCE

    def long_enough(self, name: str) -> bool:
        return self.short[name] <= REACH_TOLERANCE


def plan_to_dicts(plan: Plan) -> list[dict]:
    return [s.to_dict() for s in plan.steps]

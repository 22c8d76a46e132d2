"""Play: the robot finds, in the physical world, which objects join end to end (Betty's hook).

Nothing in the planner says that magnetic sticks join. In play the robot handles the sticks on
the table: it grasps one, brings its end to the end of another lying there (the couple skill's
motions, :mod:`gnosys_drake.skills.couple`), lifts its hand and watches, by the perceived object
poses only, whether the other stick came up with the held one at the same relative pose (a rigid
join) or stayed on the table. Which stick it picks up, which neighbour it tries and where along
the stick it grips are random choices of a seeded generator; the experimenter puts the sticks
back between trials.

From the outcomes it learns an *affordance*: for each property an object can have (``magnetic``,
its colour, its type) the evidence of the trials sorted by whether both objects, one or neither
had it, and how many of those joined. A property *predicts* joining when every trial in which
both objects had it joined, no other trial joined, and play has seen at least one join and one
failure to join; those properties are the section's ``joins`` (e.g. ``["magnetic"]``), which the
executive uses to consider joining two sticks. A colour that magnetic and plain sticks share is
refuted by the trials; a robot that never played has no ``affordances`` section and never plans
a join.

The play room is the learning scenario's playground and table with its objects replaced by a
row of three short sticks on the table's near side (:func:`play_room`): a plain red one and two
red magnetic ones, so that the neighbours are a magnetic–plain pair and a magnetic–magnetic pair
of the same colour.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, replace

import numpy as np

from ..world.scenario import ObjectSpec, Scenario

PLAY_STICK_LENGTH = 0.30
PLAY_ROW_Y = -0.48  # the sticks' row on the table, in reach from the table's −y side
PLAY_ROW_X = (-0.5, 0.0, 0.5)  # their centres: 0.2 m between facing ends
PLAY_STAND_Y = -0.93  # the base's y while playing (facing +y, 7.5 cm from the table's edge)
# The hand grips a stick with the arm 0.10 m to the side of the grip, toward the stick it will
# carry it to: the 5-joint arm holds a stick across the fingers well there (docs/decisions.md).
GRIP_SIDE = 0.10
GRIP_JITTER = 0.03  # m: the grip's place along the stick, drawn uniformly within ±this
TRIALS = 3  # with the 4 neighbour pairs in a random order, any 3 include both kinds of pair
# ...but a missed grip teaches nothing: play goes on (to at most this many trials) until it has
# seen a join and a failure to join, else one miss could leave it believing nothing joins.
MAX_TRIALS = 8


def object_properties(spec: ObjectSpec) -> set[str]:
    """The properties the robot perceives an object to have: its type, its colour, and for a
    stick whether it is magnetic (the candidates play tests as predictors of joining)."""
    props = {f"type={spec.type}", f"color={spec.color}"}
    if spec.type == "stick" and spec.magnetic:
        props.add("magnetic")
    return props


def play_room(scenario: Scenario) -> Scenario:
    """The learning scenario with its objects replaced by the play sticks (module doc)."""
    base = ObjectSpec(
        name="play_stick",
        type="stick",
        place="table",
        pose=(0.0, PLAY_ROW_Y, 0.0),
        color="red",
        length=PLAY_STICK_LENGTH,
    )
    kinds = (("plain_red_stick", False), ("magnetic_red_stick_a", True), ("magnetic_red_stick_b", True))
    sticks = [
        replace(base, name=name, magnetic=magnetic, pose=(x, PLAY_ROW_Y, 0.0))
        for (name, magnetic), x in zip(kinds, PLAY_ROW_X)
    ]
    return replace(scenario, name=f"{scenario.name}_play_room", goal=None).with_objects(sticks)


@dataclass
class PlayTrial:
    """One trial: the stick gripped and the one its end was brought to; what the robot saw
    (skills/couple.py, CoupleOutcome). ``miss`` is NaN when the grip missed (nothing learnt)."""

    held: str
    other: str
    grip_offset: float  # m along the held stick from its centre
    joined: bool
    miss: float
    other_rise: float
    relative_change: float


@dataclass
class PlayResult:
    """A play phase: its trials, the evidence table and the properties found to predict joining."""

    trials: list
    joins: list  # the properties found to predict joining
    properties: list  # every candidate property, in the order of ``evidence``
    evidence: np.ndarray  # (properties, 3: both / one / neither has it, 2: trials, joins)
    seconds: float

    def section(self) -> tuple[dict, dict]:
        """The memory section ``affordances``: arrays and parameters (plain JSON)."""
        arrays = {
            "evidence": self.evidence.astype(np.int64),
            "joined": np.array([t.joined for t in self.trials], np.int8),
            "miss": np.array([t.miss for t in self.trials], float),
            "other_rise": np.array([t.other_rise for t in self.trials], float),
            "relative_change": np.array([t.relative_change for t in self.trials], float),
        }
        ev = {
            p: {c: [int(self.evidence[i, k, 0]), int(self.evidence[i, k, 1])] for k, c in enumerate(CATEGORIES)}
            for i, p in enumerate(self.properties)
        }
        params = {
            "joins": list(self.joins),
            "trials": len(self.trials),
            "joins_observed": int(sum(t.joined for t in self.trials)),
            "pairs": [[t.held, t.other] for t in self.trials],
            "properties": list(self.properties),
            "evidence": ev,  # property -> {both|one|neither: [trials, joins]}
            "seconds": round(self.seconds, 2),
        }
        return arrays, params


CATEGORIES = ("both", "one", "neither")


def learn_affordances(scenario: Scenario, trials_and_specs) -> tuple[list, list, np.ndarray]:
    """From (held spec, other spec, joined) outcomes: the candidate properties, the evidence
    table and the properties that predict joining (module doc)."""
    props = sorted(set().union(*(object_properties(s) for s in scenario.objects)))
    evidence = np.zeros((len(props), 3, 2), int)
    for a, b, joined in trials_and_specs:
        pa, pb = object_properties(a), object_properties(b)
        for i, p in enumerate(props):
            k = 2 - ((p in pa) + (p in pb))  # both → 0, one → 1, neither → 2
            evidence[i, k, 0] += 1
            evidence[i, k, 1] += int(joined)
    joins_seen = sum(int(j) for _, _, j in trials_and_specs)
    fails_seen = len(trials_and_specs) - joins_seen
    predicts = []
    if joins_seen and fails_seen:
        for i, p in enumerate(props):
            both_t, both_j = evidence[i, 0]
            others_j = evidence[i, 1, 1] + evidence[i, 2, 1]
            if both_t > 0 and both_j == both_t and others_j == 0:
                predicts.append(p)
    return props, predicts, evidence


def _candidate_pairs(room: Scenario) -> list[tuple[str, str]]:
    """Ordered (held, other) pairs of neighbouring sticks in the row."""
    sticks = sorted((s for s in room.objects if s.type == "stick"), key=lambda s: s.pose[0])
    pairs = []
    for left, right in itertools.pairwise(sticks):
        pairs += [(left.name, right.name), (right.name, left.name)]
    return pairs


def play_trial(gd, held: str, other: str, grip_offset: float) -> PlayTrial:
    """One trial in a fresh context: the experimenter puts the robot beside ``held``; the robot
    grips it ``grip_offset`` from its centre, brings its end to ``other``'s and watches."""
    from ..skills.couple import couple
    from ..skills.reach import grasp_stick_across

    room = gd.world.scenario
    gd.reset()
    h, o = room.object(held), room.object(other)
    d = 1.0 if o.pose[0] > h.pose[0] else -1.0  # the direction the held stick will be carried
    grip = np.array([h.pose[0] + grip_offset, h.pose[1], room.table.height + h.rest_height()])
    pp = gd.world.pp
    ctx = gd.world.plant_context(gd.world_context)
    pp.set_base_pose(ctx, [grip[0] + d * GRIP_SIDE, PLAY_STAND_Y, np.pi / 2])
    r = grasp_stick_across(gd, grip, lift=0.05)
    if r.held < 0 or room.objects[r.held].name != held:
        return PlayTrial(held, other, grip_offset, False, float("nan"), 0.0, float("nan"))
    out = couple(gd, other, above=None)
    return PlayTrial(held, other, grip_offset, out.joined, out.miss, out.other_rise, out.relative_change)


def play(scenario: Scenario, rng: np.random.Generator, trials: int = TRIALS, progress=None, gd=None) -> PlayResult:
    """Play in the physical world of :func:`play_room` (``scenario``: the learning scenario)
    and learn which property predicts that two objects join. ``progress(done, total)``."""
    from ..diagram import build_diagram
    from ..mind.mind import Mind

    t0 = time.perf_counter()
    room = play_room(scenario)
    gd = gd if gd is not None else build_diagram(room, "physical", mind=Mind())
    pairs = _candidate_pairs(room)
    # A random order of the possible pairs, repeated: every kind of pair gets tried early.
    most = max(trials, MAX_TRIALS)
    order = [pairs[i] for _ in range(-(-most // len(pairs))) for i in rng.permutation(len(pairs))][:most]
    done = []
    for n, (held, other) in enumerate(order):
        outcomes = {t.joined for t in done if np.isfinite(t.miss)}
        if n >= trials and outcomes == {True, False}:
            break  # past the planned trials, play goes on until it has seen both outcomes
        done.append(play_trial(gd, held, other, float(rng.uniform(-GRIP_JITTER, GRIP_JITTER))))
        if progress is not None:
            progress(n + 1, max(trials, n + 1))
    # A trial whose grasp missed taught nothing about joining.
    seen = [(room.object(t.held), room.object(t.other), t.joined) for t in done if np.isfinite(t.miss)]
    props, joins, evidence = learn_affordances(room, seen)
    return PlayResult(done, joins, props, evidence, time.perf_counter() - t0)

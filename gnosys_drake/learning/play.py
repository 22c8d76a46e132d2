"""Play: the robot finds, in the physical world, which objects join end to end (Betty's hook).

Nothing in the planner says which sticks join, and the robot cannot see magnetism. In play it
handles the sticks on the table: it grasps one, brings its end to the end of another lying there
(the couple skill's motions, :mod:`gnosys_drake.skills.couple`), lifts its hand and watches, by
the perceived object poses only, whether the other stick came up with the held one at the same
relative pose (a rigid join) or stayed on the table. Which stick it picks up, which neighbour it
tries and where along the stick it grips are random choices of a seeded generator; the
experimenter puts the sticks back between trials.

Each informative trial (the grip held and the ends met) is kept with the perceived features of
both sticks (:mod:`gnosys_drake.robot.perceived`: shape, colour, binned length and thickness);
:class:`~gnosys_drake.robot.affordance.JoinAffordance` learns from them which features predict
joining (or that none does), with its evidence, into the memory's ``affordances`` section.

The play room (:func:`play_room`) is the learning scenario's playground and table with its
objects replaced by a row of three short sticks on the table's near side, drawn from a seeded
distribution (:func:`draw_play_world`): two magnetic sticks side by side, of one colour drawn
from :data:`PALETTE`, and a plain one at either end of the row, of that colour in a third of the
worlds (colour then cannot tell which sticks join) and of another colour otherwise; every
stick's length is drawn from :data:`LENGTHS`, whatever it is, so that length is sometimes
shared by the joining pair only and sometimes not (docs/decisions.md, "Play from what is
perceivable").
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, replace

import numpy as np

from ..diagram import build_diagram
from ..robot.affordance import PLAY, JoinAffordance
from ..robot.mind import Mind
from ..skills.couple import ENDS_MET, couple
from ..skills.reach import grasp_stick_across
from ..world.scenario import ObjectSpec, Scenario

PALETTE = ("red", "blue", "green", "yellow")  # the magnetic sticks' colour, one per world
SAME_COLOUR_SHARE = 1.0 / 3.0  # of worlds whose plain stick has the magnetic sticks' colour
LENGTHS = (0.25, 0.30, 0.35)  # m, each stick's, uniformly (two length features apart)
PLAY_ROW_Y = -0.48  # the sticks' row on the table, in reach from the table's −y side
PLAY_ROW_X = (-0.5, 0.0, 0.5)  # their centres: 0.15-0.25 m between facing ends
PLAY_STAND_Y = -0.93  # the base's y while playing (facing +y, 7.5 cm from the table's edge)
# The hand grips a stick with the arm 0.10 m to the side of the grip, toward the stick it will
# carry it to: the 5-joint arm holds a stick across the fingers well there (docs/decisions.md).
GRIP_SIDE = 0.10
GRIP_JITTER = 0.03  # m: the grip's place along the stick, drawn uniformly within ±this
TRIALS = 3  # with the 4 neighbour pairs in a random order, any 3 include both kinds of pair
# ...but a missed grip teaches nothing: play goes on (to at most this many trials) until it has
# seen a join and a failure to join, else one miss could leave it believing nothing joins.
MAX_TRIALS = 8


@dataclass(frozen=True)
class PlayWorld:
    """One play room's sticks, left to right (:func:`play_room`): colour, length and whether
    each is magnetic (the world's physics; the robot perceives colour and length only)."""

    colors: tuple[str, str, str]
    lengths: tuple[float, float, float]
    magnetic: tuple[bool, bool, bool]

    def describe(self) -> str:
        return ", ".join(
            f"{'magnetic' if m else 'plain'} {c} {length:.2f} m"
            for c, length, m in zip(self.colors, self.lengths, self.magnetic)
        )


def draw_play_world(rng: np.random.Generator) -> PlayWorld:
    """A play room's sticks from the seeded distribution of the module doc."""
    color = PALETTE[int(rng.integers(len(PALETTE)))]
    others = [c for c in PALETTE if c != color]
    plain = color if rng.random() < SAME_COLOUR_SHARE else others[int(rng.integers(len(others)))]
    lengths = tuple(float(LENGTHS[int(i)]) for i in rng.integers(len(LENGTHS), size=3))
    if rng.random() < 0.5:  # the plain stick at the left end of the row, else at the right
        return PlayWorld((plain, color, color), lengths, (False, True, True))
    return PlayWorld((color, color, plain), lengths, (True, True, False))


def play_room(scenario: Scenario, world: PlayWorld) -> Scenario:
    """The learning scenario with its objects replaced by ``world``'s sticks, named stick_1..3
    from −x to +x along the row (module doc)."""
    sticks = [
        ObjectSpec(
            name=f"stick_{k + 1}",
            type="stick",
            place="table",
            pose=(x, PLAY_ROW_Y, 0.0),
            color=color,
            length=length,
            magnetic=magnetic,
        )
        for k, (x, color, length, magnetic) in enumerate(zip(PLAY_ROW_X, world.colors, world.lengths, world.magnetic))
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


def informative(trial: PlayTrial) -> bool:
    """Whether a trial tells anything about joining: the grip held and the ends met."""
    return bool(np.isfinite(trial.miss) and trial.miss <= ENDS_MET)


@dataclass
class PlayResult:
    """A play phase: its world, its trials and what the robot learnt from them."""

    world: PlayWorld
    trials: list
    affordance: JoinAffordance
    seconds: float

    @property
    def joins(self) -> list[str]:
        """The rule found: the features both objects must have to join ([] none)."""
        return self.affordance.rule()

    def section(self) -> tuple[dict, dict]:
        """The memory section ``affordances``: the affordance's trials and evidence
        (robot/affordance.py) with every play trial's observations, and plain-JSON parameters."""
        arrays, params = self.affordance.section()
        arrays |= {
            "play_joined": np.array([t.joined for t in self.trials], np.int8),
            "play_miss": np.array([t.miss for t in self.trials], float),
            "play_other_rise": np.array([t.other_rise for t in self.trials], float),
            "play_relative_change": np.array([t.relative_change for t in self.trials], float),
        }
        params |= {
            "world": self.world.describe(),
            "trials": len(self.trials),
            "pairs": [[t.held, t.other] for t in self.trials],
            "seconds": round(self.seconds, 2),
        }
        return arrays, params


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
    room = gd.world.scenario
    gd.reset()
    h, o = room.object(held), room.object(other)
    d = 1.0 if o.pose[0] > h.pose[0] else -1.0  # the direction the held stick will be carried
    grip = np.array([h.pose[0] + grip_offset, h.pose[1], room.table.height + h.rest_height()])
    gd.world.reset_robot(
        gd.world_context, "the play trial's start", base=[grip[0] + d * GRIP_SIDE, PLAY_STAND_Y, np.pi / 2]
    )
    r = grasp_stick_across(gd, grip, lift=0.05)
    if r.held < 0 or room.objects[r.held].name != held:
        return PlayTrial(held, other, grip_offset, False, float("nan"), 0.0, float("nan"))
    out = couple(gd, other, above=None)
    return PlayTrial(held, other, grip_offset, out.joined, out.miss, out.other_rise, out.relative_change)


def play(
    scenario: Scenario,
    rng: np.random.Generator,
    trials: int = TRIALS,
    progress=None,
    world: PlayWorld | None = None,
) -> PlayResult:
    """Play in the physical world of :func:`play_room` (``scenario``: the learning scenario;
    ``world``: its sticks, else drawn from ``rng``) and learn which perceived features predict
    that two objects join. ``progress(done, total)``."""
    t0 = time.perf_counter()
    world = world if world is not None else draw_play_world(rng)
    room = play_room(scenario, world)
    gd = build_diagram(room, "physical", mind=Mind())
    pairs = _candidate_pairs(room)
    # A random order of the possible pairs, repeated: every kind of pair gets tried early.
    most = max(trials, MAX_TRIALS)
    order = [pairs[i] for _ in range(-(-most // len(pairs))) for i in rng.permutation(len(pairs))][:most]
    done = []
    for n, (held, other) in enumerate(order):
        if n >= trials and {t.joined for t in done if informative(t)} == {True, False}:
            break  # past the planned trials, play goes on until it has seen both outcomes
        done.append(play_trial(gd, held, other, float(rng.uniform(-GRIP_JITTER, GRIP_JITTER))))
        if progress is not None:
            progress(n + 1, max(trials, n + 1))
    affordance = JoinAffordance()
    for t in done:
        if informative(t):
            affordance.add(room.object(t.held), room.object(t.other), t.joined, PLAY)
    return PlayResult(world, done, affordance, time.perf_counter() - t0)

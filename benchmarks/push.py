"""Pushing benchmark (issue 5's acceptance, in numbers), and the evaluation helpers that the
tests (``tests/test_pushing_*.py``) and the figures share.

``run(quick)`` scores the memories learnt with seeds 0, 1 and 2 (quick mode: seed 0 alone), the
ones ``bench plan`` and ``bench generalize`` score (``benchmarks/_memories.py``: ``out/memory``
or ``GNOSYS_MEMORY`` for seed 0, ``out/memory-seed<N>``), each learnt there with the small budget
if it is not there yet. On each it measures the figures below; under each name the report gives
the worst seed's, with ``seeds`` and every seed's own figures (``per_seed``):

* ``anticipation_median_cm``: |anticipated − real| ball place over held-out physical pushes
  (a fresh exploration with another seed), and the same over the pushes that moved the ball;
* ``end_reached_rate``: value-field pushing (default reward, no traps) from random starts in
  the mental world (the pushing SMS's own anticipation plays the world) reaches a graspable
  end; ``cheaper_end_rate``: … the end with less walking (Dist_iter of 17.21), among the starts
  whose two walks differ by more than one neuron spacing of the map (:func:`clear_ends`);
* ``trap_first_push_correct_rate``: on a held-out grid of single-trap configurations (none of
  the training ones), the first planned push goes away from the trap (mental world, whole
  grid); ``trap_ball_lost_rate`` and ``trap_exploration_rate``: physical episodes on the grid
  (all configs in the full run, a few in quick mode);
* ``physical_trials_to_learn``: every physical episode of the pushing phase: the exploration
  episodes the pushing SMS is learnt from (``physical_exploration_episodes``, the budget's, each
  a fresh ball placement and up to ``explore_pushes`` pushes) and the trap episodes
  (``physical_trap_episodes``: every attempt at every training configuration, failed ones
  included); the reward trials run in the mental world and are reported apart
  (``mental_reward_trials``). ``physical_trials_ratio_to_chapter`` is that count over the
  chapter's 50 + 8. What the chapter's count covers (section 17.4.5): "about 50 trials" of
  pushing followed by an attempt to get the ball, from which the reward structure is averaged
  ("these trials can also be done in the mental space"; the chapter does not say which it did),
  and "eight different single trap configurations" (one experience each). It gives no count
  for the exploration that its pushing SMS was learnt from (section 17.4.1: "repeated
  sequences" of reaching the ball with a stick, pushing and tracking it), so 58 is a lower
  bound of its physical episodes and the ratio an upper bound of ours over its.
  ``physical_trap_trials_ratio_to_chapter`` is the old figure, the trap episodes alone over 58.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from gnosys_drake.diagram import build_diagram
from gnosys_drake.learning.phases import learning_scenario, load_or_learn
from gnosys_drake.learning.pushing import (
    BUDGETS,
    EXCLUSION_BAND,
    HELD_OUT_TRAPS,
    TRAP_LENGTH,
    PushingMemory,
    TrapExperiences,
    anticipation_errors,
    evaluation_trap_places,
    explore_pushing,
    learn_trap_experience,
    make_get_the_ball,
    meetable,
    stand_beside_table,
)
from gnosys_drake.skills.push import GroovePusher
from gnosys_drake.skills.push_by_value import EXPLORATION, EXPLORATIONS, push_to_an_end
from gnosys_drake.skills.pushing_model import ANTICIPATIONS
from gnosys_drake.skills.spatial_map import SpatialMap
from gnosys_drake.world.scenario import Trap

from ._memories import QUICK_SEEDS, SEEDS, memory_folder, worst_of

CHAPTER_TRIALS = 50
CHAPTER_EXPERIENCES = 8
HELD_OUT_SEED = 12345  # the held-out physical pushes' exploration seed
BALL = "green_ball"
STICK = "blue_stick"


# ------------------------------------------------------------------------------------------
# The mental world of pushing: the pushing SMS's own anticipation, and the traps it knows of


@dataclass
class MentalOutcome:
    before: float
    after: float
    side: int
    displacement: float
    lost: bool


class MentalPusher:
    """Plays the world for :func:`~gnosys_drake.skills.push_by_value.push_to_an_end` in imagination:
    a push moves the ball where the pushing SMS anticipates (so β stays 1); a ball whose path
    crosses a trap's hole falls in. Same interface as :class:`~gnosys_drake.skills.push.GroovePusher`
    for what the push episodes use."""

    def __init__(self, model, scenario, at: float = 0.5):
        self.model = model
        self.scenario = scenario
        self.x = float(scenario.table.groove_x(at))
        self.lost = False

    def place_ball(self, at: float) -> None:
        self.x = float(self.scenario.table.groove_x(at))
        self.lost = False

    def ball_x(self) -> float:
        return self.x

    def ball_fraction(self) -> float:
        return float(self.scenario.table.groove_fraction(self.x))

    def _hole(self, trap):
        t = self.scenario.table
        c = t.groove_x(trap.at)
        return c - trap.length / 2, c + trap.length / 2

    def push(self, side: int, displacement: float) -> MentalOutcome:
        before = self.ball_fraction()
        lo, hi = self.scenario.table.groove_x_range
        x1 = float(np.clip(self.model.anticipate(self.x, side, displacement), lo, hi))
        a, b = min(self.x, x1), max(self.x, x1)
        for trap in self.scenario.traps:
            h0, h1 = self._hole(trap)
            if a <= h1 and b >= h0:  # the ball's centre passed over the hole
                self.lost = True
                x1 = float(np.clip(x1, h0, h1))
        self.x = x1
        return MentalOutcome(before, self.ball_fraction(), side, displacement, self.lost)


# ------------------------------------------------------------------------------------------
# What the evaluation needs from a memory


@dataclass
class PushingSetup:
    scenario: object  # the learning scenario (no traps are used from it)
    pushing: object  # PushingMemory
    get: object  # GetTheBall
    stand_y: float
    training: list  # the (trap, ball) placements the memory learnt on (its run record)

    @property
    def model(self):
        return self.pushing.model


def setup(memory, scenario=None) -> PushingSetup:
    scenario = scenario or learning_scenario()
    spatial = SpatialMap.from_arrays(memory.get("spatial_map").arrays)
    return PushingSetup(
        scenario,
        PushingMemory.from_memory(memory),
        make_get_the_ball(scenario, spatial),
        stand_beside_table(scenario),
        training_placements(memory),
    )


def training_placements(memory) -> list[tuple[float, float]]:
    """The (trap, ball) placements, groove fractions, that ``memory``'s pushing phase met its
    traps in, read from its run record (``learning/phases.py``)."""
    run = memory.get("run")
    if "trap_placements" not in run.arrays:
        raise KeyError(
            "the memory's run record has no trap placements (learnt before they were recorded); "
            "relearn it with `gnosys-drake learn`"
        )
    return [(float(t), float(b)) for t, b in np.asarray(run.arrays["trap_placements"]).reshape(-1, 2)]


def training_distance_cm(su: PushingSetup, places=None) -> float | None:
    """The least distance (cm along the groove) from a training trap of the memory to an
    evaluation trap place (default: the held-out grid's and the examples')."""

    t = su.scenario.table
    places = evaluation_trap_places() if places is None else places
    train = [c[0] for c in su.training]
    if not train:
        return None
    length = t.groove_x_range[1] - t.groove_x_range[0]
    return float(100 * length * np.min(np.abs(np.subtract.outer(train, places))))


def physical_pusher(scenario, traps=()):
    """A physical world with ``traps`` (groove fractions) and the stick in the pushing grip."""
    from dataclasses import replace

    world = build_diagram(replace(scenario, traps=tuple(Trap(at=t) for t in traps)), "physical")
    pusher = GroovePusher(world, STICK, BALL)
    pusher.take_stick()
    return pusher


# -- (a) anticipation ------------------------------------------------------------------------


def held_out_pushes(scenario, episodes: int = 12, pushes: int = 10, seed: int = HELD_OUT_SEED):
    pusher = physical_pusher(scenario)
    return explore_pushing(pusher, np.random.default_rng(seed), episodes, pushes)


def anticipation_stats(model, episodes, moved_threshold: float = 0.005) -> dict:
    err = anticipation_errors(model, episodes)
    moved = np.concatenate([np.abs(ep["after"] - ep["before"]) for ep in episodes]) > moved_threshold
    return {
        "pushes": int(len(err)),
        "moved_pushes": int(moved.sum()),
        "median_cm": float(100 * np.median(err)),
        "moved_median_cm": float(100 * np.median(err[moved])) if moved.any() else None,
        "p90_cm": float(100 * np.percentile(err, 90)),
    }


# -- (b) pushing to an end without traps ---------------------------------------------------


def cheaper_end(su: PushingSetup, x0: float) -> tuple[int, float]:
    """The end with less walking for the robot standing beside the table at the ball's start
    ``x0``, and the difference of the two walks' straight-line lengths (m). The spatial map's
    neuron counts (Dist_iter) are too coarse to rank ends near the middle: with this memory
    a stand at x = −0.3 counts 13 neurons to either end."""
    d = {e: float(np.hypot(*np.subtract(su.get.stand[e][:2], (x0, su.stand_y)))) for e in (-1, 1)}
    return (-1 if d[-1] < d[1] else 1), abs(d[-1] - d[1])


def clear_ends(su: PushingSetup, trials: list[dict]) -> np.ndarray:
    """Which trials have a cheaper end the robot can tell: its two walks' straight-line lengths
    differ by more than one neuron spacing of the spatial map. Dist_iter (17.21) counts the map's
    neurons, so walks closer than one spacing are the same walk to the robot, and the end its
    learnt reward prefers there says how its map grew, not how far it walks. With the seed-0
    memory that is a ball within 4.9 cm of the table's middle (spacing 7.6 cm; the walks differ by
    1.55 cm per cm off the middle). A fixed 3 cm (until session 12) held only while the learnt
    field happened to split within 1 cm of the middle (docs/decisions.md, "The cheaper end
    as the robot can tell it")."""
    return np.array([t["walk_margin"] > su.get.spacing for t in trials])


def random_starts(su: PushingSetup, n: int, seed: int) -> np.ndarray:
    """Ball places (x) out of the hand's reach from both ends."""
    lo, hi = su.get.reach_limits
    return np.random.default_rng(seed).uniform(lo + 0.005, hi - 0.005, n)


def end_trials(su: PushingSetup, starts, pusher_factory, seed: int = 0) -> list[dict]:
    rng = np.random.default_rng(seed)
    out = []
    reward = su.pushing.reward([])
    t = su.scenario.table
    for x0 in starts:
        pusher = pusher_factory()
        pusher.place_ball(float(t.groove_fraction(x0)))
        ep = push_to_an_end(pusher, su.model, reward, su.get.graspable, rng)
        want, margin = cheaper_end(su, x0)
        out.append(
            {
                "x0": float(x0),
                "end": ep.end,
                "lost": ep.lost,
                "pushes": ep.pushes,
                "explorations": ep.explorations,
                "cheaper": want,
                "walk_margin": margin,
                "path": ep.path,
            }
        )
    return out


# -- (c, d) traps ----------------------------------------------------------------------------


def first_push(su: PushingSetup, trap: float, ball: float, with_experiences: bool = True) -> int:
    """The sign of the first planned push (mental: the plan at the ball's place)."""
    reward = su.pushing.reward([trap]) if with_experiences else su.pushing.default_reward
    values = su.model.value_field(reward)
    plan = su.model.plan(float(su.scenario.table.groove_x(ball)), values)
    return 0 if plan is None else int(np.sign(plan.displacement))


GRID_OFFSETS = (-0.14, -0.1, -0.07, 0.07, 0.1, 0.14)


def trap_grid(
    su: PushingSetup, training=None, traps=None, offsets=GRID_OFFSETS, exclude: float | None = None
) -> list[tuple[float, float]]:
    """Held-out single-trap configurations (trap, ball) in groove fractions: the traps of
    ``HELD_OUT_TRAPS`` (learning/pushing.py) not within ``exclude`` (default: the learning's
    EXCLUSION_BAND, 2 cm) of a trap the memory trained on (``training``, default
    ``su.training``, its run record), balls off the hole and out of reach from both ends, and,
    as for the training configurations, a trap the ball can meet (``learning.pushing.meetable``:
    its hole at least partly outside the graspable zone of the end on its side). A hole wholly
    inside that zone is never reached (the ball is grasped first), so "away from the trap" is
    not what a right first push means there; :func:`unmeetable_grid` lists them."""

    table, limits = su.scenario.table, su.get.reach_limits
    return [c for c in _grid(su, training, traps, offsets, exclude) if meetable(table, limits, *c)]


def unmeetable_grid(su: PushingSetup, training=None, **kw) -> list[tuple[float, float]]:
    """The configurations :func:`trap_grid` leaves out: the hole lies wholly where the ball is
    already graspable from the end on the trap's side."""

    table, limits = su.scenario.table, su.get.reach_limits
    return [c for c in _grid(su, training, **kw) if not meetable(table, limits, *c)]


def _grid(su: PushingSetup, training=None, traps=None, offsets=GRID_OFFSETS, exclude=None) -> list:
    t = su.scenario.table
    lo, hi = su.get.reach_limits
    length = t.groove_x_range[1] - t.groove_x_range[0]
    training = su.training if training is None else training
    traps = HELD_OUT_TRAPS if traps is None else traps
    exclude = EXCLUSION_BAND / length if exclude is None else exclude
    train = np.array([c[0] for c in training] or [np.inf])
    hole = 0.5 * TRAP_LENGTH / length  # the hole's half length: the ball starts 2 % beyond it
    grid = []
    for trap in traps:
        trap = round(float(trap), 3)
        if np.min(np.abs(train - trap)) < exclude:  # trained there: not held out
            continue
        for off in offsets:
            ball = round(trap + off, 3)
            x = t.groove_x(ball)
            if abs(off) <= hole + 0.02 or not (lo + 0.005 < x < hi - 0.005):
                continue
            grid.append((trap, ball))
    return grid


def trap_episode(su: PushingSetup, pusher, trap: float, ball: float, seed: int = 0, with_experiences: bool = True):
    pusher.place_ball(ball)
    reward = su.pushing.reward([trap]) if with_experiences else su.pushing.default_reward
    return push_to_an_end(pusher, su.model, reward, su.get.graspable, np.random.default_rng(seed))


def mental_trap_pusher(su: PushingSetup, trap: float) -> MentalPusher:
    from dataclasses import replace

    return MentalPusher(su.model, replace(su.scenario, traps=(Trap(at=trap),)))


# ------------------------------------------------------------------------------------------
# The chapter's forms beside our deviations (docs/decisions.md, "The chapter's dynamics in the loop")


def first_push_rate(su: PushingSetup, grid, pushing=None) -> float:
    """The share of ``grid``'s configurations whose first planned push goes away from the trap,
    with ``pushing``'s experiences (default the memory's)."""
    pushing = su.pushing if pushing is None else pushing
    t = su.scenario.table
    ok = []
    for trap, ball in grid:
        plan = su.model.plan(float(t.groove_x(ball)), su.model.value_field(pushing.reward([trap])))
        ok.append((0 if plan is None else int(np.sign(plan.displacement))) == int(np.sign(ball - trap)))
    return float(np.mean(ok)) if ok else None


def planned_part_first_push_rate(su: PushingSetup, grid) -> float:
    """The held-out grid's first push taken as 17.14's planned part alone, Σ_i x̂_i m_(k_i, i)
    with the activity x of 17.10/17.9 at the ball's place (x(0) = S_i: nothing anticipated
    yet), against :func:`first_push_rate`'s plan (the winner's planned command and the pushes
    known around it, each imagined by 17.13, the best anticipated value taken)."""
    t = su.scenario.table
    model = su.model
    ok = []
    for trap, ball in grid:
        values = model.value_field(su.pushing.reward([trap]))
        commands, climbs = model.planned_commands(values)
        x = model.dynamics.bottom_up([float(t.groove_x(ball))])
        planned = (x / x.sum()) @ np.where(climbs[:, None], commands, 0.0)
        ok.append(int(np.sign(planned[1])) == int(np.sign(ball - trap)))
    return float(np.mean(ok)) if ok else None


def compare_anticipation(su: PushingSetup, held_out, grid, starts: int = 60) -> dict:
    """17.13 decoded three ways on the same memory (``PushingSMS.anticipation``): the chapter's
    argmax s_k (``"argmax"``), the argmax smoothed among the neurons next to it (``"chapter"``)
    and the population vector (``"population"``, the default). Per way: the anticipation error
    over ``held_out`` physical pushes, the held-out trap grid's first-push correctness, the
    grid's mental episodes that lose the ball (or reach no end), value-field pushing to an end
    from ``starts`` random starts (mental), and µs per anticipation."""

    model = su.model
    keep = model.anticipation
    out = {}
    try:
        for mode in ANTICIPATIONS:
            model.anticipation = mode
            t = time.perf_counter()
            ant = anticipation_stats(model, held_out)
            per = 1e6 * (time.perf_counter() - t) / max(ant["pushes"], 1)
            free = su.scenario.with_traps([])
            mental = end_trials(su, random_starts(su, starts, seed=7), lambda: MentalPusher(model, free))
            lost = [trap_episode(su, mental_trap_pusher(su, trap), trap, ball) for trap, ball in grid]
            out[mode] = {
                "anticipation_median_cm": ant["median_cm"],
                "anticipation_moved_median_cm": ant["moved_median_cm"],
                "anticipation_p90_cm": ant["p90_cm"],
                "trap_first_push_correct_rate": first_push_rate(su, grid),
                "trap_ball_lost_rate_mental": float(np.mean([e.lost or e.end == 0 for e in lost])) if lost else None,
                "end_reached_rate": float(np.mean([r["end"] != 0 and not r["lost"] for r in mental])),
                "pushes_to_an_end_median": float(np.median([r["pushes"] for r in mental])),
                "anticipate_us": per,
            }
    finally:
        model.anticipation = keep
    out["default"] = keep
    out["planned_part_first_push_correct_rate"] = planned_part_first_push_rate(su, grid)
    return out


def compare_exploration(su: PushingSetup, placements, grid, seed: int = 0, modes=None) -> dict:
    """How exploration enters the command (``push_to_an_end(exploration=...)``): 17.14's
    β-weighted blend (``"blend"``) and the bout of random pushes (``"bout"``, the default), each
    learning trap experiences afresh, physically, on ``placements`` (the memory's own training
    configurations) from the memory's pushing SMS and default reward; then the held-out grid's
    first-push correctness with what each learnt. Per way: physical trap episodes, experiences
    stored, pushes, exploratory pushes, balls lost, configurations learnt, seconds."""

    out = {}
    for mode in EXPLORATIONS if modes is None else modes:
        experiences = TrapExperiences.for_model(su.model, su.scenario.table)
        rng = np.random.default_rng(seed)
        t = time.perf_counter()
        lessons = []
        for trap, ball in placements:
            pusher = physical_pusher(su.scenario, [trap])
            lessons.append(
                learn_trap_experience(
                    pusher, su.model, su.pushing.default_reward, experiences, su.get, su.stand_y, ball, rng,
                    exploration=mode,
                )
            )  # fmt: skip
        episodes = [e for les in lessons for e in les.episodes]
        learnt = PushingMemory(su.model, su.pushing.default_reward, experiences)
        out[mode] = {
            "configs": len(placements),
            "configs_learnt": int(sum(les.learnt for les in lessons)),
            "configs_contradicted": int(sum(les.contradictions > 0 for les in lessons)),
            "trap_episodes": len(episodes),
            "episodes_lost": int(sum(e.lost for e in episodes)),
            "pushes": int(sum(e.pushes for e in episodes)),
            "exploratory_pushes": int(sum(e.explorations for e in episodes)),
            "trap_first_push_correct_rate": first_push_rate(su, grid, learnt),
            "seconds": time.perf_counter() - t,
        }
    out["default"] = EXPLORATION
    return out


# Under the existing names, the worst seed's figure (the others are counts, budgets, chapter
# numbers and timings, reported as seed 0's; every seed's own figures are in ``per_seed``).
WORST_LOWER = (
    "anticipation_median_cm",
    "anticipation_moved_median_cm",
    "anticipation_p90_cm",
    "trap_ball_lost_rate_mental",
    "trap_ball_lost_rate",
    "trap_exploration_rate",
    "physical_trials_to_learn",
    "physical_trials_ratio_to_chapter",
)
WORST_HIGHER = (
    "end_reached_rate",
    "cheaper_end_rate",
    "end_reached_rate_physical",
    "cheaper_end_rate_physical",
    "trap_first_push_correct_rate",
    "trap_first_push_correct_rate_default_only",
    "trap_first_push_correct_rate_physical",
    "trap_training_min_distance_cm",
)


def run(quick: bool = False) -> dict:
    """The ``push`` section over the memories learnt with seeds 0, 1 and 2 (quick mode: seed 0),
    in the folders of ``benchmarks/_memories.py`` (learnt there with the small budget when
    absent). Until issue 14's acceptance the full run learnt a paper-budget memory per seed in
    the run (three learns of 120 exploration episodes), so its figures were of other memories
    than the ones ``bench plan`` solved with."""

    budget = "small"
    per_seed = []
    for seed in QUICK_SEEDS if quick else SEEDS:
        t0 = time.perf_counter()
        folder = memory_folder(seed)
        memory, _ = load_or_learn(folder, budget, seed=seed)
        score = _score(memory, budget, quick, time.perf_counter() - t0)
        score["memory"] = {"folder": str(folder), "code": memory.code, "stale": memory.stale_reason()}
        per_seed.append({"seed": seed, **score})
    section = worst_of(per_seed, WORST_LOWER, WORST_HIGHER)
    section.pop("seed")
    section["seeds"] = len(per_seed)
    section["per_seed"] = per_seed
    return {"push": section}


def _score(memory, budget: str, quick: bool, learn_seconds: float) -> dict:
    su = setup(memory)
    params = memory.get("pushing_map").params

    b = BUDGETS[params.get("budget", budget)]  # the budget the memory was learnt with
    # (a) held-out physical pushes
    held_out = held_out_pushes(su.scenario, episodes=6 if quick else 20)
    ant = anticipation_stats(su.model, held_out)
    # (b) mental: 200 starts (quick 100); physical: 10 (quick 3)
    starts = random_starts(su, 100 if quick else 200, seed=7)
    mental = end_trials(su, starts, lambda: MentalPusher(su.model, su.scenario.with_traps([])))
    free_pusher = physical_pusher(su.scenario)
    phys = end_trials(su, random_starts(su, 3 if quick else 10, seed=8), lambda: free_pusher, seed=1)

    def end_rates(trials):
        reached = np.array([r["end"] != 0 and not r["lost"] for r in trials])
        clear = clear_ends(su, trials)
        cheaper = np.array([r["end"] == r["cheaper"] for r in trials])
        return float(reached.mean()), float(cheaper[clear].mean()) if clear.any() else None

    end_rate, cheaper_rate = end_rates(mental)
    phys_end_rate, phys_cheaper_rate = end_rates(phys)
    # (d) held-out trap grid
    grid = trap_grid(su)
    unmeetable = unmeetable_grid(su)
    correct = np.array([first_push(su, trap, ball) == int(np.sign(ball - trap)) for trap, ball in grid])
    default_correct = np.array([first_push(su, trap, ball, False) == int(np.sign(ball - trap)) for trap, ball in grid])
    mental_eps = [trap_episode(su, mental_trap_pusher(su, trap), trap, ball) for trap, ball in grid]
    phys_grid = grid if not quick else grid[:: max(1, len(grid) // 4)][:4]
    phys_eps = []
    for k, (trap, ball) in enumerate(phys_grid):
        phys_eps.append(trap_episode(su, physical_pusher(su.scenario, [trap]), trap, ball, seed=k))
    lost = np.array([e.lost or e.end == 0 for e in phys_eps])
    explored = np.array([e.explorations > 0 or e.contradictions > 0 for e in phys_eps])
    phys_first = np.array(
        [e.first_direction == int(np.sign(ball - trap)) for e, (trap, ball) in zip(phys_eps, phys_grid)]
    )
    # The chapter's forms beside the defaults, on this memory (docs/decisions.md).
    chapter = {
        "anticipation": compare_anticipation(su, held_out, grid, starts=30 if quick else 100),
        "exploration": compare_exploration(su, su.training[:2] if quick else su.training, grid),
    }
    trap_attempts = int(params.get("trap_attempts", 0))
    # Every physical episode of learning (module docstring): exploration + trap attempts.
    physical_trials = b.explore_episodes + trap_attempts
    chapter_trials = CHAPTER_TRIALS + CHAPTER_EXPERIENCES
    return {
        "budget": budget,
        "anticipation_median_cm": ant["median_cm"],
        "anticipation_moved_median_cm": ant["moved_median_cm"],
        "anticipation_p90_cm": ant["p90_cm"],
        "anticipation_pushes": ant["pushes"],
        "anticipation_moved_pushes": ant["moved_pushes"],
        "end_reached_rate": end_rate,
        "cheaper_end_rate": cheaper_rate,
        "end_trials_mental": len(mental),
        "end_reached_rate_physical": phys_end_rate,
        "cheaper_end_rate_physical": phys_cheaper_rate,
        "end_trials_physical": len(phys),
        "trap_grid_configs": len(grid),
        # Held out: the least distance from a trap the memory trained on (its run record) to a
        # trap of the grid or of an example scenario (learning/pushing.py: EXCLUSION_BAND).
        "trap_training_min_distance_cm": training_distance_cm(su),
        "trap_training_placements": [list(c) for c in su.training],
        # Left out of the grid: holes wholly inside a graspable zone (trap_grid); how the first
        # push goes there, for the record (toward such a trap is no mistake: nothing is lost).
        "trap_grid_unmeetable_configs": len(unmeetable),
        "trap_first_push_away_rate_unmeetable": float(
            np.mean([first_push(su, t, ball) == int(np.sign(ball - t)) for t, ball in unmeetable])
        )
        if unmeetable
        else None,
        "trap_first_push_correct_rate": float(correct.mean()),
        "trap_first_push_correct_rate_default_only": float(default_correct.mean()),
        "trap_ball_lost_rate_mental": float(np.mean([e.lost or e.end == 0 for e in mental_eps])),
        "trap_physical_configs": len(phys_eps),
        "trap_ball_lost_rate": float(lost.mean()),
        "trap_exploration_rate": float(explored.mean()),
        "trap_first_push_correct_rate_physical": float(phys_first.mean()),
        "physical_trials_to_learn": physical_trials,
        "physical_exploration_episodes": b.explore_episodes,
        "physical_exploration_pushes": int(params.get("pushes", 0)),
        "physical_trap_episodes": trap_attempts,
        "mental_reward_trials": int(params.get("reward_trials", b.reward_trials)),
        "experiences": int(params.get("experiences", 0)),
        "chapter_trials": CHAPTER_TRIALS,
        "chapter_experiences": CHAPTER_EXPERIENCES,
        "physical_trials_ratio_to_chapter": physical_trials / chapter_trials,
        "physical_trap_trials_ratio_to_chapter": trap_attempts / chapter_trials,
        "trials_ratio_to_chapter": (int(params.get("reward_trials", 0)) + physical_trials) / chapter_trials,
        "chapter_vs_deviation": chapter,
        "learn_seconds": float(params.get("seconds", learn_seconds)),
        "learn_memory_seconds": learn_seconds,
    }

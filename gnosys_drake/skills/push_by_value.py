"""The Push skill's control loop: push the ball by the pushing SMS's value field until it is
graspable from an end of the table, watching β (17.12) and exploring (17.14) when the world
contradicts the anticipation (section 17.4.5).

The learning phase (:mod:`gnosys_drake.learning.pushing`) runs it to meet traps and learn
experience fields from them; the executive runs it to act. The world is played by a pusher
(:class:`~gnosys_drake.skills.push.GroovePusher` in the physical world, or an imagined one):
``ball_x()``, ``ball_fraction()`` and ``push(side, displacement)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .pushing_model import MAX_STEP, MIN_MOVE, PushingSMS, PushPlan, motor_vector


@dataclass
class PushEpisode:
    """What happened when the robot pushed the ball toward an end in the physical world."""

    start: float  # groove fraction
    end: int  # −1, +1 (graspable end reached) or 0
    lost: bool
    contradictions: int
    explorations: int
    pushes: int
    first_direction: int  # sign of the first push's displacement
    path: list = field(default_factory=list)  # the ball's x, push by push


def finishing_push(model: PushingSMS, x: float, values, graspable) -> PushPlan | None:
    """At the top of the value field (17.14 plans nothing that climbs) with the ball not yet
    graspable: the push that the model anticipates (17.13) leaves the ball graspable from an end,
    the one whose anticipated place has the highest value (the top's own end). None if no push
    is anticipated to end the task there: then the robot explores.

    A trap experience's field peaks where its successful episode's last push left the ball, just
    inside the graspable zone; the value read at a place is an activity-weighted mean over
    neurons (17.10), so from the last ~1 cm before the zone's edge no push climbed and the
    robot explored there for a whole bout (trap case 2: 12 explorations at x = −0.357, the
    graspable edge at −0.362; docs/decisions.md, "Perception with noise on main")."""
    v = np.asarray(values, float)
    best, best_v = None, -np.inf
    for side in (-1, 1):
        for step in (-MAX_STEP, -0.6 * MAX_STEP, 0.6 * MAX_STEP, MAX_STEP):
            xa = model.anticipate(x, side, step)
            if abs(xa - x) < MIN_MOVE or not graspable(xa):
                continue
            va = model.value_at(xa, v)
            if va > best_v:
                best, best_v = PushPlan(side, step, xa, model.winner(x)), va
    return best


BETA_WINDOW = 3  # pushes over which anticipated and real moves are also compared together
# How exploration enters the command (docs/decisions.md, "The chapter's dynamics in the loop"):
# "blend" is 17.14, a = β·(planned motor vector) + (1 − β)·r every push; "bout" (our deviation,
# the default by measurement: with the blend the memory of seed 0 learnt no experience at the
# two outer training traps and trap_case_1 went into its trap) switches to EXPLORE_STEPS random
# pushes when a push's β < SURPRISE.
EXPLORATIONS = ("blend", "bout")
EXPLORATION = "bout"
SURPRISE = 0.3  # a push's β below this is a contradiction
EXPLORE_STEPS = 12  # the bout's length
# β is low-pass filtered on recovery: this much of the way back to a push's β (> 0.5) per push,
# so after a contradiction the random share 1 − β of the blend is above one half for 7 pushes
# (at 0.25: 3, and the plan pushed the ball back into the trap; docs/decisions.md).
BETA_RECOVERY = 0.1
RANDOM_SHARE = 0.5  # a push whose random share 1 − β exceeds this is counted as exploring


def blend_command(beta: float, planned, random) -> tuple[int, float]:
    """17.14 in the pushing motor space: a = β·m_planned + (1 − β)·r, both motor vectors
    (SIDE_SCALE · side, displacement) of :func:`~gnosys_drake.skills.pushing_model.motor_vector`
    (``planned`` None: no planned part). Returns the command as (side, displacement): the side
    is the sign of a's side component (the stick goes in on one side of the ball or the other),
    the displacement a's own, clipped to MAX_STEP."""
    a = (1.0 - beta) * np.asarray(random, float)
    if planned is not None:
        a = a + beta * np.asarray(planned, float)
    side = -1 if a[0] < 0 else 1
    return side, float(np.clip(a[1], -MAX_STEP, MAX_STEP))


def push_to_an_end(
    pusher,
    model: PushingSMS,
    reward,
    graspable,
    rng: np.random.Generator,
    max_pushes: int = 80,
    beta_recovery: float | None = None,
    explore_steps: int = EXPLORE_STEPS,
    explore_first: bool = False,
    exploration: str | None = None,
) -> PushEpisode:
    """Push the ball by the value field until it is graspable from an end (17.14 with β).

    Each increment's anticipated result (17.13) is compared with the sensed one (17.12): β.
    β is low-pass filtered on recovery (it falls at once to a push's β when that is below 0.5,
    and climbs back by ``beta_recovery`` (default BETA_RECOVERY) of the way per push that agrees). ``exploration``
    (default EXPLORATION) says how it enters the command:

    * ``"blend"`` (17.14): every push is a = β·m_planned + (1 − β)·r, the planned command
      (:meth:`PushingSMS.plan`, or :func:`finishing_push` at the top of the field) blended in
      motor space with a random one r (a random side, a random amount in a direction drawn
      anew at each contradiction): after a contradiction the pushes are mostly random and the
      plan's share grows back push by push. Where nothing is planned (the top of the value
      field with the ball not yet graspable) the command is r alone. ``explore_first``: the
      episode starts at β = 0.
    * ``"bout"``: when a push's β < SURPRISE the robot makes ``explore_steps`` random pushes (a
      random direction held for the bout, a random side each push), then follows the plan.
    """
    exploration = EXPLORATION if exploration is None else exploration
    beta_recovery = BETA_RECOVERY if beta_recovery is None else beta_recovery
    if exploration not in EXPLORATIONS:
        raise ValueError(f"exploration must be one of {EXPLORATIONS}, got {exploration!r}")
    blend = exploration == "blend"
    values = model.value_field(reward)
    policy = model.planned_commands(values)
    x = pusher.ball_x()
    ep = PushEpisode(pusher.ball_fraction(), 0, False, 0, 0, 0, 0, [x])
    beta = 0.0 if blend and explore_first else 1.0
    window = []
    explore_left = explore_steps if explore_first and not blend else 0
    explore_dir = float(rng.choice([-1.0, 1.0]))
    explore_side = int(rng.choice([-1, 1]))
    for _ in range(max_pushes):
        end = graspable(x)
        if end:
            ep.end = end
            break
        plan = model.plan(x, values, policy)
        if plan is None and explore_left == 0:
            plan = finishing_push(model, x, values, graspable)
        if blend:
            # 17.14: the planned part weighted by β, the random part by 1 − β.
            weight = beta if plan is not None else 0.0
            r = motor_vector(int(rng.choice([-1, 1])), explore_dir * rng.uniform(0.4, 1.0) * MAX_STEP)
            m_plan = None if plan is None else motor_vector(plan.side, plan.displacement)
            side, step = blend_command(weight, m_plan, r)
            exploring = 1.0 - weight > RANDOM_SHARE
            ep.explorations += int(exploring)
        elif explore_left > 0 or plan is None:
            if explore_left == 0:
                explore_left = explore_steps
            if explore_left == explore_steps and not (explore_first and ep.pushes == 0):
                explore_dir = float(rng.choice([-1.0, 1.0]))
            # The direction is held for the bout, the side of the stick drawn per push: random
            # pushing "in different directions", about half of which move the ball.
            explore_side = int(rng.choice([-1, 1]))
            explore_left -= 1
            ep.explorations += 1
            exploring = True
            side, step = explore_side, explore_dir * rng.uniform(0.4, 1.0) * MAX_STEP
        else:
            exploring = False
            side, step = plan.side, plan.displacement
        if ep.pushes == 0:
            ep.first_direction = int(np.sign(step))
        anticipated = model.anticipate(x, side, step)
        outcome = pusher.push(side, step)
        ep.pushes += 1
        x = pusher.ball_x()
        ep.path.append(x)
        b = model.beta(anticipated, x)
        # β also over the last few pushes together: small anticipated moves that never happen
        # (the ball stuck where the model expects it to creep along) add up to a contradiction.
        window.append((anticipated - ep.path[-2], x - ep.path[-2]))
        expected, real = (sum(w[k] for w in window[-BETA_WINDOW:]) for k in (0, 1))
        # Only a shortfall adds up: a ball that went farther than anticipated the way it was
        # pushed is not stuck (each push's own β still sees a single surprise). Held-out trap
        # (0.35, 0.42) with the noise on: three pushes carried the ball 4.1 cm farther toward the
        # goal than the model said (each push's β ≥ 0.71), the window's β was 0.26, and the
        # robot explored 11 times 3 cm from the graspable zone.
        short = real * np.sign(expected) < abs(expected)
        acting = not exploring if blend else explore_left == 0  # on the plan (for the bout: as before)
        if len(window) >= BETA_WINDOW and acting and short:
            b = min(b, model.beta(expected, real))
        beta = (1 - beta_recovery) * beta + beta_recovery * b if b > 0.5 else b
        if outcome.lost:
            ep.lost = True
            ep.contradictions += 1
            break
        if b < SURPRISE:
            ep.contradictions += 1
            explore_left = 0 if blend else explore_steps
            explore_dir = float(rng.choice([-1.0, 1.0])) if blend else explore_dir
            window.clear()
    return ep

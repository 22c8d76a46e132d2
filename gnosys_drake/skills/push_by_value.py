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

from .pushing_model import MAX_STEP, MIN_MOVE, PushingSMS, PushPlan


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


def push_to_an_end(
    pusher,
    model: PushingSMS,
    reward,
    graspable,
    rng: np.random.Generator,
    max_pushes: int = 80,
    beta_recovery: float = 0.25,
    explore_steps: int = 12,
    explore_first: bool = False,
) -> PushEpisode:
    """Push the ball by the value field until it is graspable from an end (17.14 with β).

    Each increment's anticipated result is compared with the sensed one (17.12). When β falls
    (the world contradicts the model) the robot explores: β is low-pass filtered, so for a few
    pushes the command is mostly the random part r of 17.14 (a random direction held for the
    exploration bout, random side each push), until the ball moves as anticipated again and the
    value field takes over.
    """
    values = model.value_field(reward)
    policy = model.planned_commands(values)
    x = pusher.ball_x()
    ep = PushEpisode(pusher.ball_fraction(), 0, False, 0, 0, 0, 0, [x])
    beta = 1.0
    window = []
    explore_left = explore_steps if explore_first else 0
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
        if explore_left > 0 or plan is None:
            if explore_left == 0:
                explore_left = explore_steps
            if explore_left == explore_steps and not (explore_first and ep.pushes == 0):
                explore_dir = float(rng.choice([-1.0, 1.0]))
            # The direction is held for the bout, the side of the stick drawn per push: random
            # pushing "in different directions", about half of which move the ball.
            explore_side = int(rng.choice([-1, 1]))
            explore_left -= 1
            ep.explorations += 1
            side, step = explore_side, explore_dir * rng.uniform(0.4, 1.0) * MAX_STEP
        else:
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
        if len(window) >= BETA_WINDOW and explore_left == 0 and short:
            b = min(b, model.beta(expected, real))
        beta = (1 - beta_recovery) * beta + beta_recovery * b if b > 0.5 else b
        if outcome.lost:
            ep.lost = True
            ep.contradictions += 1
            break
        if b < 0.3:
            ep.contradictions += 1
            explore_left = explore_steps
            window.clear()
    return ep

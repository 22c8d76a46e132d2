"""The physical world's real-time factor (simulated seconds per wall-clock second) on two loads:

- **arm sweep**: Push-Move-Reach's world with every arm joint, the fingers and the base moving
  slowly; the objects only rest on their supports (little contact work);
- **push**: the pushing skill (:class:`~gnosys_drake.skills.push.GroovePusher`, what the pushing
  exploration and every physical push run) in the same world (Push-Move-Reach is also the
  learning scenario), the stick taken into the pushing grip: the held stick's tip
  in the groove, pushing the ball along it push after push (the stick stays in the groove
  between pushes on the same side), the ball rolling ahead of it and coming to rest; waits for
  the ball included, as in every real push. The first push (the stick put into the groove) is
  not timed.

``real_time_factor`` is the slower of the two, in wall-clock time; ``*_cpu_real_time_factor``
is the same per CPU second of this process, which the other processes sharing the machine
change much less (they take a core: the wall-clock factor falls, the CPU one hardly);
``push_over_sweep`` is the ratio of the CPU factors. Anchor: real time (a factor of 1); the
target is at least 5x on a 2-core machine. Setting up (building the diagrams, the pushing
grip's PMP reaches) is not timed.
"""

from __future__ import annotations

import time

import numpy as np

from gnosys_drake.diagram import build_diagram
from gnosys_drake.learning.phases import learning_scenario
from gnosys_drake.skills.push import GroovePusher
from gnosys_drake.world.examples import scenario_path
from gnosys_drake.world.plant import HOME_POSTURE
from gnosys_drake.world.scenario import load_scenario

PUSH_START = 0.15  # the ball's groove fraction before the first push
PUSH_STEP = 0.06  # m: each timed push's slide (the ball moves about 5 cm)


def arm_sweep(seconds: float) -> tuple[float, float, float, object]:
    """(simulated seconds, wall seconds, CPU seconds, world config) of the arm-and-base sweep."""

    gd = build_diagram(load_scenario(scenario_path("push_move_reach.yaml")), "physical")
    dt = 0.05
    home = np.array(HOME_POSTURE)
    start, cpu = time.perf_counter(), time.process_time()
    t = 0.0
    while t < seconds - 1e-9:
        # A slow sweep of every joint and a slow drive along the table: the arm's dynamics,
        # the base's contact-free motion and the objects' resting contacts all in the step.
        phase = 2 * np.pi * t / 4.0
        gd.command(
            arm_position=home + np.array([0.6, -0.5, 0.6, 0.5, 1.0]) * np.sin(phase),
            base_velocity=[0.15 * np.cos(phase), 0.0, 0.0],
            gripper=[0.5 + 0.5 * np.sin(phase)],
        )
        gd.advance(dt)
        t += dt
    return seconds, time.perf_counter() - start, time.process_time() - cpu, gd.world.config


def groove_pushes(pushes: int) -> dict:
    """``pushes`` timed pushes of the ball along the groove from its left side (stick in the
    groove throughout): simulated and wall seconds, how far the ball went, and whether the
    stick stayed in."""

    gd = build_diagram(learning_scenario().with_traps([]), "physical")
    pusher = GroovePusher(gd, "blue_stick", "green_ball")
    pusher.place_ball(PUSH_START)
    pusher.take_stick()
    pusher.push(-1, PUSH_STEP)  # puts the stick into the groove left of the ball (not timed)
    x0, sim0 = pusher.ball_x(), gd.context.get_time()
    in_groove = True
    start, cpu = time.perf_counter(), time.process_time()
    for _ in range(pushes):
        outcome = pusher.push(-1, PUSH_STEP)
        in_groove &= pusher.down_side == -1 and not outcome.lost
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    return {
        "sim_seconds": gd.context.get_time() - sim0,
        "wall_seconds": wall,
        "cpu_seconds": cpu,
        "pushes": pushes,
        "ball_travel_m": pusher.ball_x() - x0,
        "stick_stayed_in_groove": bool(in_groove),
    }


def run(quick: bool = False) -> dict:
    sim, wall, cpu, config = arm_sweep(1.0 if quick else 4.0)
    push = groove_pushes(2 if quick else 8)
    sweep_rtf = sim / wall
    push_rtf = push["sim_seconds"] / push["wall_seconds"]
    return {
        "world": {
            "real_time_factor": round(min(sweep_rtf, push_rtf), 3),
            "arm_sweep_real_time_factor": round(sweep_rtf, 3),
            "arm_sweep_sim_seconds": sim,
            "arm_sweep_wall_seconds": round(wall, 3),
            "arm_sweep_cpu_real_time_factor": round(sim / cpu, 3),
            "push_real_time_factor": round(push_rtf, 3),
            "push_sim_seconds": round(push["sim_seconds"], 3),
            "push_wall_seconds": round(push["wall_seconds"], 3),
            "push_cpu_real_time_factor": round(push["sim_seconds"] / push["cpu_seconds"], 3),
            "push_pushes": push["pushes"],
            "push_ball_travel_m": round(push["ball_travel_m"], 4),
            "push_stick_stayed_in_groove": push["stick_stayed_in_groove"],
            "push_over_sweep": round((push["sim_seconds"] / push["cpu_seconds"]) / (sim / cpu), 3),
            "target_real_time_factor": 5.0,
            "time_step": config.time_step,
            "contact_model": f"{config.contact_model} ({config.discrete_contact_approximation})",
        }
    }

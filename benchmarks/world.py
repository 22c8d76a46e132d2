"""The physical world's real-time factor on Push-Move-Reach with the arm and the base moving.

Anchor: real time (a factor of 1); the target is at least 5x on a 2-core machine.
"""

from __future__ import annotations

import time

import numpy as np


def run(quick: bool = False) -> dict:
    from gnosys_drake.cli import scenario_path
    from gnosys_drake.diagram import build_diagram
    from gnosys_drake.world.plant import HOME_POSTURE
    from gnosys_drake.world.scenario import load_scenario

    scenario = load_scenario(scenario_path("push_move_reach.yaml"))
    gd = build_diagram(scenario, "physical")
    seconds = 1.0 if quick else 4.0
    dt = 0.05
    home = np.array(HOME_POSTURE)
    start = time.perf_counter()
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
    wall = time.perf_counter() - start
    config = gd.world.config
    return {
        "world": {
            "real_time_factor": round(seconds / wall, 3),
            "sim_seconds": seconds,
            "wall_seconds": round(wall, 3),
            "time_step": config.time_step,
            "contact_model": f"{config.contact_model} ({config.discrete_contact_approximation})",
        }
    }

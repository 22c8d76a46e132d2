"""The Actor's bookkeeping of a step (mind/solve.py ``Actor.run``): a failure the world reports
reaches the solve as it was said, whatever the recording's ghost does."""

import numpy as np
import pytest
from solve_helpers import example_scenario

from gnosys_drake.mind.executive import Plan, Step
from gnosys_drake.mind.solve import ActionFailed, Actor, PhysicalLog


class _GhostThatCannotDraw:
    def play(self, step, t0, t1):
        raise ValueError("no pose for the ghost")


def test_a_ghost_that_cannot_be_drawn_does_not_hide_the_worlds_failure(repo_root, learnt_memory):
    s = example_scenario(repo_root, "magnetic_sticks")
    log = PhysicalLog()
    actor = Actor(s, learnt_memory, np.random.default_rng(0), log)
    actor.ghost = _GhostThatCannotDraw()
    names = [o.name for o in s.objects if o.type == "stick"]
    # A couple asked of a hand that holds nothing: the world's answer is the failure.
    plan = Plan("feasible", "test", [Step("couple", names[0], {"with": names[1]})])
    with pytest.raises(ActionFailed, match="does not hold") as failed:
        actor.run(plan)
    assert any("ghost" in note for note in getattr(failed.value, "__notes__", [])), "the ghost's trouble is noted"
    assert len(log.steps) == 1 and log.actions == 0, "the step is reported, as failed, and not counted as acted"


def test_a_ghost_that_cannot_be_drawn_fails_a_step_that_succeeded(repo_root, learnt_memory):
    """Where nothing else went wrong, a broken ghost is a bug of the recording and is raised."""
    s = example_scenario(repo_root, "magnetic_sticks")
    actor = Actor(s, learnt_memory, np.random.default_rng(0), PhysicalLog())
    actor.ghost = _GhostThatCannotDraw()
    with pytest.raises(ValueError, match="no pose for the ghost"):
        actor.run(Plan("feasible", "test", [Step("release", None, {})]))

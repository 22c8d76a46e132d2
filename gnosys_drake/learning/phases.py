"""The developmental phases, in order, into one memory (``gnosys-drake learn``).

1. the spatial map: random exploration of the playground (section 17.4.2);
2. pushing: the pushing SMS from real pushes, the reward structure from trials, experiences of
   traps (sections 17.4.3–17.4.5);
3. play: which perceived features tell that two objects join end to end (the coupling affordance
   of Betty's hook), found by handling sticks in the physical world
   (:mod:`gnosys_drake.learning.play`).

Each phase learns on the chapter's playground with the Push–Move–Reach table (the memory is
about this robot's body and this table; the ball, stick and traps of later scenarios vary).
Play needs sticks of both kinds, which the learning scenario lacks: it uses a play room made
from the learning scenario with its objects replaced by three short sticks drawn from a seeded
distribution (:func:`gnosys_drake.learning.play.draw_play_world`). Its generator is the
memory's seed's own play stream (``PLAY_STREAM``), so which world a seed plays in does not
change when an earlier phase draws more or fewer numbers. The pushing phase's training trap
placements likewise come from their own stream (``TRAP_STREAM``), and the run record keeps
them (``trap_placements``), so that an evaluation can check its placements are held out.
"""

from __future__ import annotations

import shutil
import sys
import time
from pathlib import Path

import numpy as np

from .._workers import process_pool
from ..robot.memory import Memory
from ..skills.spatial_map import SpatialMap
from ..world.examples import scenario_path
from ..world.scenario import Scenario, load_scenario
from .play import play as learn_play
from .pushing import BUDGETS as PUSH_BUDGETS
from .pushing import EXCLUSION_BAND, learn_pushing
from .spatial_map import learn_spatial_map_phase

BUDGET_NAMES = ("small", "paper")
LEARNING_SCENARIO = "push_move_reach.yaml"
PLAY_STREAM = 3  # the play phase's generator: default_rng((seed, PLAY_STREAM))
TRAP_STREAM = 4  # the training trap placements' generator: default_rng((seed, TRAP_STREAM))


def learning_scenario() -> Scenario:
    return load_scenario(scenario_path(LEARNING_SCENARIO))


def learn_memory(budget: str = "small", seed: int = 0, scenario: Scenario | None = None, progress=None) -> Memory:
    """Run every phase; ``progress(phase, done, total)`` reports as they go."""
    if budget not in BUDGET_NAMES:
        raise ValueError(f"budget must be one of {', '.join(BUDGET_NAMES)}, got {budget!r}")
    scenario = scenario or learning_scenario()
    rng = np.random.default_rng(seed)
    memory = Memory()
    t0 = time.perf_counter()
    # Play needs nothing the other phases learn (its world and generator are its own), so it runs
    # in a process of its own from the start, on the core the serial phases (the spatial map, the
    # trap experiences) leave idle: the same memory, sooner.
    with process_pool(1) as pool:
        playing = pool.submit(_play_section, scenario, seed)
        pushing_run = _learn_spatial_and_pushing(memory, scenario, budget, seed, rng, progress)
        arrays, params = playing.result()
    if progress is not None:
        progress("play", 1, 1)
    memory.put("affordances", arrays, params, seed)
    # The run record keeps the trap placements learnt on, so an evaluation can check that its
    # own placements are held out (benchmarks/push.py: training_placements).
    run = {"seconds": np.array([time.perf_counter() - t0]), **pushing_run}
    memory.put("run", run, {"budget": budget, "scenario": scenario.name, "trap_exclusion_band_m": EXCLUSION_BAND}, seed)
    return memory


def _play_section(scenario: Scenario, seed: int):
    """The play phase, in a worker process: its memory section (arrays, params)."""
    return learn_play(scenario, np.random.default_rng((seed, PLAY_STREAM))).section()


def _learn_spatial_and_pushing(memory: Memory, scenario: Scenario, budget: str, seed: int, rng, progress) -> dict:
    """The spatial map and the pushing phases into ``memory``; the pushing phase's run record."""
    # The spatial map always gets the chapter's 23,350 steps (driven in the physical base world,
    # ~25-40 s): a smaller map cannot navigate round the table's ends (docs/decisions.md).
    arrays, params = learn_spatial_map_phase(
        scenario, "paper", rng=rng, progress=None if progress is None else (lambda d, t: progress("spatial map", d, t))
    )
    memory.put("spatial_map", arrays, params, seed)
    spatial = SpatialMap.from_arrays(arrays)
    trap_rng = np.random.default_rng((seed, TRAP_STREAM))
    pushing = learn_pushing(scenario, spatial, rng, PUSH_BUDGETS[budget], progress=progress, trap_rng=trap_rng)
    stats = {k: v for k, v in pushing.stats.items() if k != "lessons"}
    for name, section in pushing.sections().items():
        memory.put(name, section, {"budget": budget, **stats}, seed)
    return pushing.run_record()


def load_or_learn(
    folder: str | Path, budget: str = "small", seed: int = 0, progress=None, say=None, relearn_stale: bool = False
) -> tuple[Memory, bool]:
    """The memory in ``folder`` if there is one, else learn it and save it there. Returns
    (memory, learnt_now).

    A memory there that other learning code made (:mod:`gnosys_drake.provenance`) is used as
    it is, and ``say`` notes it; with ``relearn_stale`` (the demo, whose ``out/memory`` is a
    cache) it is copied to ``memory-<its fingerprint>.npz`` (nothing is lost), ``say`` tells
    why, and a new one is learnt in its place. ``say`` defaults to stderr: stdout is for results
    (the benchmarks print their JSON there)."""
    folder = Path(folder)
    if say is None:
        say = _to_stderr
    if (folder / "memory.npz").exists():
        memory = Memory.load(folder)
        stale = memory.stale_reason()
        if stale is None:
            return memory, False
        if not relearn_stale:
            say(f"note: the memory in {folder}: {stale}; plans may differ from a fresh memory's")
            return memory, False
        kept = folder / f"memory-{(memory.code or {}).get('learning', 'unrecorded')}.npz"
        shutil.copy2(folder / "memory.npz", kept)  # the stale one stays in place until the new one is saved
        say(f"the memory in {folder} is out of date: {stale}; kept it as {kept.name} and learning a new one")
    memory = learn_memory(budget, seed, progress=progress)
    memory.save(folder)
    return memory, True


def _to_stderr(text: str) -> None:
    print(text, file=sys.stderr)

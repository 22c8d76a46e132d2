"""Test-wide set-up: no network. Every model must come from models/sdf/.

``DRAKE_ALLOW_NETWORK=meshcat`` forbids Drake every download and allows only Meshcat's own
server on localhost, which the HTML recordings need.
"""

import os

import pytest


def pytest_configure(config):
    os.environ["DRAKE_ALLOW_NETWORK"] = "meshcat"
    os.environ.setdefault("MPLBACKEND", "Agg")
    cache = config.rootpath / ".pytest_cache" / "drake-offline"
    os.environ["GNOSYS_OFFLINE_CACHE"] = str(cache)
    from gnosys_drake.models import ensure_offline_parsing

    ensure_offline_parsing()


def pytest_collection_modifyitems(session, config, items):
    """Files in the order that keeps both test workers busy (``make test``: ``--dist loadfile
    --no-loadscope-reorder``): the first file that needs the learnt memory, then every file that
    needs none, then the rest. The worker that takes the first learns the memory (~3.5 min)
    while the other runs the files that need none, instead of waiting on the learning's lock.
    A file counts as needing the memory when its text names ``learnt_memory`` (some ask for the
    fixture by name at run time); a wrong guess only costs time, never a result."""
    files = {}
    for item in items:
        if item.path not in files:  # a file's tests may ask for it indirectly (getfixturevalue)
            files[item.path] = "learnt_memory" in item.path.read_text()
    memory = [f for f, needs in files.items() if needs]
    order = memory[:1] + [f for f, needs in files.items() if not needs] + memory[1:]
    rank = {f: k for k, f in enumerate(order)}
    items.sort(key=lambda item: rank[item.path])  # stable: a file's own order is kept


@pytest.fixture(scope="session")
def repo_root(pytestconfig):
    return pytestconfig.rootpath


# -- the learnt memory (issue 5; the executive's tests use it too) ----------------------------

_LEARN_BUDGET, _LEARN_SEED = "small", 0


def _learning_key() -> str:
    """The cached memory's key: the budget, the seed and the learning code's fingerprint (the
    one memory headers record, :mod:`gnosys_drake.provenance`)."""
    from gnosys_drake.provenance import learning_fingerprint

    return f"{_LEARN_BUDGET}-{_LEARN_SEED}-{learning_fingerprint()}"


@pytest.fixture(scope="session")
def learnt_memory_folder(pytestconfig):
    """A folder holding the memory ``learn_memory("small", seed=0)`` makes (``memory.npz``).

    Learnt once (about 3 min on 2 cores) and cached under the pytest cache, keyed by a hash of
    the code, models and scenario it depends on, so a stale memory is never used;
    ``pytest --cache-clear`` or ``GNOSYS_RELEARN=1`` forces a new one. While developing,
    ``GNOSYS_TEST_MEMORY=FOLDER`` uses the memory in FOLDER as it is (never in CI)."""
    from pathlib import Path

    from gnosys_drake.learning.phases import learn_memory
    from gnosys_drake.robot.memory import Memory, MemoryFileError

    if os.environ.get("GNOSYS_TEST_MEMORY") and not os.environ.get("CI"):
        return Path(os.environ["GNOSYS_TEST_MEMORY"])
    import fcntl

    key = _learning_key()
    folder = pytestconfig.cache.mkdir(f"gnosys-memory-{key}")
    # Under pytest-xdist every worker asks for the memory: one learns it, the others wait on
    # the lock and then load it (``GNOSYS_RELEARN=1`` relearns once per run, not per worker).
    run = os.environ.get("PYTEST_XDIST_TESTRUNUID", str(os.getpid()))
    with open(folder / "learning.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        fresh = (folder / f"learnt-in-{run}").exists()
        if (os.environ.get("GNOSYS_RELEARN") != "1" or fresh) and (folder / "memory.npz").exists():
            try:
                Memory.load(folder)
                return folder
            except MemoryFileError:
                pass
        learn_memory(_LEARN_BUDGET, seed=_LEARN_SEED).save(folder)
        for old in folder.glob("learnt-in-*"):
            old.unlink()
        (folder / f"learnt-in-{run}").touch()
    return folder


@pytest.fixture(scope="session")
def chapter_spatial_map_pickle(pytestconfig):
    """The bytes of a pickle of ``learn_spatial_map(playground, CHAPTER_STEPS, seed 0)``: the chapter's map
    (Fig. 17.7), learnt by physical exploration in about a minute.

    test_sms_spatial_map.py and test_move_skill.py each learnt it, which was two minutes of one
    core in every run; now whichever worker asks first learns it (the others wait on the lock),
    cached under the pytest cache and keyed like the memory by the learning code's fingerprint.
    Each module unpickles its own copy (``pickle.loads``), so a test that adapts
    the map cannot change another's."""
    import fcntl
    import pickle

    import numpy as np

    from gnosys_drake.learning.spatial_map import CHAPTER_STEPS, learn_spatial_map
    from gnosys_drake.provenance import learning_fingerprint
    from gnosys_drake.world.scenario import load_scenario

    folder = pytestconfig.cache.mkdir(f"gnosys-chapter-map-{learning_fingerprint()}")
    path = folder / "chapter_map.pkl"
    with open(folder / "learning.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not path.exists():
            scenario = load_scenario(pytestconfig.rootpath / "scenarios" / "playground.yaml")
            learnt = learn_spatial_map(scenario, CHAPTER_STEPS, rng=np.random.default_rng(0))
            tmp = path.with_suffix(".tmp")
            tmp.write_bytes(pickle.dumps(learnt))
            tmp.replace(path)
    return path.read_bytes()


@pytest.fixture(scope="session")
def learnt_memory(learnt_memory_folder):
    """The learnt :class:`~gnosys_drake.robot.memory.Memory` (spatial map + pushing phase)."""
    from gnosys_drake.robot.memory import Memory

    return Memory.load(learnt_memory_folder)

"""Worker processes that end with their parent: the package's one process-pool factory.

:func:`process_pool` is a ``spawn`` :class:`~concurrent.futures.ProcessPoolExecutor` (Drake
does not survive a fork) whose every worker first starts a daemon thread watching its parent:
the pipe that multiprocessing's spawn leaves between them (``parent_process().sentinel``),
whose write end only the parent holds. The kernel closes that end when the parent dies,
however it dies (``kill -9`` included), the read end reaches end-of-file, and the worker
exits at once with :data:`EXIT_PARENT_GONE`. With the workers gone, multiprocessing's
resource tracker (which lives while any of them holds its pipe) ends too.

Why this rather than Linux's ``prctl(PR_SET_PDEATHSIG)``: see docs/decisions.md ("Worker
processes end with their parent"); in short, the death signal follows the parent *thread*
that spawned the worker, and a pool may spawn from a thread that ends before the pool does.
"""

from __future__ import annotations

import os
import threading

EXIT_PARENT_GONE = 70  # sysexits' EX_SOFTWARE: the worker did not finish its work


def process_pool(workers: int, initializer=None, initargs=()):
    """A spawn process pool of ``workers`` workers that end with this process.

    ``initializer(*initargs)`` (a module-level function, as for any spawn pool) runs in each
    worker after its parent watch has started, so a parent killed while a worker initialises
    (imports Drake, builds its diagram) still ends it."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    if int(workers) < 1:
        raise ValueError(f"a process pool needs at least 1 worker, got {workers}")
    return ProcessPoolExecutor(
        max_workers=int(workers),
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_start_worker,
        initargs=(initializer, tuple(initargs)),
    )


def _start_worker(initializer, initargs) -> None:
    watch_parent()
    if initializer is not None:
        initializer(*initargs)


def watch_parent() -> bool:
    """In a process started by multiprocessing, exit as soon as the parent is gone; False
    (and nothing watched) in any other process."""
    import multiprocessing

    parent = multiprocessing.parent_process()
    sentinel = getattr(parent, "sentinel", None)
    if sentinel is None:
        return False
    threading.Thread(target=_exit_when_closed, args=(sentinel,), name="parent-watch", daemon=True).start()
    return True


def _exit_when_closed(sentinel) -> None:
    from multiprocessing.connection import wait

    wait([sentinel])  # readable only at end-of-file: the parent wrote its last byte at spawn
    os._exit(EXIT_PARENT_GONE)  # no clean-up: the parent that would collect the results is gone

"""Optional numba JIT for the hot kernels (the SMS, the base's free space).

The kernels are written in the subset of Python that numba compiles. With numba installed
they run compiled (measured: the map learns ~1-3 µs a sample, see docs/decisions.md); without
it the same functions run as plain Python, correct but about 1000× slower, and a warning says
so once. ``GNOSYS_NO_NUMBA=1`` forces the plain-Python path (used to compare the two).
"""

from __future__ import annotations

import os
import warnings

try:  # numba is a soft dependency: the layer must import (and be right) without it
    if os.environ.get("GNOSYS_NO_NUMBA"):
        raise ImportError("disabled by GNOSYS_NO_NUMBA")
    import numba as _numba

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only where numba is missing
    _numba = None
    HAVE_NUMBA = False


def njit(func):
    """``numba.njit(cache=True)`` when numba is available, else the function unchanged."""
    if HAVE_NUMBA:
        # cache=True: the first import compiles (~seconds) and writes __pycache__; later
        # processes (tests, benchmark workers) load the machine code instead of recompiling.
        return _numba.njit(cache=True, nogil=True)(func)
    return func


def warn_if_slow() -> None:
    """Warn once that the kernels run uncompiled."""
    if not HAVE_NUMBA and not getattr(warn_if_slow, "_done", False):
        warn_if_slow._done = True
        warnings.warn(
            "numba is not installed: the SMS kernels run as plain Python (~1000x slower)",
            RuntimeWarning,
            stacklevel=3,
        )

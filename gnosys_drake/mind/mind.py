"""The Mind diagram lives in :mod:`gnosys_drake.robot.mind` (below learning/ and mind/, which both
build it); this name stays because skills/reach.py's error message points users here."""

from ..robot.mind import STILL, Mind, Settable

__all__ = ["Mind", "Settable", "STILL"]

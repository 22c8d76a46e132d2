"""Where the shipped SDFormat models live, and a package map that finds them offline.

``models/sdf/package.xml`` declares the ROS-style package ``gnosys_drake``; every shipped model
loads as ``package://gnosys_drake/<file>.sdf``. In a source checkout (editable install) the folder
is ``<repo>/models/sdf``; in a wheel it is the data package ``gnosys_drake.models_sdf``.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

PACKAGE_NAME = "gnosys_drake"


@lru_cache(maxsize=1)
def models_dir() -> Path:
    """The folder that holds ``package.xml`` and the SDF files."""
    source = Path(__file__).resolve().parent.parent / "models" / "sdf"
    if (source / "package.xml").is_file():
        return source
    installed = Path(__file__).resolve().parent / "models_sdf"
    if (installed / "package.xml").is_file():
        return installed
    raise FileNotFoundError(
        f"gnosys_drake models not found (looked in {source} and {installed}); reinstall the package"
    )


def package_url(filename: str) -> str:
    """``package://gnosys_drake/<filename>`` for a shipped model file."""
    return f"package://{PACKAGE_NAME}/{filename}"


def add_package(parser) -> None:
    """Register the ``gnosys_drake`` package with a ``pydrake.multibody.parsing.Parser``."""
    package_map = parser.package_map()
    if not package_map.Contains(PACKAGE_NAME):
        package_map.AddPackageXml(str(models_dir() / "package.xml"))

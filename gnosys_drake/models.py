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


def prepare_offline_cache(cache_home: Path) -> Path:
    """Make Drake's parser usable with ``DRAKE_ALLOW_NETWORK=none``, proving we need no network.

    drake 1.51.1's ``Parser`` registers Drake's remote ``drake_models`` package on construction,
    and with networking disabled that registration throws unless the package is in Drake's
    download cache (``$XDG_CACHE_HOME/drake/package_map/<sha256>-<prefix sha256>``). This writes an EMPTY
    ``drake_models`` package there: the parser then constructs offline, and any use of a
    ``package://drake_models/...`` file fails at once (file not found) instead of downloading.
    Point ``XDG_CACHE_HOME`` at ``cache_home`` before using Drake. Returns the stub folder.
    """
    import hashlib
    import json

    import pydrake

    spec = Path(pydrake.__file__).parent / "share" / "drake" / "multibody" / "parsing" / "drake_models.json"
    remote = json.loads(spec.read_text())
    # Drake names the cached download <archive sha256>-<sha256 of the strip prefix>.
    prefix_hash = hashlib.sha256(remote.get("strip_prefix", "").encode()).hexdigest()
    folder = Path(cache_home) / "drake" / "package_map" / f"{remote['sha256']}-{prefix_hash}"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "package.xml").write_text(
        '<?xml version="1.0"?>\n<package format="2"><name>drake_models</name><version>0.0.0</version>'
        "<description>Empty offline stand-in: gnosys_drake ships its own models.</description>"
        '<maintainer email="none@example.org">none</maintainer><license>none</license></package>\n'
    )
    return folder


def ensure_offline_parsing() -> None:
    """If ``DRAKE_ALLOW_NETWORK`` forbids package downloads, point this process's Drake cache at
    a private folder holding the empty ``drake_models`` stand-in (see :func:`prepare_offline_cache`).

    The user's own Drake cache is never touched: the stand-in would hide the real package.
    """
    import os

    allowed = os.environ.get("DRAKE_ALLOW_NETWORK")
    if allowed is None or "package_map" in allowed.split(":"):
        return
    cache_home = Path(os.environ.get("GNOSYS_OFFLINE_CACHE", Path.home() / ".cache" / "gnosys_drake" / "offline"))
    prepare_offline_cache(cache_home)
    os.environ["XDG_CACHE_HOME"] = str(cache_home)

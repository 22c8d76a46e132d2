"""Showing a scenario's physical world: live in Meshcat, or recorded to a self-contained page."""

from __future__ import annotations

import time
from pathlib import Path

from .._files import atomic_write_text
from ..diagram import build_diagram
from ..mind.solve import solve
from ..world.scenario import Scenario


class MeshcatUnavailable(RuntimeError):
    """Meshcat cannot start (DRAKE_ALLOW_NETWORK forbids even its localhost server)."""


def _meshcat():
    import os

    from pydrake.geometry import Meshcat

    try:
        return Meshcat()
    except RuntimeError as exc:
        if "DRAKE_ALLOW_NETWORK" in str(exc):
            raise MeshcatUnavailable(
                f"Meshcat is disabled by DRAKE_ALLOW_NETWORK={os.environ.get('DRAKE_ALLOW_NETWORK')!r}; "
                "set DRAKE_ALLOW_NETWORK=meshcat to allow its localhost server and no downloads"
            ) from None
        raise


def record_scene(scenario: Scenario, out: Path, seconds: float = 1.0, meshcat=None) -> Path:
    """Simulate ``seconds`` of the physical world and write Meshcat's recording as HTML."""
    meshcat = meshcat or _meshcat()
    gd = build_diagram(scenario, "physical", meshcat=meshcat, prefix="real")
    visualizer = gd.visualizers[0]
    visualizer.StartRecording(False)
    gd.advance(seconds)
    visualizer.StopRecording()
    visualizer.PublishRecording()
    out = Path(out)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(meshcat.StaticHtml(), encoding="utf-8")
    tmp.replace(out)
    return out


def serve_scene(scenario: Scenario) -> None:  # pragma: no cover - interactive
    """Serve the physical world in Meshcat, simulating in real time until interrupted."""
    meshcat = _meshcat()
    gd = build_diagram(scenario, "physical", meshcat=meshcat, prefix="real")
    gd.simulator.set_target_realtime_rate(1.0)
    print(f"Meshcat: {meshcat.web_url()}  (Ctrl-C to stop)", flush=True)
    while True:
        gd.advance(0.1)
        time.sleep(0.0)


def run_solve(scenario, memory, imagine_only=False, html=None) -> dict:
    """Solve, optionally recording the physical run to a self-contained HTML page."""
    meshcat = None
    if html is not None and not imagine_only:
        meshcat = _meshcat()
    report = solve(scenario, memory, imagine_only=imagine_only, meshcat=meshcat, record=meshcat is not None)
    if meshcat is not None:
        atomic_write_text(Path(html), meshcat.StaticHtml())
        report["html"] = str(html)
    return report

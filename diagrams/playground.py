"""The GNOSYS playground (Fig. 17.1) in Drake: the world, the robot and the diagram's picture.

    python diagrams/playground.py [SCENARIO] [--out DIR] [--quick]

Writes DIR/playground.html (a Meshcat recording of the physical world: the robot drives along
the table and moves its arm), DIR/playground_diagram.dot (GetGraphvizString of the one diagram)
and, if Graphviz's `dot` is installed, DIR/playground_diagram.svg.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default=str(ROOT / "scenarios" / "playground.yaml"))
    parser.add_argument("--out", default=str(ROOT / "out" / "playground"))
    parser.add_argument("--quick", action="store_true", help="a short recording (for the tests)")
    args = parser.parse_args(argv)

    from gnosys_drake.diagram import build_diagram
    from gnosys_drake.models import ensure_offline_parsing
    from gnosys_drake.viz.scene import _meshcat
    from gnosys_drake.world.plant import HOME_POSTURE
    from gnosys_drake.world.scenario import load_scenario

    ensure_offline_parsing()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    scenario = load_scenario(args.scenario)
    meshcat = _meshcat()
    gd = build_diagram(scenario, "physical", meshcat=meshcat, prefix="real")
    dot = gd.diagram.GetGraphvizString(max_depth=2)
    (out / "playground_diagram.dot").write_text(dot)
    if shutil.which("dot"):
        subprocess.run(
            ["dot", "-Tsvg", str(out / "playground_diagram.dot"), "-o", str(out / "playground_diagram.svg")], check=True
        )

    visualizer = gd.visualizers[0]
    visualizer.StartRecording(False)
    seconds = 0.5 if args.quick else 4.0
    home = np.array(HOME_POSTURE)
    t = 0.0
    while t < seconds:
        s = np.sin(2 * np.pi * t / 4.0)
        gd.command(base_velocity=[0.2 * s, 0.0, 0.0], arm_position=home + np.array([0.5, -0.6, 0.8, 0.6, 0.0]) * s)
        gd.advance(0.05)
        t += 0.05
    visualizer.StopRecording()
    visualizer.PublishRecording()
    (out / "playground.html").write_text(meshcat.StaticHtml())
    print(f"wrote {out / 'playground.html'} and {out / 'playground_diagram.dot'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

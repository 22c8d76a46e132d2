"""Draw the one diagram: ``python docs/diagram.py`` writes docs/diagram.dot (and diagram.svg if
Graphviz's ``dot`` is installed) from ``diagram.GetGraphvizString()``.

The physical world with the Mind of the skills (the PMP inside), built from
``scenarios/push_move_reach.yaml``; two levels deep (deeper, the MultibodyPlant's internals
drown the picture). ``--depth N`` and ``--world mental`` change that.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", choices=("physical", "mental"), default="physical")
    parser.add_argument("--depth", type=int, default=2)
    parser.add_argument("--out", default=str(HERE / "diagram.dot"))
    args = parser.parse_args(argv)

    from gnosys_drake.diagram import build_diagram
    from gnosys_drake.models import ensure_offline_parsing
    from gnosys_drake.robot.mind import Mind
    from gnosys_drake.world.examples import scenario_path
    from gnosys_drake.world.scenario import load_scenario

    ensure_offline_parsing()
    gd = build_diagram(load_scenario(scenario_path("push_move_reach.yaml")), args.world, mind=Mind())
    out = Path(args.out)
    out.write_text(gd.diagram.GetGraphvizString(max_depth=args.depth))
    print(f"wrote {out}")
    dot = shutil.which("dot")
    if dot:
        svg = out.with_suffix(".svg")
        subprocess.run([dot, "-Tsvg", str(out), "-o", str(svg)], check=True)
        print(f"wrote {svg}")
    else:
        print("Graphviz's dot is not installed: no SVG (apt-get install graphviz)")


if __name__ == "__main__":
    main()

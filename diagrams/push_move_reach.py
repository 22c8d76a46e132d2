"""Push-Move-Reach (Fig. 17.14): imagine, then act, and show both.

    python diagrams/push_move_reach.py [SCENARIO] [--memory DIR] [--out DIR] [--quick]

Writes DIR/push_move_reach.json (the solve report), DIR/push_move_reach.html (Meshcat: the
physical run, with the imagined end of the plan as a ghost) and DIR/push_move_reach.png (the
imagined ball path in the pushing SMS over the value field, and the walk on the spatial map).
--quick imagines only (no physical run, no HTML). The memory is learnt into --memory if absent.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default=str(ROOT / "scenarios" / "push_move_reach.yaml"))
    parser.add_argument("--memory", default=os.environ.get("GNOSYS_MEMORY", str(ROOT / "out" / "memory")))
    parser.add_argument("--out", default=str(ROOT / "out" / "push_move_reach"))
    parser.add_argument("--quick", action="store_true", help="imagine only")
    args = parser.parse_args(argv)

    from gnosys_drake.learning.phases import load_or_learn
    from gnosys_drake.models import ensure_offline_parsing
    from gnosys_drake.viz.figures import push_move_reach_figure
    from gnosys_drake.viz.scene import run_solve
    from gnosys_drake.world.scenario import load_scenario

    ensure_offline_parsing()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    memory, _ = load_or_learn(args.memory, "small", seed=0)
    scenario = load_scenario(args.scenario)
    report = run_solve(
        scenario, memory, imagine_only=args.quick, html=None if args.quick else out / "push_move_reach.html"
    )
    (out / "push_move_reach.json").write_text(json.dumps(report, indent=2) + "\n")
    push_move_reach_figure(scenario, memory, report, out / "push_move_reach.png")
    print(f"{report['outcome']}: {report['reason']}")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

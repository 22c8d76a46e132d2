"""The ``gnosys-drake`` command.

Usage errors and bad input (a malformed scenario, a missing file) print one line naming the
problem and exit with status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from .mind.memory import MemoryFileError
from .viz.scene import MeshcatUnavailable
from .world.scenario import ScenarioError

EXIT_USAGE = 2


class UsageError(Exception):
    """Bad input from the user: reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_USAGE)


def _make_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="gnosys-drake", description="GNOSYS on Drake: a robot that imagines its actions before it acts.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    show = sub.add_parser("show", help="build a scenario's world and show it in Meshcat, or write an HTML page")
    show.add_argument("scenario", help="scenario YAML file")
    show.add_argument("--html", metavar="OUT", help="write a self-contained HTML page instead of serving Meshcat")
    show.add_argument("--seconds", type=float, default=1.0, help="simulated seconds to record (default 1)")

    learn = sub.add_parser("learn", help="run the developmental phases and save the memory")
    learn.add_argument("--out", default="out/memory", help="memory folder (default out/memory)")
    learn.add_argument("--budget", choices=("small", "paper"), default="small", help="learning budget (default small)")
    learn.add_argument("--seed", type=int, default=0, help="random seed (default 0)")

    bench = sub.add_parser("bench", help="benchmarks, side by side with their anchors")
    bench.add_argument("names", nargs="*", metavar="NAME", help="benchmarks to run (default: all)")
    bench.add_argument("--json", metavar="OUT", help="write the results as JSON")
    bench.add_argument("--quick", action="store_true", help="small budgets (for a smoke test)")

    demo = sub.add_parser("demo", help="the main job: the Push-Move-Reach playground, written to OUT")
    demo.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    return parser


def main(argv=None) -> int:
    parser = _make_parser()
    args = parser.parse_args(argv)
    from .models import ensure_offline_parsing

    ensure_offline_parsing()
    try:
        return {"show": _show, "learn": _learn, "bench": _bench, "demo": _demo}[args.command](args)
    except (ScenarioError, UsageError, MeshcatUnavailable, MemoryFileError) as exc:
        print(f"gnosys-drake: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("gnosys-drake: interrupted", file=sys.stderr)
        return 130


def _show(args) -> int:
    from .viz.scene import record_scene, serve_scene
    from .world.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    if args.seconds <= 0 or args.seconds > 60:
        raise UsageError(f"--seconds must be in (0, 60], got {args.seconds:g}")
    if args.html:
        out = _writable(args.html)
        record_scene(scenario, out, seconds=args.seconds)
        print(f"wrote {out}")
        return 0
    serve_scene(scenario)
    return 0


class _Progress:
    """One tqdm bar per phase of a long job (on stderr)."""

    def __init__(self):
        self.bars = {}

    def __call__(self, phase, done, total):
        from tqdm import tqdm

        bar = self.bars.get(phase)
        if bar is None:
            bar = self.bars[phase] = tqdm(total=total, desc=phase, unit="step", leave=True)
        bar.update(done - bar.n)
        if done >= total:
            bar.close()

    def close(self):
        for bar in self.bars.values():
            bar.close()


def _learn(args) -> int:
    from .learning.phases import learn_memory

    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"{out} is a file; --out takes a folder")
    progress = _Progress()
    try:
        memory = learn_memory(args.budget, args.seed, progress=progress)
    finally:
        progress.close()
    path = memory.save(out)
    print(f"wrote {path}")
    return 0


def _bench(args) -> int:
    from .benchmarks.runner import AVAILABLE, run_benchmarks

    names = args.names or list(AVAILABLE)
    unknown = [n for n in names if n not in AVAILABLE]
    if unknown:
        raise UsageError(f"unknown benchmark {', '.join(unknown)} (available: {', '.join(AVAILABLE)})")
    out = _writable(args.json) if args.json else None
    results = run_benchmarks(names, quick=args.quick)
    text = json.dumps(results, indent=2)
    print(text)
    if out is not None:
        _atomic_write_text(out, text + "\n")
    return 0


def _demo(args) -> int:
    from .viz.scene import record_scene
    from .world.scenario import load_scenario

    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    scenario = load_scenario(scenario_path("push_move_reach.yaml"))
    html = out_dir / "push_move_reach.html"
    record_scene(scenario, html, seconds=1.0)
    print(f"wrote {html}")
    return 0


def scenario_path(name: str) -> Path:
    """A shipped example scenario, from the source checkout."""
    path = Path(__file__).resolve().parent.parent / "scenarios" / name
    if not path.is_file():
        raise UsageError(f"example scenario {name} not found (run from a source checkout)")
    return path


def _writable(path: str) -> Path:
    out = Path(path)
    parent = out.parent if str(out.parent) else Path(".")
    if out.is_dir():
        raise UsageError(f"{out} is a folder; give a file name")
    parent.mkdir(parents=True, exist_ok=True)
    if not os.access(parent, os.W_OK):
        raise UsageError(f"cannot write into {parent}")
    return out


def _atomic_write_text(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

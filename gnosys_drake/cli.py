"""The ``gnosys-drake`` command.

Usage errors and bad input (a malformed scenario, a missing file) print one line naming the
problem and exit with status 2, never a traceback. Output to a reader that went away
(``gnosys-drake solve … | head -1``) ends quietly with status 141, as a Unix tool's would.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from ._files import atomic_write_text
from .batch import BatchError, run_batch
from .benchmarks.runner import AVAILABLE, MissingAnchor, run_benchmarks
from .generate import FAMILIES, GenerationError, write_families
from .learning.phases import learn_memory, load_or_learn
from .models import ensure_offline_parsing
from .robot.memory import Memory, MemoryFileError
from .viz.figures import push_move_reach_figure
from .viz.gallery import GalleryError, write_gallery
from .viz.scene import MeshcatUnavailable, record_scene, run_solve, serve_scene
from .world.examples import find_scenario, scenario_path
from .world.scenario import ScenarioError, load_scenario

EXIT_USAGE = 2
EXIT_CLOSED_PIPE = 128 + 13  # 141: a shell's status for a tool ended by SIGPIPE


class UsageError(Exception):
    """Bad input from the user: reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_USAGE)


_SCENARIO_HELP = "scenario YAML file, or the name of a shipped example (e.g. push_move_reach)"


def _make_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="gnosys-drake", description="GNOSYS on Drake: a robot that imagines its actions before it acts."
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    show = sub.add_parser("show", help="build a scenario's world and show it in Meshcat, or write an HTML page")
    show.add_argument("scenario", help=_SCENARIO_HELP)
    show.add_argument("--html", metavar="OUT", help="write a self-contained HTML page instead of serving Meshcat")
    show.add_argument("--seconds", type=float, default=1.0, help="simulated seconds to record (default 1)")

    learn = sub.add_parser("learn", help="run the developmental phases and save the memory")
    learn.add_argument("--out", default="out/memory", help="memory folder (default out/memory)")
    learn.add_argument("--budget", choices=("small", "paper"), default="small", help="learning budget (default small)")
    learn.add_argument("--seed", type=int, default=0, help="random seed (default 0)")

    solve = sub.add_parser("solve", help="imagine, then act: solve a scenario's goal")
    solve.add_argument("scenario", help=_SCENARIO_HELP)
    solve.add_argument("--memory", default="out/memory", help="memory folder from `learn` (default out/memory)")
    solve.add_argument("--imagine-only", action="store_true", help="plan in imagination; take no physical action")
    solve.add_argument("--json", metavar="OUT", help="write the report as JSON")
    solve.add_argument("--html", metavar="OUT", help="write a Meshcat recording of the physical run")

    bench = sub.add_parser("bench", help="benchmarks, side by side with their anchors")
    bench.add_argument("names", nargs="*", metavar="NAME", help="benchmarks to run (default: all)")
    bench.add_argument("--json", metavar="OUT", help="write the results as JSON")
    bench.add_argument("--quick", action="store_true", help="small budgets (for a smoke test)")

    batch = sub.add_parser(
        "batch",
        help="solve many scenarios in parallel processes or on a Dask cluster (resumable)",
        description="Solve many scenarios in parallel worker processes (or on a Dask cluster with --scheduler). "
        "Each finished scenario appends one JSON line to the --json file (scenario, key, status, report or error); "
        "run the same command again after a kill and it skips what is done.",
    )
    batch.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="scenario YAML files or example names")
    batch.add_argument(
        "--workers", type=int, default=None, help="worker processes (default: one per core; 1 solves in this process)"
    )
    batch.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a Dask scheduler (e.g. tcp://host:8786) instead of local processes; needs gnosys_drake[dask]",
    )
    batch.add_argument(
        "--memory",
        default="out/memory",
        help="memory folder from `learn`, readable by every worker (default out/memory)",
    )
    batch.add_argument("--imagine-only", action="store_true", help="plan in imagination; take no physical action")
    batch.add_argument(
        "--json",
        metavar="OUT",
        default="out/batch.jsonl",
        help="JSON-lines results file, appended and resumed (default out/batch.jsonl)",
    )
    batch.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")

    generate = sub.add_parser(
        "generate",
        help="draw scenario files of a family, with their expected outcomes from the geometry (expected.json)",
        description="Draw COUNT scenarios of FAMILY (or of every family: all) from SEED into OUT, with the "
        "expected outcome of each, decided from the true geometry, in OUT/expected.json (never in the scenario "
        "files). The same arguments write the same bytes.",
    )
    generate.add_argument("family", metavar="FAMILY", help="a scenario family, or all")
    generate.add_argument("--count", type=int, default=10, help="scenarios per family (default 10)")
    generate.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    generate.add_argument("--out", required=True, metavar="DIR", help="folder for the scenario files and expected.json")

    demo = sub.add_parser("demo", help="the main job: learn (if needed), then solve Push-Move-Reach")
    demo.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    demo.add_argument(
        "--memory", default="out/memory", help="memory folder, learnt there if missing (default out/memory)"
    )
    _add_figures_parser(sub)
    return parser


def _add_figures_parser(sub) -> None:
    figures = sub.add_parser("figures", help="write the chapter's figures (PNG) from a learnt memory")
    figures.add_argument("--out", default="docs/figures", help="output folder (default docs/figures)")
    figures.add_argument(
        "--memory", default="out/memory", help="memory folder, learnt there if missing (default out/memory)"
    )
    figures.add_argument("--quick", action="store_true", help="no physical runs (plans imagined only; for tests)")


def main(argv=None) -> int:
    try:
        parser = _make_parser()
        args = parser.parse_args(argv)

        ensure_offline_parsing()
        try:
            status = {
                "show": _show,
                "learn": _learn,
                "solve": _solve,
                "bench": _bench,
                "demo": _demo,
                "batch": _batch,
                "figures": _figures,
                "generate": _generate,
            }[args.command](args)
        except (ScenarioError, UsageError, MeshcatUnavailable, MemoryFileError) as exc:
            print(f"gnosys-drake: error: {exc}", file=sys.stderr)
            return EXIT_USAGE
        except KeyboardInterrupt:
            print("gnosys-drake: interrupted", file=sys.stderr)
            return 130
        sys.stdout.flush()  # a reader gone away (`| head -1`) shows here, not in the interpreter's exit
        return status
    except BrokenPipeError:
        if not _stdout_closed():
            raise  # some other pipe broke: not the reader's choice, a real error
        # Python's recipe: nothing more can reach the reader, and the exit's own flush must not
        # fail again, so stdout becomes /dev/null. The status is what a shell reports for a Unix
        # tool that SIGPIPE ended (`yes | head -1`), without dying by the signal: clean-ups run.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
        return EXIT_CLOSED_PIPE


def _stdout_closed() -> bool:
    """Whether stdout's reader has gone (a pipe or socket with no one at the other end)."""
    import select

    try:
        poller = select.poll()
        poller.register(sys.stdout.fileno(), 0)
        return any(events & (select.POLLERR | select.POLLHUP) for _, events in poller.poll(0))
    except (AttributeError, OSError, ValueError):  # no real stdout (replaced, closed) or no poll()
        return False


def _show(args) -> int:
    scenario = load_scenario(find_scenario(args.scenario))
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


def _solve(args) -> int:
    scenario = load_scenario(find_scenario(args.scenario))
    if scenario.goal is None:
        raise UsageError(f"{args.scenario}: the scenario has no goal to solve")
    memory = Memory.load(args.memory)
    stale = memory.stale_reason()
    if stale:
        print(
            f"note: {args.memory}: {stale}; plans may differ from a fresh memory's (`gnosys-drake learn` makes one)",
            file=sys.stderr,
        )
    json_out = _writable(args.json) if args.json else None
    html_out = _writable(args.html) if args.html else None
    report = run_solve(scenario, memory, imagine_only=args.imagine_only, html=html_out)
    text = json.dumps(report, indent=2)
    if json_out is not None:
        atomic_write_text(json_out, text + "\n")
    print(text)
    return 0


def _bench(args) -> int:
    names = args.names or list(AVAILABLE)
    unknown = [n for n in names if n not in AVAILABLE]
    if unknown:
        raise UsageError(f"unknown benchmark {', '.join(unknown)} (available: {', '.join(AVAILABLE)})")
    out = _writable(args.json) if args.json else None
    try:
        results = run_benchmarks(names, quick=args.quick)
    except MissingAnchor as exc:  # checked before any benchmark runs
        raise UsageError(str(exc)) from None
    text = json.dumps(results, indent=2)
    print(text)
    if out is not None:
        atomic_write_text(out, text + "\n")
    return 0


def _batch(args) -> int:
    """Many solves; exit 0 if every scenario has a report, 1 if some have an error record."""
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be at least 1, got {args.workers}")
    if args.workers is not None and args.scheduler:
        raise UsageError("give --workers or --scheduler, not both")
    out = _writable(args.json)
    try:
        summary = run_batch(
            [_example_or_file(s) for s in args.scenarios],
            args.memory,
            out,
            imagine_only=args.imagine_only,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=not args.no_progress,
        )
    except BatchError as exc:
        raise UsageError(str(exc)) from None
    print(summary.line())
    for record in summary.failed:
        print(f"  {record['scenario']}: {record['error']}")
    return 1 if summary.failed else 0


def _generate(args) -> int:
    """Write generated scenarios and their manifest of expected outcomes."""
    families = list(FAMILIES) if args.family == "all" else [args.family]
    if args.family != "all" and args.family not in FAMILIES:
        raise UsageError(f"unknown scenario family {args.family!r} (families: {', '.join(FAMILIES)}, or all)")
    if args.count < 1:
        raise UsageError(f"--count must be at least 1, got {args.count}")
    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"{out} is a file; --out takes a folder")
    try:
        manifest = write_families(families, args.count, args.seed, out)
    except OSError as exc:
        raise UsageError(f"cannot write into {out}: {exc.strerror or exc}") from None
    except GenerationError as exc:
        print(f"gnosys-drake: error: {exc}", file=sys.stderr)
        return 1
    outcomes = [e["expected"] for e in manifest["scenarios"]]
    print(
        f"wrote {len(outcomes)} scenarios ({outcomes.count('success')} expected success, "
        f"{outcomes.count('impossible')} impossible) and {out / 'expected.json'}"
    )
    return 0


def _example_or_file(argument: str) -> str:
    """An example's file for an example's name; anything else as given (the batch reports it)."""
    try:
        return str(find_scenario(argument))
    except ScenarioError:
        return argument


def _demo(args) -> int:
    """The main job: learn the memory if none is cached, solve Push-Move-Reach, write it all."""
    import time

    t0 = time.perf_counter()
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    memory = _memory_learnt_if_missing(Path(args.memory), relearn_stale=True)
    scenario = load_scenario(scenario_path("push_move_reach.yaml"))
    html = out_dir / "push_move_reach.html"
    report = run_solve(scenario, memory, html=html)
    report_path = out_dir / "push_move_reach.json"
    atomic_write_text(report_path, json.dumps(report, indent=2) + "\n")
    figure = out_dir / "push_move_reach.png"
    push_move_reach_figure(scenario, memory, report, figure)
    figures = [figure]
    print(f"outcome: {report['outcome']} — {report['reason']}")
    print("plan: " + " → ".join(f"{s['skill']} {s['object'] or ''}".strip() for s in report["plan"]))
    print(f"wrote {report_path}, {html}" + "".join(f", {f}" for f in figures))
    print(f"done in {time.perf_counter() - t0:.0f} s")
    return 0 if report["outcome"] == "success" else 1


def _figures(args) -> int:
    """The figure gallery (gnosys_drake/viz/gallery.py): learn the memory if there is none."""
    out, memory_dir = Path(args.out), Path(args.memory)
    for path, what in ((out, "--out"), (memory_dir, "--memory")):
        if path.exists() and not path.is_dir():
            raise UsageError(f"{path} is a file; {what} takes a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"cannot make {out}: {exc.strerror}") from None
    if not os.access(out, os.W_OK):
        raise UsageError(f"cannot write into {out}")
    memory = _memory_learnt_if_missing(memory_dir)
    try:
        numbers = write_gallery(out, memory, quick=args.quick)
    except GalleryError as exc:
        print(f"gnosys-drake: error: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {len(numbers)} figures and gallery.json into {out}")
    return 0


def _memory_learnt_if_missing(memory_dir: Path, relearn_stale: bool = False):
    """The memory in ``memory_dir``, learnt there first (small budget, seed 0, progress bars) if
    there is none, or (``relearn_stale``, the demo's cache) if other code learnt it."""
    progress = _Progress()
    try:
        memory, learnt = load_or_learn(
            memory_dir, "small", seed=0, progress=progress, say=_note, relearn_stale=relearn_stale
        )
    finally:
        progress.close()
    print(("learnt and saved" if learnt else "using the") + f" memory in {memory_dir}")
    return memory


def _note(text: str) -> None:
    print(text, file=sys.stderr)


def _writable(path: str) -> Path:
    out = Path(path)
    parent = out.parent if str(out.parent) else Path(".")
    if out.is_dir():
        raise UsageError(f"{out} is a folder; give a file name")
    parent.mkdir(parents=True, exist_ok=True)
    if not os.access(parent, os.W_OK):
        raise UsageError(f"cannot write into {parent}")
    return out


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

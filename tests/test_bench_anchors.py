"""A benchmark whose anchor package is missing stops with one clear error before it runs,
and `gnosys-drake bench` reports it in one line with exit status 2 (never a null result).

The package is made unimportable by putting ``None`` in ``sys.modules`` (Python's own way of
blocking an import): the real check, the real CLI, no benchmark is replaced.
"""

import sys

import pytest

from gnosys_drake import cli
from gnosys_drake.benchmarks.runner import MissingAnchor, check_anchors, run_benchmarks


@pytest.fixture
def no_minigng(monkeypatch):
    monkeypatch.setitem(sys.modules, "minigng", None)


def _says_what_and_how(message: str) -> None:
    assert "minigng" in message and "sms" in message
    assert "make bench" in message and "pip install gnosys_drake[bench]" in message


def test_missing_anchor_is_an_error_naming_the_package(no_minigng):
    with pytest.raises(MissingAnchor) as err:
        run_benchmarks(["sms"], quick=True)
    _says_what_and_how(str(err.value))


def test_anchors_are_checked_before_any_benchmark_runs(no_minigng, monkeypatch):
    # `world` (no anchor) comes before `sms` (missing anchor): it must never start.
    from gnosys_drake.benchmarks import world

    ran = []
    monkeypatch.setattr(world, "run", lambda quick=False: ran.append("world") or {})
    with pytest.raises(MissingAnchor) as err:
        run_benchmarks(["world", "sms"], quick=True)
    _says_what_and_how(str(err.value))
    assert ran == [], "a benchmark ran before every anchor was checked"


def test_cli_reports_a_missing_anchor_in_one_line_exit_2(no_minigng, capsys):
    assert cli.main(["bench", "world", "sms", "--quick"]) == cli.EXIT_USAGE
    captured = capsys.readouterr()
    lines = [line for line in captured.err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("gnosys-drake: error: "), captured.err
    _says_what_and_how(lines[0])
    assert captured.out == ""  # nothing ran, nothing printed


def test_installed_anchor_passes_the_check():
    pytest.importorskip("minigng")
    (module,) = check_anchors(["sms"])
    assert module.ANCHORS == {"minigng": "minigng==0.1.1"}


def test_worst_of_reports_the_worst_seed_under_each_name_and_seed_zero_elsewhere():
    from gnosys_drake.benchmarks._memories import worst_of

    per_seed = [
        {"seed": 0, "solved_rate": 1.0, "error_cm": 0.4, "rate_or_none": None, "configs": 29},
        {"seed": 1, "solved_rate": 0.875, "error_cm": 0.9, "rate_or_none": 0.5, "configs": 31},
        {"seed": 2, "solved_rate": 1.0, "error_cm": 0.2, "rate_or_none": 0.8, "configs": 30},
    ]
    out = worst_of(per_seed, lower_is_better=("error_cm",), higher_is_better=("solved_rate", "rate_or_none"))
    assert out["solved_rate"] == 0.875 and out["error_cm"] == 0.9
    assert out["rate_or_none"] == 0.5  # a seed with nothing to count is left out, not taken as worst
    assert out["configs"] == 29 and out["seed"] == 0  # names not compared are seed 0's
    assert per_seed[0]["solved_rate"] == 1.0  # the seeds' own figures are left as they were

"""The figure gallery (issue 16): ``write_gallery`` in its short mode on the learnt memory, the
``gnosys-drake figures`` command's usage errors, and docs/figures.md in step with the PNGs
committed in docs/figures/."""

import json
import re
import subprocess
import sys

import pytest

from gnosys_drake.viz.gallery import FIGURES, MAX_BYTES, write_gallery

PNG = b"\x89PNG\r\n\x1a\n"


def test_the_short_gallery_writes_small_pngs_and_their_numbers(tmp_path, learnt_memory):
    lines = []
    numbers = write_gallery(tmp_path, learnt_memory, quick=True, log=lines.append)
    short = [name for name, needs in FIGURES.items() if needs != "physical"]
    assert sorted(numbers) == sorted(short)
    for name in short:
        data = (tmp_path / name).read_bytes()
        assert data[:8] == PNG, name
        assert len(data) <= MAX_BYTES, f"{name}: {len(data)} bytes"
    summary = json.loads((tmp_path / "gallery.json").read_text())
    assert summary["quick"] is True and set(summary["figures"]) == set(short)
    # The numbers come from the memory and the imagined plans, not from the drawing.
    sm = learnt_memory.get("spatial_map").arrays
    assert numbers["fig17_07_spatial_map.png"]["neurons"] == int(sm["map_active"].sum())
    pmr = numbers["fig17_14_push_move_reach.png"]
    assert pmr["outcome"] == "success" and pmr["plan"][:3] == ["move", "grasp", "push"]
    assert pmr["green_ball_imagined_x"] < 0, "pushed left, away from the trap at 0.75"
    assert "couple" in numbers["bettys_hook.png"]["plan"]
    runs = numbers["fig17_12_trap_trials.png"]["runs"]
    assert runs[0]["reward"] == "default" and runs[0]["lost"], "the default field alone meets the trap"
    assert all(not r["lost"] for r in runs[1:]), "with the experiences every case ends in reach"
    assert any("imagined only" in line for line in lines)


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "gnosys_drake.cli", "figures", *args], capture_output=True, text=True, timeout=120
    )


def test_figures_usage_errors_are_one_line_and_exit_2(tmp_path):
    a_file = tmp_path / "a_file"
    a_file.write_text("not a folder")
    bad = tmp_path / "bad_memory"
    bad.mkdir()
    (bad / "memory.npz").write_bytes(b"not a memory")
    cases = [
        (["--out", str(a_file), "--memory", str(bad)], "takes a folder"),
        (["--out", str(tmp_path / "out"), "--memory", str(a_file)], "takes a folder"),
        (["--out", str(tmp_path / "out"), "--memory", str(bad)], "memory"),
        (["--out", str(a_file / "below")], "cannot make"),
        (["--dpi", "3"], "unrecognized arguments"),
    ]
    for args, says in cases:
        result = _cli(*args)
        assert result.returncode == 2, (args, result.stderr)
        err = result.stderr.strip().splitlines()
        assert "Traceback" not in result.stderr, result.stderr
        assert err and says in err[-1], (args, result.stderr)
        assert len([line for line in err if "error" in line]) == 1
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir()), "nothing written"


def test_docs_figures_page_names_every_committed_png(repo_root):
    folder = repo_root / "docs" / "figures"
    committed = sorted(p.name for p in folder.glob("*.png"))
    assert committed, "the gallery is committed in docs/figures/"
    assert sorted(FIGURES) == committed, "docs/figures/ holds exactly the gallery's figures"
    page = (repo_root / "docs" / "figures.md").read_text()
    named = set(re.findall(r"figures/([\w.-]+\.png)", page))
    assert named == set(committed), f"on the page, not committed: {named - set(committed)}; " + (
        f"committed, not on the page: {set(committed) - named}"
    )
    for name in committed:
        assert (folder / name).stat().st_size <= MAX_BYTES, name
    readme = (repo_root / "README.md").read_text()
    shown = set(re.findall(r"docs/figures/([\w.-]+\.png)", readme))
    assert shown and shown <= set(committed), "the README shows some of the committed figures"
    assert "docs/figures.md" in readme


def test_a_traced_solve_records_the_physical_run(repo_root, learnt_memory):
    """The trace the gallery draws from: stacking solved physically, sampled every 0.05 s."""
    import numpy as np

    from gnosys_drake.mind.solve import solve
    from gnosys_drake.mind.trace import PhysicalTrace
    from gnosys_drake.world.scenario import load_scenario

    scenario = load_scenario(repo_root / "scenarios" / "stacking.yaml")
    trace = PhysicalTrace(period=0.05)
    report = solve(scenario, learnt_memory, trace=trace)
    assert report["outcome"] == "success", report["reason"]
    a = trace.arrays()
    assert [s.skill for s in trace.steps] == [s["skill"] for s in report["plan"]]
    assert all(s.start <= s.end for s in trace.steps) and trace.steps[-1].end == pytest.approx(a["t"][-1], abs=0.06)
    gaps = np.diff(a["t"])
    assert gaps.min() > 0 and gaps.max() < 0.05 + 0.011, "one sample every period (a step late at most)"
    assert a["base"].shape == (len(a["t"]), 3) and a["objects"].shape == (len(a["t"]), len(scenario.objects), 7)
    stand = report["plan"][0]["to"]
    k = trace.at(trace.steps[0].end)
    assert np.hypot(*(a["base"][k, :2] - stand[:2])) < 0.05, "the walk ended at the imagined stand"
    i = scenario.object_names().index("yellow_cylinder")
    held = a["held"][trace.at(trace.steps[1].end)]
    assert held == i, "holding the yellow cylinder when the grasp step ended"
    np.testing.assert_allclose(a["objects"][-1, i, :3], report["final"]["objects"]["yellow_cylinder"], atol=0.01)
    with pytest.raises(ValueError, match="period must be positive"):
        PhysicalTrace(period=0.0)

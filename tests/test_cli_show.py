"""`gnosys-drake show --html` and `bench world` run end to end, offline."""

import json
import subprocess
import sys


def test_show_writes_a_self_contained_page(tmp_path, repo_root):
    out = tmp_path / "pmr.html"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "gnosys_drake.cli",
            "show",
            str(repo_root / "scenarios" / "push_move_reach.yaml"),
            "--html",
            str(out),
            "--seconds",
            "0.2",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    html = out.read_text()
    assert html.startswith("<!DOCTYPE html>") or "<html" in html[:500]
    # The scene and its animation are embedded (as base64 MeshCat commands), not fetched.
    assert len(html) > 200_000 and "meshcat" in html.lower()
    assert "http://localhost" not in html


def test_bench_world_reports_its_fields(tmp_path):
    out = tmp_path / "b.json"
    result = subprocess.run(
        [sys.executable, "-m", "gnosys_drake.cli", "bench", "world", "--quick", "--json", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    world = json.loads(out.read_text())["world"]
    assert world["real_time_factor"] > 0.5
    # The contact-rich load: the stick stays in the groove and the ball rolls ahead of it.
    assert world["push_stick_stayed_in_groove"] and world["push_ball_travel_m"] > 0.05
    assert world["push_cpu_real_time_factor"] > 0.5 and world["arm_sweep_cpu_real_time_factor"] > 0.5
    assert world["real_time_factor"] == min(world["arm_sweep_real_time_factor"], world["push_real_time_factor"])
    assert world["time_step"] == 0.002 and "sap" in world["contact_model"]

"""The package as a user meets it: the public API, the typed marker, and a wheel that carries
its models and example scenarios, so that ``gnosys-drake solve push_move_reach`` works after a
plain ``pip install``."""

import os
import subprocess
import sys
import zipfile

import pytest

import gnosys_drake


def test_public_api_names_resolve():
    assert set(gnosys_drake.__all__) == {"build_diagram", "load_scenario", "Memory", "learn_memory", "solve"}
    from gnosys_drake.robot.memory import Memory

    assert gnosys_drake.Memory is Memory
    assert all(callable(getattr(gnosys_drake, name)) for name in gnosys_drake.__all__)
    with pytest.raises(AttributeError):
        getattr(gnosys_drake, "no_such_name")


def test_import_does_not_load_drake():
    code = "import sys, gnosys_drake; print('pydrake' in sys.modules)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.stdout.strip() == "False", result.stderr


def test_solve_through_the_public_api(learnt_memory):
    from gnosys_drake.world.examples import scenario_path

    report = gnosys_drake.solve(
        gnosys_drake.load_scenario(scenario_path("two_traps")), learnt_memory, imagine_only=True
    )
    assert report["outcome"] == "impossible" and report["physical"]["actions"] == 0


@pytest.fixture(scope="module")
def wheel(tmp_path_factory, repo_root):
    out = tmp_path_factory.mktemp("wheel")
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "-q",
            "--no-deps",
            "--no-build-isolation",
            "-w",
            str(out),
            str(repo_root),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    (path,) = out.glob("gnosys_drake-*.whl")
    return path


def test_wheel_carries_models_scenarios_and_types(wheel, repo_root):
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "gnosys_drake/py.typed" in names
    assert {"gnosys_drake/models_sdf/package.xml", "gnosys_drake/models_sdf/katana.sdf"} <= names
    examples = {p.name for p in (repo_root / "scenarios").glob("*.yaml")}
    assert {f"gnosys_drake/scenarios/{n}" for n in examples} <= names


def test_installed_layout_finds_examples_by_name(wheel, tmp_path):
    """The wheel unpacked alone on the path (no source checkout beside it) finds its examples
    and models in the installed data packages."""
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    code = (
        "import gnosys_drake, gnosys_drake.models as m, gnosys_drake.world.examples as e\n"
        "from gnosys_drake.world.scenario import load_scenario\n"
        "print(gnosys_drake.__file__); print(m.models_dir()); print(e.find_scenario('push_move_reach'))\n"
        "print(load_scenario(e.find_scenario('push_move_reach')).name)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(site)}
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=tmp_path, env=env
    )
    assert result.returncode == 0, result.stderr
    package, models, scenario, name = result.stdout.split()
    assert package.startswith(str(site)) and models.startswith(str(site)) and scenario.startswith(str(site))
    assert name == "push_move_reach"


def test_cli_takes_an_example_by_name(tmp_path):
    out = tmp_path / "show.html"
    ok = subprocess.run(
        [sys.executable, "-m", "gnosys_drake.cli", "show", "stacking", "--html", str(out), "--seconds", "0.1"],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert ok.returncode == 0, ok.stderr
    assert out.stat().st_size > 100_000
    bad = subprocess.run(
        [sys.executable, "-m", "gnosys_drake.cli", "show", "no_such_example"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    assert "no such scenario file, nor an example" in bad.stderr and "push_move_reach" in bad.stderr

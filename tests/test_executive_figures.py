"""The Push-Move-Reach diagram script and notebooks 05 and 06 run in their short mode."""

import os
import subprocess
import sys

import nbformat
from nbclient import NotebookClient


def test_push_move_reach_script_quick(tmp_path, repo_root, learnt_memory_folder):
    result = subprocess.run(
        [
            sys.executable,
            str(repo_root / "diagrams" / "push_move_reach.py"),
            "--quick",
            "--out",
            str(tmp_path),
            "--memory",
            str(learnt_memory_folder),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "push_move_reach.png").read_bytes()[:4] == b"\x89PNG"
    assert '"outcome": "success"' in (tmp_path / "push_move_reach.json").read_text()


def _run(repo_root, name, memory_folder):
    nb = nbformat.read(repo_root / "notebooks" / name, as_version=4)
    os.environ["GNOSYS_QUICK"] = "1"
    os.environ["GNOSYS_MEMORY"] = str(memory_folder)
    NotebookClient(
        nb, kernel_name="python3", timeout=300, resources={"metadata": {"path": str(repo_root / "notebooks")}}
    ).execute()
    return "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))


def test_notebook_05_runs_quick(repo_root, learnt_memory_folder):
    text = _run(repo_root, "05_push_move_reach.ipynb", learnt_memory_folder)
    assert "feasible" in text and "imagined only: success" in text


def test_notebook_06_runs_quick(repo_root, learnt_memory_folder):
    text = _run(repo_root, "06_tool_paradigms.ipynb", learnt_memory_folder)
    assert "traps at 0.35, 0.70" in text and "physical actions: 0" in text

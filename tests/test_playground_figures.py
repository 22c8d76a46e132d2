"""The playground's diagram script and notebook 01 run end to end in their short mode."""

import os
import subprocess
import sys

import nbformat
from nbclient import NotebookClient


def test_playground_diagram_script_quick(tmp_path, repo_root):
    result = subprocess.run(
        [sys.executable, str(repo_root / "diagrams" / "playground.py"), "--quick", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "playground.html").stat().st_size > 100_000
    dot = (tmp_path / "playground_diagram.dot").read_text()
    assert "physical_world" in dot and "mind" in dot


def test_notebook_01_runs_quick(repo_root):
    nb = nbformat.read(repo_root / "notebooks" / "01_playground.ipynb", as_version=4)
    os.environ["GNOSYS_QUICK"] = "1"
    NotebookClient(
        nb, kernel_name="python3", timeout=300, resources={"metadata": {"path": str(repo_root / "notebooks")}}
    ).execute()
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    assert "imagined base pose" in text and "green_ball" in text

"""The pushing and trap figure scripts (quick mode, on the learnt memory) and notebook 04."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parent.parent
PNG = b"\x89PNG\r\n\x1a\n"


def _run(script, out, memory):
    return subprocess.run(
        [sys.executable, str(ROOT / "diagrams" / script), "--quick", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "MPLBACKEND": "Agg", "GNOSYS_MEMORY": str(memory)},
    )


def test_pushing_diagram_quick(tmp_path, learnt_memory_folder):
    out = _run("pushing.py", tmp_path, learnt_memory_folder)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "pushing_sms.png").read_bytes()[:8] == PNG
    assert "mental push from" in out.stdout


def test_traps_diagram_quick(tmp_path, learnt_memory_folder):
    out = _run("traps.py", tmp_path, learnt_memory_folder)
    assert out.returncode == 0, out.stderr
    for name in ("traps_trials.png", "traps_fields.png"):
        assert (tmp_path / name).read_bytes()[:8] == PNG
    assert "trap_case_1 default" in out.stdout and "experiences" in out.stdout


def test_notebook_04_runs_quick(tmp_path, learnt_memory_folder, monkeypatch):
    nb = nbformat.read(ROOT / "notebooks" / "04_pushing_and_traps.ipynb", as_version=4)
    monkeypatch.setenv("GNOSYS_QUICK", "1")
    monkeypatch.setenv("GNOSYS_MEMORY", str(learnt_memory_folder))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    shutil.copytree(ROOT / "diagrams", tmp_path / "diagrams")
    NotebookClient(nb, kernel_name="python3", timeout=300, resources={"metadata": {"path": str(tmp_path)}}).execute()
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    assert "pushing SMS:" in text and "held-out grid" in text and "trap_case_1 default" in text

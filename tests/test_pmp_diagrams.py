"""The reaching diagram script (quick mode) and notebook 02 run end to end."""

import os
import subprocess
import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parent.parent


def test_reach_diagram_script_quick(tmp_path):
    out = subprocess.run(
        [sys.executable, str(ROOT / "diagrams" / "reach.py"), "--quick", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert out.returncode == 0, out.stderr
    png = tmp_path / "pmp_reaching.png"
    assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_notebook_02_runs_quick():
    nb = nbformat.read(ROOT / "notebooks" / "02_pmp_reaching.ipynb", as_version=4)
    os.environ["GNOSYS_QUICK"] = "1"
    os.environ.setdefault("MPLBACKEND", "Agg")
    NotebookClient(
        nb, kernel_name="python3", timeout=120, resources={"metadata": {"path": str(ROOT / "notebooks")}}
    ).execute()
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    assert "final error" in text and "status" in text

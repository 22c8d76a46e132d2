"""The spatial-map figure script (quick mode) and notebook 03 run end to end."""

import os
import subprocess
import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parent.parent


def test_spatial_map_diagram_script_quick(tmp_path):
    out = subprocess.run(
        [sys.executable, str(ROOT / "diagrams" / "spatial_map.py"), "--quick", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert out.returncode == 0, out.stderr
    for name in ("spatial_map_topology.png", "spatial_map_value_fields.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "reached" in out.stdout


def test_notebook_03_runs_quick(tmp_path):
    nb = nbformat.read(ROOT / "notebooks" / "03_spatial_map.ipynb", as_version=4)
    os.environ["GNOSYS_QUICK"] = "1"
    os.environ.setdefault("MPLBACKEND", "Agg")
    # Run from a scratch folder (the notebook writes its PNGs there) with the repo findable.
    import shutil

    shutil.copytree(ROOT / "scenarios", tmp_path / "scenarios")
    shutil.copytree(ROOT / "diagrams", tmp_path / "diagrams")
    NotebookClient(nb, kernel_name="python3", timeout=120, resources={"metadata": {"path": str(tmp_path)}}).execute()
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    assert "neurons after" in text and "inside the table" in text and "contradictions 1" in text

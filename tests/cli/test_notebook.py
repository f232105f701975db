"""examples/wriggle_steering.ipynb: stored without outputs, and executed here from a copy of
examples/ (nbclient, the venv's own kernel): every cell runs, the headline's left turn is printed
with its sign, the own controller's metrics are printed, and both figures come back inline."""
import json
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOK = ROOT / "examples" / "wriggle_steering.ipynb"


def test_the_notebook_is_stored_without_outputs():
    nb = json.loads(NOTEBOOK.read_text())
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert code and all(not c["outputs"] and c["execution_count"] is None for c in code)


@pytest.mark.slow
def test_the_notebook_runs_and_plots_inline(tmp_path):
    import nbformat
    from nbclient import NotebookClient

    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    nb = nbformat.read(tmp_path / "examples" / NOTEBOOK.name, as_version=4)
    NotebookClient(nb, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path / "examples")}}).execute()
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    assert "mean yaw rate +" in text  # a left turn: yaw grows
    assert "settling_rigid_body.roll = " in text and "overshoot_rigid_body.roll = " in text
    images = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if "image/png" in o.get("data", {})]
    assert len(images) == 2

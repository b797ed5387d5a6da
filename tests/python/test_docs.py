"""The worked example of docs/PYTHON.md and the notebook docs/python-tour.ipynb run as written."""
import json
import os
import re
import subprocess
import sys

import pytest

import avalanche as av
from conftest import SOURCE_DIR

EXAMPLE = os.path.join(SOURCE_DIR, "python", "examples", "worked_example.py")
NOTEBOOK = os.path.join(SOURCE_DIR, "docs", "python-tour.ipynb")
SANITIZED = pytest.mark.skipif(
    os.environ.get("AVALANCHE_SANITIZED") == "1",
    reason="sanitizer build: the engine calls are covered by the other tests, and matplotlib "
    "and a Jupyter kernel under a preloaded ASan add minutes")


def test_the_page_shows_the_example_file():
    with open(os.path.join(SOURCE_DIR, "docs", "PYTHON.md")) as f:
        page = f.read()
    block = re.search(r"<!-- example code: begin.*?-->\n```python\n(.*?)```", page, re.S).group(1)
    with open(EXAMPLE) as f:
        assert block == f.read()


@SANITIZED
def test_worked_example_writes_only_to_its_directory(tmp_path):
    env = {**os.environ, "PYTHONPATH": os.path.dirname(os.path.abspath(av.__file__))}
    done = subprocess.run([sys.executable, EXAMPLE], cwd=tmp_path, env=env,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    out = done.stdout
    assert re.search(r"^\d+ avalanches", out, re.M)
    assert re.search(r"^tau = 1\.\d+", out, re.M)
    assert sorted(os.listdir(tmp_path)) == ["example.h5", "network.png", "pdf.png"]
    for png in ("pdf.png", "network.png"):
        assert (tmp_path / png).stat().st_size > 10_000


@SANITIZED
def test_the_tour_notebook_runs(tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    with open(NOTEBOOK) as f:
        nb = nbformat.read(f, as_version=4)
    # A committed notebook carries no outputs (they would be one machine's numbers).
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code")
    # The kernel is this interpreter (the system's "python3" kernel is whatever python3 is
    # first on PATH) with the module under test on its path; it runs in tmp_path.
    spec = tmp_path / "jupyter" / "kernels" / "avalanche-test"
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "avalanche test", "language": "python"}))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path / "jupyter"))
    monkeypatch.setenv("PYTHONPATH", os.path.dirname(os.path.abspath(av.__file__)))
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    nbclient.NotebookClient(nb, timeout=240, kernel_name="avalanche-test",
                            resources={"metadata": {"path": str(run_dir)}}).execute()
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code"
                   for o in c.outputs)
    assert "callbacks; last" in text and "avalanches;" in text
    assert "Observables(at_step=0, sigma=" in text and "contacts=2)" in text
    assert sorted(os.listdir(run_dir)) == ["three.h5", "tour.h5"]

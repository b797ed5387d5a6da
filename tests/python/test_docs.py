"""The worked example of docs/PYTHON.md runs as written."""
import os
import re
import subprocess
import sys

import pytest

import avalanche as av
from conftest import SOURCE_DIR


def worked_example():
    with open(os.path.join(SOURCE_DIR, "docs", "PYTHON.md")) as f:
        text = f.read()
    section = text[text.index("## Worked example"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


@pytest.mark.skipif(os.environ.get("AVALANCHE_SANITIZED") == "1",
                    reason="sanitizer build: the example's engine calls are covered by the other "
                    "tests, and matplotlib under a preloaded ASan adds half a minute")
def test_worked_example_runs(tmp_path):
    env = {**os.environ, "PYTHONPATH": os.path.dirname(av.__file__)}
    done = subprocess.run([sys.executable, "-c", worked_example()], cwd=tmp_path, env=env,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    out = done.stdout
    assert re.search(r"^\d+ avalanches", out, re.M)
    assert re.search(r"^tau = 1\.\d+", out, re.M)
    for png in ("pdf.png", "network.png"):
        assert (tmp_path / png).stat().st_size > 10_000

#!/usr/bin/env python3
"""Runs the worked example of docs/PYTHON.md and writes what it made back into the page.

The example runs in a temporary directory with the module of BUILD (default build/release);
its figures go to docs/figures/python/ and its printed output, with the command, the commit and
the wall time, replaces the block between the `example output` markers of docs/PYTHON.md.
Usage: /usr/bin/python3 scripts/python-example.py [BUILD_DIR]
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAGE = os.path.join(ROOT, "docs", "PYTHON.md")
FIGURES = os.path.join(ROOT, "docs", "figures", "python")
BEGIN, END = "<!-- example output: begin (scripts/python-example.py) -->", "<!-- example output: end -->"


def main():
    build = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "release"))
    with open(PAGE) as f:
        page = f.read()
    section = page[page.index("## Worked example"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True, check=True).stdout.strip()
    dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True, check=True).stdout.strip()
    env = {**os.environ, "PYTHONPATH": os.path.join(build, "python")}
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.time()
        done = subprocess.run([sys.executable, "-c", code], cwd=tmp, env=env,
                              capture_output=True, text=True)
        wall = time.time() - t0
        if done.returncode:
            sys.exit(done.stderr)
        os.makedirs(FIGURES, exist_ok=True)
        for png in ("pdf.png", "network.png"):
            shutil.copy(os.path.join(tmp, png), os.path.join(FIGURES, png))
    load = os.getloadavg()[0]
    report = "\n".join([
        BEGIN,
        f"Its output (`/usr/bin/python3 scripts/python-example.py`, commit {commit}"
        f"{' with local changes' if dirty else ''}, {wall:.1f} s wall time in all, load average "
        f"{load:.1f} on the 2 cores while it ran):",
        "",
        "```",
        done.stdout.rstrip(),
        "```",
        "",
        "![P(S) of the example](figures/python/pdf.png)",
        "![force network of the example](figures/python/network.png)",
        END,
    ])
    if BEGIN in page:
        page = page[:page.index(BEGIN)] + report + page[page.index(END) + len(END):]
    else:
        page = page.rstrip() + "\n\n" + report + "\n"
    with open(PAGE, "w") as f:
        f.write(page)
    print(f"python-example: {wall:.1f} s; figures in {FIGURES}, output in {PAGE}")


if __name__ == "__main__":
    main()

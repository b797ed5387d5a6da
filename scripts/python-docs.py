#!/usr/bin/env python3
"""Regenerates the worked-example section of docs/PYTHON.md from python/examples/worked_example.py.

The page shows the example's code (between the `example code` markers) and what it printed and
drew (between the `example output` markers): this copies the code in, runs the example in a
temporary directory with the module of BUILD (default build/release), copies its figures to
docs/figures/python/ and writes its output, with the command, the commit (when the source is
a git checkout) and the wall time, into the page. The example itself is a user script that
writes only to its current directory; this is the page's generator.
Usage: /usr/bin/python3 scripts/python-docs.py [BUILD_DIR]
"""
import os
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAGE = os.path.join(ROOT, "docs", "PYTHON.md")
EXAMPLE = os.path.join(ROOT, "python", "examples", "worked_example.py")
FIGURES = os.path.join(ROOT, "docs", "figures", "python")
CODE = ("<!-- example code: begin (python/examples/worked_example.py) -->",
        "<!-- example code: end -->")
OUTPUT = ("<!-- example output: begin (scripts/python-docs.py) -->", "<!-- example output: end -->")


def replace(page, markers, body):
    begin, end = markers
    block = begin + "\n" + body + "\n" + end
    if begin not in page:
        sys.exit(f"python-docs: {PAGE} has no '{begin}' marker")
    return page[:page.index(begin)] + block + page[page.index(end) + len(end):]


def revision():
    """The commit of the source tree, or None outside a git checkout."""
    try:
        commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain",
                                "--untracked-files=no"], capture_output=True, text=True,
                               check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    return commit + (" with local changes" if dirty else "")


def main():
    build = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "release"))
    with open(PAGE) as f:
        page = f.read()
    with open(EXAMPLE) as f:
        code = f.read()
    env = {**os.environ, "PYTHONPATH": os.path.join(build, "python")}
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.time()
        done = subprocess.run([sys.executable, EXAMPLE], cwd=tmp, env=env, capture_output=True,
                              text=True)
        wall = time.time() - t0
        if done.returncode:
            sys.exit(done.stderr)
        os.makedirs(FIGURES, exist_ok=True)
        for png in ("pdf.png", "network.png"):
            shutil.copy(os.path.join(tmp, png), os.path.join(FIGURES, png))
    load = os.getloadavg()[0]
    commit = revision()
    page = replace(page, CODE, "```python\n" + code.rstrip() + "\n```")
    page = replace(page, OUTPUT, "\n".join([
        f"Its output (`/usr/bin/python3 scripts/python-docs.py`"
        f"{', commit ' + commit if commit else ''}, {wall:.1f} s wall time in all, load average "
        f"{load:.1f} on the machine while it ran):",
        "",
        "```",
        done.stdout.rstrip(),
        "```",
        "",
        "![P(S) of the example](figures/python/pdf.png)",
        "![force network of the example](figures/python/network.png)",
    ]))
    with open(PAGE, "w") as f:
        f.write(page)
    print(f"python-docs: {wall:.1f} s; figures in {FIGURES}, code and output in {PAGE}")


if __name__ == "__main__":
    main()

"""What the campaign scripts share (campaigns/report.py, campaigns/conventions/report.py, the
Snakefiles): the repository's paths, the binary and how a record names it, number formatting,
verdicts, and the rule that committed outputs hold no absolute machine path.
"""
import gzip
import json
import math
import os
import re
import shutil
import subprocess

REPO = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
BUILT = os.path.join("build", "release", "app", "avalanche")  # the release preset's binary

# campaigns/paper-full's layout: its waves in the order they run ("literal" is mu = 0.1 by the
# paper's literal protocol), and where each wave's collected results go (plan.py writes the
# commands and the status from it, report.py says how far the campaign is).
FULL_WAVES = ("mu0.1", "weak", "mu0", "sizes", "long", "literal")
FULL_RESULTS = os.path.join("campaigns", "paper-full", "results")


def full_wave_results(wave):
    """A paper-full wave's collected results (absolute): results/waves/<wave>, the literal one
    results/literal."""
    return os.path.join(REPO, FULL_RESULTS, "literal" if wave == "literal" else
                        os.path.join("waves", wave))


def repo_path(p):
    """An absolute path of p, taken relative to the repository root unless it is absolute."""
    return p if os.path.isabs(p) else os.path.join(REPO, p)


def repo_rel(p):
    """p relative to the repository root (as the pages and commands name files)."""
    return os.path.relpath(os.path.abspath(p), REPO)


def commit_of(tree=REPO):
    """Short commit of the tree's HEAD, with -dirty when a tracked file differs from it."""
    head = subprocess.run(["git", "-C", tree, "rev-parse", "--short", "HEAD"],
                          capture_output=True, text=True).stdout.strip() or "unknown"
    clean = subprocess.run(["git", "-C", tree, "diff", "--quiet", "HEAD"]).returncode == 0
    return head if clean else head + "-dirty"


def default_binary():
    """build/release/app/avalanche when it is built, else `avalanche` on PATH."""
    built = os.path.join(REPO, BUILT)
    return built if os.path.exists(built) else (shutil.which("avalanche") or built)


def build_flags(binary):
    """The build flags of a binary from the CMakeCache.txt of its build tree (a binary at
    build/<preset>/app/avalanche), e.g. "CMAKE_BUILD_TYPE=Release, CMAKE_CXX_FLAGS_RELEASE=-O3
    -DNDEBUG"; None when the binary is not in a build tree (a copy)."""
    cache = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(binary))),
                         "CMakeCache.txt")
    if not os.path.exists(cache):
        return None
    values = {}
    for line in open(cache):
        m = re.match(r"^(CMAKE_BUILD_TYPE|CMAKE_CXX_FLAGS(_\w+)?|AVALANCHE_\w+):\w+=(.*)$",
                     line.strip())
        if m:
            values[m.group(1)] = m.group(3)
    kind = values.get("CMAKE_BUILD_TYPE", "")
    keep = ["CMAKE_BUILD_TYPE", "CMAKE_CXX_FLAGS", f"CMAKE_CXX_FLAGS_{kind.upper()}"]
    keep += sorted(k for k in values if k.startswith("AVALANCHE_"))
    return ", ".join(f"{k}={values[k]}" for k in keep if values.get(k))


def binary_record(binary, commit, flags=None):
    """How a committed record names the binary: by the commit it was built from and its build
    flags, never by where it lay on the machine that ran it."""
    flags = flags or (build_flags(binary) if binary else None)
    return {"commit": commit or "unknown", "build": flags or "not recorded"}


def binary_text(record):
    """'commit e6ea90e, CMAKE_BUILD_TYPE=Release, ...' of a binary_record."""
    if isinstance(record, str):  # a record from before binary_record: whatever it says
        return record
    return f"commit {record.get('commit', 'unknown')}, build flags: {record.get('build')}"


# Absolute paths as they appear in text: a slash after a start, quote, '=' or space, then a
# first component that is a word. URLs (://) and repository-relative paths do not match.
ABSOLUTE = re.compile(r"(?:(?<=^)|(?<=[\s'\"=(`]))/(?:[A-Za-z0-9_.-]+/)+[A-Za-z0-9_.-]*")


def absolute_paths(text):
    """The absolute machine paths a text names (see ABSOLUTE)."""
    return ABSOLUTE.findall(text)


def portable(text, names):
    """text with each absolute path of `names` ({absolute path: its portable name}) replaced,
    longest first, and every other path under the repository made relative to its root."""
    for path in sorted(names, key=len, reverse=True):
        if path:
            text = text.replace(os.path.abspath(path), names[path])
    return text.replace(REPO + os.sep, "")


def set_text(v):
    """A --set value as the scene parser reads it (YAML's true/false in lower case)."""
    return str(v).lower() if isinstance(v, bool) else str(v)


def load_json(path):
    """A JSON file, gzip-compressed when its name ends in .gz."""
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        return json.load(f)


def fmt(x, digits=3):
    """A number as the pages print it: integers whole, floats to `digits` significant digits,
    n/a for a missing or non-finite value."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    if isinstance(x, bool):
        return str(x).lower()
    if isinstance(x, int):
        return str(x)
    return f"{x:.{digits}g}"


def mark(ok):
    """yes / no / n/a of a test that passed, failed or could not be made."""
    return "yes" if ok else ("no" if ok is False else "n/a")


def inside(value, ci):
    """True when value lies in the interval ci = [lo, hi], None without an interval."""
    if not ci or value is None:
        return None
    return ci[0] <= value <= ci[1]


def verdict(paper, ci):
    """agrees / differs: whether the paper's value lies in our 95% interval; n/a without one."""
    ok = inside(paper, ci)
    return "n/a" if ok is None else ("agrees" if ok else "differs")


def decade(x):
    """1e-4 for 0.0001: powers of ten as the paper writes them, anything else as fmt."""
    if x and x > 0 and abs(math.log10(x) - round(math.log10(x))) < 1e-9:
        k = round(math.log10(x))
        return "1" if k == 0 else f"1e{k}"
    return fmt(x)

#!/usr/bin/env bash
# The shared checker of the generated pages (reproduction_page.sh, fidelity_page.sh):
#   page_check.sh REPO PAGE SCRATCH -- GENERATOR [ARGS...]
# runs GENERATOR from REPO (its stdout is the page), fails on any difference from the committed
# PAGE (with the diff), then fails if the page, or any committed campaign result
# (campaigns/*/results) or the campaign scripts, name an absolute machine path
# (campaigns/common.py: absolute_paths). Exit 77 (ctest: skipped) without a working
# /usr/bin/python3.
set -euo pipefail
repo=$1 page=$2 scratch=$3
shift 3
[ "$1" = "--" ] && shift
python=/usr/bin/python3
[ -x "$python" ] || { echo "$python not found: skipped"; exit 77; }
"$python" -c "import json" 2>/dev/null || { echo "$python does not run: skipped"; exit 77; }
cd "$repo"
"$@" >"$scratch/page.md"
if ! diff -u "$page" "$scratch/page.md"; then
  echo "$page differs from what \`$*\` makes of the committed results; regenerate it:" \
       "$* > $page" >&2
  exit 1
fi
"$python" - "$page" <<'PY'
import glob, gzip, os, sys
sys.path.insert(0, "campaigns")
import common
files = [sys.argv[1], "docs/REPRODUCTION.md", "docs/FIDELITY.md"]
files += sorted(glob.glob("campaigns/*.py")) + sorted(glob.glob("campaigns/*/*.py"))
files += sorted(f for f in glob.glob("campaigns/*/results/**", recursive=True)
                if os.path.isfile(f) and not f.endswith(".png"))


def h5_text(path):
    """The strings an HDF5 file holds (attributes and string datasets), where a path would be."""
    import h5py
    out = []

    def add(v):
        if isinstance(v, bytes):
            out.append(v.decode("utf-8", "replace"))
        elif isinstance(v, str):
            out.append(v)
        elif hasattr(v, "dtype") and v.dtype.kind in "SUO":
            out.extend(str(x) for x in v.ravel())

    def visit(_, o):
        for v in o.attrs.values():
            add(v)
        if isinstance(o, h5py.Dataset) and o.dtype.kind in "SUO":
            add(o[()])

    with h5py.File(path, "r") as h:
        visit("/", h)
        h.visititems(visit)
    return "\n".join(out)


bad = []
for f in sorted(set(files)):
    if f.endswith(".h5"):  # figures.h5 of a collected wave (campaigns/collect.py)
        text = h5_text(f)
    else:
        opener = gzip.open if f.endswith(".gz") else open
        with opener(f, "rt") as h:
            text = h.read()
    for p in sorted(set(common.absolute_paths(text))):
        bad.append(f"{f}: {p}")
if bad:
    sys.exit("absolute machine paths in committed outputs:\n  " + "\n  ".join(bad))
print(f"page_check: {len(set(files))} files hold no absolute machine path")
PY

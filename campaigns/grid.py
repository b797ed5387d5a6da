"""The points of a campaign config (campaigns/Snakefile, campaigns/cost.py).

A config names its points with `grid: {mu: [...], n: [...], seeds: [...]}` (every combination),
or `grids: [{mu, n, seeds}, ...]` (the union of several such products, e.g. a friction scan at
one size beside a frictionless size scan). Friction coefficients are kept as wildcard-safe text
("0.0001" rather than YAML's 1e-4).

A grid may carry its own `set: {section.key: value}`, applied to its points after the config's
`set` and `set_by_n` (e.g. a longer strain_end for one friction coefficient); a point that two
grids name must get the same overrides from both.
"""


def mu_text(mu):
    return f"{float(mu):g}"


def points(config):
    """Sorted (mu text, N, seed) of every run, each once."""
    grids = config.get("grids") or [config["grid"]]
    out = set()
    for g in grids:
        for mu in g["mu"]:
            for n in g["n"]:
                for seed in g["seeds"]:
                    out.add((mu_text(mu), int(n), int(seed)))
    return sorted(out, key=lambda p: (float(p[0]), p[1], p[2]))


def groups(config):
    """(mu text, N) -> its seeds, in point order."""
    out = {}
    for mu, n, seed in points(config):
        out.setdefault((mu, n), []).append(seed)
    return out


def point_sets(config, mu, n, seed):
    """The --set overrides of one point: the config's `set`, its `set_by_n` for N, then the
    `set` of the grid(s) that hold the point (which must agree)."""
    sets = dict(config.get("set", {}) or {})
    by_n = {int(k): v for k, v in (config.get("set_by_n", {}) or {}).items()}
    sets.update(by_n.get(int(n), {}) or {})
    own = None
    for g in config.get("grids") or [config["grid"]]:
        if (mu_text(mu) in {mu_text(m) for m in g["mu"]} and int(n) in {int(x) for x in g["n"]}
                and int(seed) in {int(s) for s in g["seeds"]}):
            these = g.get("set", {}) or {}
            if own is not None and own != these:
                raise ValueError(f"point mu = {mu_text(mu)}, N = {n}, seed {seed}: two grids "
                                 f"set it differently ({own} and {these})")
            own = these
    sets.update(own or {})
    return sets


def threads(config, n):
    """Worker threads of one run of size N: the config's `threads_by_n`, else 1."""
    return int({int(k): v for k, v in (config.get("threads_by_n", {}) or {}).items()}.get(
        int(n), 1))

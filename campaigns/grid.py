"""The points of a campaign config (campaigns/Snakefile, campaigns/cost.py).

A config names its points with `grid: {mu: [...], n: [...], seeds: [...]}` (every combination),
or `grids: [{mu, n, seeds}, ...]` (the union of several such products, e.g. a friction scan at
one size beside a frictionless size scan). Friction coefficients are kept as wildcard-safe text
("0.0001" rather than YAML's 1e-4).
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

#!/usr/bin/env python3
"""The percolation time against N on a sweep store (VALIDATION.md, "The percolation time").

    python3 scripts/percolation.py finite-size.sqlite [campaign]

Reads the store read-only (Python's standard library only) and prints, per film and N, over the
campaign's finished jobs (default campaign: finite-size):
  - how many jobs there are and how many spanned by their end;
  - t_c / t0 (the first sample with a spanning cluster, the `t_c` fit): mean, its standard
    error, the standard deviation between seeds, median, least and greatest;
  - the first sample time at which the largest cluster holds a quarter and a half of the
    particles (`largest_fraction`), mean and standard deviation, and the largest fraction at t_c.

t0 here is t0_theory, as in the `exponents` view. A job that never spanned counts in `jobs` and
not in the t_c statistics: its t_c lies beyond its end, so the means are a lower bound whenever
`spanned` < `jobs`.
"""

import math
import sqlite3
import statistics
import sys


def stats(v):
    """(mean, standard error, standard deviation) of v; None entries when too short."""
    if not v:
        return None, None, None
    m = sum(v) / len(v)
    if len(v) < 2:
        return m, None, None
    sd = statistics.stdev(v)
    return m, sd / math.sqrt(len(v)), sd


def fmt(x, digits=2):
    return "-" if x is None else f"{x:.{digits}f}"


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    db = sqlite3.connect(f"file:{sys.argv[1]}?mode=ro", uri=True)
    campaign = sys.argv[2] if len(sys.argv) > 2 else "finite-size"
    jobs = db.execute(
        """SELECT e.job_id, e.film, e.n, e.t0_theory, e.t_c FROM exponents e
           JOIN jobs j ON j.job_id = e.job_id
           WHERE e.campaign = ?1 AND j.state = 'done' ORDER BY e.film, e.n, e.seed""",
        (campaign,),
    ).fetchall()
    if not jobs:
        sys.exit(f"{sys.argv[1]}: campaign {campaign!r} has no finished job")
    groups = {}
    for job, film, n, t0, t_c in jobs:
        rows = db.execute(
            "SELECT t, largest_fraction, spanning FROM samples WHERE job_id = ?1 AND idx >= 0 ORDER BY t",
            (job,),
        ).fetchall()
        first = lambda f: next((t / t0 for t, x, _ in rows if x >= f), None)
        at_tc = next((x for t, x, s in rows if s), None)
        g = groups.setdefault((film, n), {"jobs": 0, "tc": [], "t25": [], "t50": [], "at": []})
        g["jobs"] += 1
        if t_c is not None:
            g["tc"].append(t_c / t0)
            g["at"].append(at_tc)
        for key, f in (("t25", 0.25), ("t50", 0.5)):
            if first(f) is not None:
                g[key].append(first(f))
    print(
        "| film | N | jobs | spanned | t_c/t0 mean | se | sd | median | min | max "
        "| t(25 %)/t0 | sd | t(50 %)/t0 | sd | largest fraction at t_c |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (film, n), g in sorted(groups.items()):
        m, se, sd = stats(g["tc"])
        q = stats(g["t25"])
        h = stats(g["t50"])
        a = stats(g["at"])
        tc = g["tc"]
        print(
            f"| {film} | {n} | {g['jobs']} | {len(tc)} | {fmt(m)} | {fmt(se)} | {fmt(sd)} "
            f"| {fmt(statistics.median(tc) if tc else None)} | {fmt(min(tc) if tc else None)} "
            f"| {fmt(max(tc) if tc else None)} | {fmt(q[0])} | {fmt(q[2])} | {fmt(h[0])} "
            f"| {fmt(h[2])} | {fmt(a[0])} |"
        )


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""The percolation time against N (VALIDATION.md, "The percolation time against N").

    python3 scripts/percolation.py finite-size.sqlite [campaign]
    python3 scripts/percolation.py validation/finite-size     # a `sweep export --csv` of it

Reads a store (read-only) or the CSV export of a campaign (`jobs.csv` and `samples.csv`, as
`sweep export --campaign finite-size --csv --tables jobs,samples --out DIR` writes them), with
Python's standard library only, and prints, per film and N, over the campaign's finished jobs
(default: the campaigns finite-size and finite-size-6t0; names separated by commas):
  - how many jobs there are and how many spanned by their end;
  - t_c / t0 (the first sample with a spanning cluster, the `t_c` fit): mean, its standard
    error, the standard deviation between seeds, median, least and greatest;
  - the first sample time at which the largest cluster holds a quarter and a half of the
    particles (`largest_fraction`), mean and standard deviation, and the largest fraction at t_c;
  - then, where the jobs have it (schema 8 on), a second table of t_c_long / t0, the first
    sample with a box-long cluster: the same statistics, the largest fraction there, and how
    long before t_c it comes in the jobs that have both.
Under each table, per film, t_c / t0 (of the jobs that spanned) and t_c_long / t0 extrapolated
to N -> infinity as the report's trends against N do it (y = a + b N^(-1/3) over the sizes with
two seeds or more, weighted by their standard errors): a +- its error, chi^2 / dof, sizes used.

t0 here is t0_theory, as in the `exponents` view. A job that never spanned counts in `jobs` and
not in the t_c statistics: its t_c lies beyond its end, so the means are a lower bound whenever
`spanned` < `jobs`.
"""

import csv
import json
import math
import os
import sqlite3
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "lib"))
from validation import FINITE_SIZE, done_jobs, limit_text  # noqa: E402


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


def from_store(path, campaign):
    """[(film, n, t0_theory, t_c or None, t_c_long or None, [(t, largest_fraction,
    spanning)])] of a store (t_c_long None before schema 8)."""
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    columns = [r[1] for r in db.execute("PRAGMA table_info(exponents)")]
    long = "e.t_c_long" if "t_c_long" in columns else "NULL"
    out = []
    for job, film, n, t0, t_c, t_c_long in db.execute(
        f"""SELECT e.job_id, e.film, e.n, e.t0_theory, e.t_c, {long} FROM exponents e
           JOIN jobs j ON j.job_id = e.job_id
           WHERE e.campaign IN (SELECT value FROM json_each(?1)) AND j.state = 'done'
           GROUP BY e.job_id ORDER BY e.film, e.n, e.seed""",
        (json.dumps(campaign.split(",")),),
    ):
        rows = db.execute(
            "SELECT t, largest_fraction, spanning FROM samples WHERE job_id = ?1 AND idx >= 0 ORDER BY t",
            (job,),
        ).fetchall()
        out.append((film, n, t0, t_c, t_c_long, rows))
    return out


def from_export(folder, campaign):
    """As from_store, of the CSV export in `folder` (the samples are the campaign's own)."""
    real = lambda x: float(x) if x != "" else None
    jobs = done_jobs(folder, campaign)
    rows = {}
    with open(os.path.join(folder, "samples.csv"), newline="") as f:
        for r in csv.DictReader(f):
            rows.setdefault(r["job_id"], []).append(
                (float(r["t"]), float(r["largest_fraction"]), r["spanning"] in ("1", "true"))
            )
    out = []
    for j in sorted(jobs, key=lambda j: (j["film"], int(j["n"]), int(j["seed"]))):
        samples = sorted(rows.get(j["job_id"], []))
        out.append(
            (
                j["film"],
                int(j["n"]),
                float(j["t0_theory"]),
                real(j["t_c"]),
                real(j.get("t_c_long", "")),
                samples,
            )
        )
    return out


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    campaign = sys.argv[2] if len(sys.argv) > 2 else FINITE_SIZE
    read = from_export if os.path.isdir(sys.argv[1]) else from_store
    jobs = read(sys.argv[1], campaign)
    if not jobs:
        sys.exit(f"{sys.argv[1]}: campaign {campaign!r} has no finished job")
    groups = {}
    for film, n, t0, t_c, _, rows in jobs:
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
    limits(groups, "tc", "t_c / t0")
    if any(j[4] is not None for j in jobs):
        box_long_table(jobs)


def limits(groups, key, name):
    """One line per film: the groups' `key` values extrapolated to N -> infinity."""
    print()
    for film in sorted({f for f, _ in groups}):
        sizes = sorted((n, g[key]) for (f, n), g in groups.items() if f == film)
        print(f"{film}: {name} as N -> infinity: {limit_text(sizes)}")


def box_long_table(jobs):
    """t_c_long / t0 per film and N: the jobs that have one, its statistics, the largest
    fraction at that sample, and t_c - t_c_long over the jobs with both."""
    groups = {}
    for film, n, t0, t_c, t_long, rows in jobs:
        g = groups.setdefault((film, n), {"jobs": 0, "long": [], "at": [], "lead": []})
        g["jobs"] += 1
        if t_long is None:
            continue
        g["long"].append(t_long / t0)
        g["at"].append(min(rows, key=lambda r: abs(r[0] - t_long))[1])
        if t_c is not None:
            g["lead"].append((t_c - t_long) / t0)
    print()
    print(
        "| film | N | jobs | box-long | t_c_long/t0 mean | se | sd | min | max "
        "| largest fraction at t_c_long | (t_c - t_c_long)/t0 mean | sd |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (film, n), g in sorted(groups.items()):
        m, se, sd = stats(g["long"])
        a = stats(g["at"])
        d = stats(g["lead"])
        v = g["long"]
        print(
            f"| {film} | {n} | {g['jobs']} | {len(v)} | {fmt(m)} | {fmt(se)} | {fmt(sd)} "
            f"| {fmt(min(v) if v else None)} | {fmt(max(v) if v else None)} | {fmt(a[0])} "
            f"| {fmt(d[0])} | {fmt(d[2])} |"
        )
    limits(groups, "long", "t_c_long / t0")


if __name__ == "__main__":
    main()

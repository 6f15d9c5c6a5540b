#!/usr/bin/env python3
"""The paper's numbers against N, from a campaign's CSV export (VALIDATION.md, "The paper's
statements, side by side").

    python3 scripts/against-n.py validation/finite-size [campaign]

Reads `jobs.csv` and `samples.csv` (as `sweep export --campaign C --csv --tables jobs,samples
--out DIR` writes them) with Python's standard library only, and prints one Markdown row per
film and N over the campaign's finished jobs (default: finite-size), each quantity the mean over
seeds with its standard error in brackets (none with one seed):
  - t0 / t0_theory (the `t0` fit over the closed form);
  - the growth of the mean cluster mass m_bar (weight-averaged, MODEL.md) from t0 to 2 t0,
    m_bar(2 t0) / m_bar(t0), each read at the sample nearest the time;
  - D_f by gyration, D_f by box counting below L_co and L_co itself, xi and t* / t0: the fits;
  - the largest cluster's fraction of the gas at 2.5 t0 (nearest sample).
"""

import csv
import math
import os
import statistics
import sys


def mean_se(v, digits=2):
    """The mean of v, with its standard error in brackets, `digits` after the point."""
    v = [x for x in v if x is not None]
    if not v:
        return "-"
    m = sum(v) / len(v)
    if len(v) < 2:
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} ({statistics.stdev(v) / math.sqrt(len(v)):.{digits}f})"


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    folder = sys.argv[1]
    campaign = sys.argv[2] if len(sys.argv) > 2 else "finite-size"
    real = lambda x: float(x) if x not in ("", None) else None
    with open(os.path.join(folder, "jobs.csv"), newline="") as f:
        jobs = [j for j in csv.DictReader(f) if j["campaign"] == campaign and j["state"] == "done"]
    if not jobs:
        sys.exit(f"{folder}: campaign {campaign!r} has no finished job")
    samples = {}
    with open(os.path.join(folder, "samples.csv"), newline="") as f:
        for r in csv.DictReader(f):
            samples.setdefault(r["job_id"], []).append(r)

    def nearest(job, x):
        rows = samples.get(job, [])
        return min(rows, key=lambda r: abs(float(r["t_over_t0"]) - x)) if rows else None

    groups = {}
    for j in jobs:
        groups.setdefault((j["film"], int(j["n"])), []).append(j)
    print(
        "| film | N | jobs | t0 / t0_theory | m_bar(2 t0) / m_bar(t0) | D_f gyration "
        "| D_f box | L_co | xi | t* / t0 | largest fraction at 2.5 t0 |"
    )
    print("|" + "---|" * 11)
    for (film, n), js in sorted(groups.items()):
        col = lambda name: [real(j[name]) for j in js]
        t0 = [real(j["t0"]) / float(j["t0_theory"]) if real(j["t0"]) else None for j in js]
        growth, late = [], []
        for j in js:
            a, b = nearest(j["job_id"], 1.0), nearest(j["job_id"], 2.0)
            if a and b:
                growth.append(float(b["mean_mass"]) / float(a["mean_mass"]))
            c = nearest(j["job_id"], 2.5)
            if c:
                late.append(float(c["largest_fraction"]))
        t_star = [
            real(j["t_star"]) / float(j["t0_theory"]) if real(j["t_star"]) else None for j in js
        ]
        cells = [
            film,
            str(n),
            str(len(js)),
            mean_se(t0, 4),
            mean_se(growth, 1),
            mean_se(col("d_f"), 3),
            mean_se(col("d_f_box"), 3),
            mean_se(col("l_co"), 0),
            mean_se(col("xi")),
            mean_se(t_star),
            mean_se(late),
        ]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()

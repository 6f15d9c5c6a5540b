#!/usr/bin/env python3
"""The paper's numbers against N, from a campaign's CSV export (VALIDATION.md, "The paper's
statements, side by side").

    python3 scripts/against-n.py validation/finite-size [campaign]

Reads `jobs.csv` and `samples.csv` (as `sweep export --campaign C --csv --tables jobs,samples
--out DIR` writes them) with Python's standard library only, and prints one Markdown row per
film and N over the campaigns' finished jobs (default: finite-size and finite-size-6t0; names
separated by commas), each quantity the mean over
seeds with its standard error in brackets (none with one seed):
  - t0 / t0_theory (the `t0` fit over the closed form);
  - the growth of the mean cluster mass m_bar (weight-averaged, MODEL.md) from t0 to 2 t0,
    m_bar(2 t0) / m_bar(t0), each read at the sample nearest the time;
  - D_f by gyration, D_f by box counting below L_co and L_co itself, xi and t* / t0: the fits
    (box counting is of the end state: where a size's jobs end elsewhere than the campaign's
    usual end, its two cells say at what t / t0, and those sizes are left out of the
    extrapolation of D_f box);
  - the largest cluster's fraction of the gas at 2.5 t0 (nearest sample);
  - where the folder has `d_f_by_sample.csv` (job_id, data: the job's `d_f_by_sample`
    distribution, as `sweep query --csv "select job_id, data from distributions where kind =
    'd_f_by_sample'"` prints it), the slope of D_f against log10 t over the growth window, per
    job by weighted least squares, then averaged over seeds: D_f's drift per decade of time.
Then, per film, each fitted quantity extrapolated to N -> infinity as the report's trends against
N do it (y = a + b N^(-1/3) over the sizes with two seeds or more, weighted by their standard
errors; MODEL.md, "Extrapolation in N"): a +- its error, chi^2 / dof and the sizes used.
"""

import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "lib"))
from validation import FINITE_SIZE, done_jobs, limit_text, mean_se  # noqa: E402


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    folder = sys.argv[1]
    campaign = sys.argv[2] if len(sys.argv) > 2 else FINITE_SIZE
    real = lambda x: float(x) if x not in ("", None) else None
    # A fitted time in units of t0_theory (None where the fit failed).
    over_t0 = lambda j, name: real(j[name]) / float(j["t0_theory"]) if real(j[name]) else None
    jobs = done_jobs(folder, campaign)
    if not jobs:
        sys.exit(f"{folder}: campaign {campaign!r} has no finished job")
    samples = {}
    with open(os.path.join(folder, "samples.csv"), newline="") as f:
        for r in csv.DictReader(f):
            samples.setdefault(r["job_id"], []).append(r)

    def nearest(job, x):
        rows = samples.get(job, [])
        return min(rows, key=lambda r: abs(float(r["t_over_t0"]) - x)) if rows else None

    drift = {}
    path = os.path.join(folder, "d_f_by_sample.csv")
    if os.path.exists(path):
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                drift[r["job_id"]] = json.loads(r["data"])

    def slope(job, t0):
        """D_f's slope against log10 t, weighted by 1 / stderr^2; None with under 3 samples."""
        pts = [(math.log10(t / t0), d, 1.0 / e**2) for t, d, e in drift.get(job, []) if e and e > 0]
        if len(pts) < 3:
            return None
        s, sx, sy = (sum(w for _, _, w in pts), sum(w * x for x, _, w in pts),
                     sum(w * y for _, y, w in pts))
        sxx, sxy = sum(w * x * x for x, _, w in pts), sum(w * x * y for x, y, w in pts)
        return (s * sxy - sx * sy) / (s * sxx - sx * sx)

    ends = [j["t_end_t0"] for j in jobs]
    usual = max(set(ends), key=ends.count)
    at_end = lambda js, text: text if all(j["t_end_t0"] == usual for j in js) else (
        f"{text} at {float(js[0]['t_end_t0']):g} t0")

    groups = {}
    for j in jobs:
        groups.setdefault((j["film"], int(j["n"])), []).append(j)
    print(
        "| film | N | jobs | t0 / t0_theory | m_bar(2 t0) / m_bar(t0) | D_f gyration "
        "| D_f box | L_co | xi | t* / t0 | largest fraction at 2.5 t0 | D_f drift per decade of t |"
    )
    print("|" + "---|" * 12)
    for (film, n), js in sorted(groups.items()):
        col = lambda name: [real(j[name]) for j in js]
        t0 = [over_t0(j, "t0") for j in js]
        growth, late = [], []
        for j in js:
            a, b = nearest(j["job_id"], 1.0), nearest(j["job_id"], 2.0)
            if a and b:
                growth.append(float(b["mean_mass"]) / float(a["mean_mass"]))
            c = nearest(j["job_id"], 2.5)
            if c:
                late.append(float(c["largest_fraction"]))
        t_star = [over_t0(j, "t_star") for j in js]
        cells = [
            film,
            str(n),
            str(len(js)),
            mean_se(t0, 4),
            mean_se(growth, 1),
            mean_se(col("d_f"), 3),
            at_end(js, mean_se(col("d_f_box"), 3)),
            at_end(js, mean_se(col("l_co"), 0)),
            mean_se(col("xi")),
            mean_se(t_star),
            mean_se(late),
            mean_se([slope(j["job_id"], float(j["t0_theory"])) for j in js]),
        ]
        print("| " + " | ".join(cells) + " |")
    print()
    quantities = [
        ("t0 / t0_theory", lambda j: over_t0(j, "t0"), 4),
        ("D_f gyration", lambda j: real(j["d_f"]), 3),
        ("D_f box", lambda j: real(j["d_f_box"]) if j["t_end_t0"] == usual else None, 3),
        ("xi", lambda j: real(j["xi"]), 2),
        ("t* / t0", lambda j: over_t0(j, "t_star"), 2),
    ]
    print("| film | " + " | ".join(f"{q} as N -> infinity" for q, _, _ in quantities) + " |")
    print("|" + "---|" * (len(quantities) + 1))
    for film in sorted({f for f, _ in groups}):
        sizes = sorted((n, js) for (f, n), js in groups.items() if f == film)
        cells = [limit_text([(n, [q(j) for j in js]) for n, js in sizes], d) for _, q, d in quantities]
        print(f"| {film} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()

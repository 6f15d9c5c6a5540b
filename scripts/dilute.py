#!/usr/bin/env python3
"""The dilute gas's late numbers against N, from a campaign's CSV export (VALIDATION.md, "The
paper's statements, side by side": phi = 0.48 %).

    python3 scripts/dilute.py validation/dilute [campaign]

Reads `jobs.csv` and `samples.csv` (as `scripts/validation-export.sh` writes them) with
Python's standard library only, and prints one Markdown row per film and N over the campaign's
finished jobs (default: dilute), each quantity the mean over seeds with its standard error in
brackets (none with one seed), each read at the sample nearest the time named:
  - the largest cluster's fraction of the gas at 12 t0 and at 52 t0 (the paper: 22 % and
    99 % at N = 262144);
  - T / dE at 52 t0 (the paper: about 0.06);
  - the first time (t / t0) the largest cluster holds half the gas, and t_c / t0.
"""

import csv
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "lib"))
from validation import done_jobs, mean_se  # noqa: E402


def nearest(rows, t_over_t0):
    """The sample nearest t_over_t0 (None when the job stops before half of it)."""
    if not rows or rows[-1]["t_over_t0"] < 0.5 * t_over_t0:
        return None
    return min(rows, key=lambda r: abs(r["t_over_t0"] - t_over_t0))


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    folder = sys.argv[1]
    campaign = sys.argv[2] if len(sys.argv) > 2 else "dilute"
    jobs = done_jobs(folder, campaign)
    if not jobs:
        sys.exit(f"{folder}/jobs.csv: no finished job of campaign {campaign!r}")
    ids = {j["job_id"] for j in jobs}
    samples = {}
    with open(os.path.join(folder, "samples.csv"), newline="") as f:
        for r in csv.DictReader(f):
            if r["job_id"] in ids:
                samples.setdefault(r["job_id"], []).append(
                    {
                        "t_over_t0": float(r["t_over_t0"]),
                        "temperature": float(r["temperature"]),
                        "largest_fraction": float(r["largest_fraction"]),
                    }
                )
    for rows in samples.values():
        rows.sort(key=lambda r: r["t_over_t0"])
    print(
        "| film | N | jobs | end, t / t0 | largest fraction at 12 t0 | at 52 t0 "
        "| T / dE at 52 t0 | largest at half the gas, t / t0 | t_c / t0 |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    points = sorted({(j["film"], int(j["n"])) for j in jobs})
    for film, n in points:
        js = [j for j in jobs if j["film"] == film and int(j["n"]) == n]
        rows = [samples.get(j["job_id"], []) for j in js]

        def at(t, key):
            out = []
            for r in rows:
                s = nearest(r, t)
                out.append(None if s is None else s[key])
            return out

        half = [
            next((s["t_over_t0"] for s in r if s["largest_fraction"] >= 0.5), None)
            for r in rows
        ]
        t_c = [
            float(j["t_c"]) / float(j["t0_theory"]) if j["t_c"] else None for j in js
        ]
        end = [r[-1]["t_over_t0"] if r else None for r in rows]
        print(
            f"| {film} | {n} | {len(js)} | {mean_se(end, 1)} "
            f"| {mean_se(at(12.0, 'largest_fraction'))} "
            f"| {mean_se(at(52.0, 'largest_fraction'))} "
            f"| {mean_se(at(52.0, 'temperature'), 4)} "
            f"| {mean_se(half)} | {mean_se(t_c)} |"
        )


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""When the largest cluster leaves the rest of the mass distribution (VALIDATION.md, "The
paper's statements, side by side").

    python3 scripts/emergence.py validation/finite-size [campaign]

Reads `jobs.csv` (a `sweep export --csv` of the campaign) and `largest_two.csv` (job_id, t, m1,
m2 at every sample: the largest cluster mass m1 and the next largest mass present m2, or m1
when two clusters share it, empty when the gas is one cluster), as `scripts/validation-export.sh`
writes them (`scripts/largest_two.sql` with the campaign's name for CAMPAIGN). Prints, per film, phi and N, over
the finished jobs: the first sample time from which on the largest cluster stays at least
`factor` times as heavy as any other (factors 2 and 4), in units of t0_theory, as the mean with
its standard error over seeds; a job where it never does counts in `never`.
"""

import csv
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "lib"))
from validation import FINITE_SIZE, done_jobs, mean_se  # noqa: E402


def emerged(rows, factor):
    """The first t from which on m1 >= factor * m2 at every later sample, or None."""
    at = None
    for t, m1, m2 in rows:
        if m1 >= factor * m2:
            at = t if at is None else at
        else:
            at = None
    return at


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    folder = sys.argv[1]
    campaign = sys.argv[2] if len(sys.argv) > 2 else FINITE_SIZE
    jobs = done_jobs(folder, campaign)
    rows = {}
    with open(os.path.join(folder, "largest_two.csv"), newline="") as f:
        for r in csv.DictReader(f):
            rows.setdefault(r["job_id"], []).append(
                # No m2: the gas is one cluster.
                (float(r["t"]), float(r["m1"]), float(r["m2"]) if r["m2"] else 0.0)
            )
    groups = {}
    for j in jobs:
        key = (j["film"], float(j["phi"]), int(j["n"]))
        groups.setdefault(key, []).append(j)
    print("| film | phi | N | jobs | stays 2x the next, t / t0 | never | stays 4x the next, t / t0 | never |")
    print("|" + "---|" * 8)
    for (film, phi, n), js in sorted(groups.items()):
        cells = [film, f"{100 * phi:.2f} %", str(n), str(len(js))]
        for factor in (2, 4):
            ts = [emerged(sorted(rows.get(j["job_id"], [])), factor) for j in js]
            got = [t / float(j["t0_theory"]) for t, j in zip(ts, js) if t is not None]
            cells += [mean_se(got), str(len(js) - len(got))]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()

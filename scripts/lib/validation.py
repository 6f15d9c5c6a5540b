"""What the validation scripts share (Python's standard library only)."""

import csv
import math
import os
import statistics


def mean_se(v, digits=2):
    """The mean of the numbers in v (None left out), with its standard error in brackets,
    `digits` after the point; "-" for none, the mean alone for one."""
    v = [x for x in v if x is not None]
    if not v:
        return "-"
    m = sum(v) / len(v)
    if len(v) < 2:
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} ({statistics.stdev(v) / math.sqrt(len(v)):.{digits}f})"


# The campaigns of the finite-size study: finite-size (to 8 t0) and finite-size-6t0 (N = 262144,
# to 6 t0), kept together in validation/finite-size/.
FINITE_SIZE = "finite-size,finite-size-6t0"


def done_jobs(folder, campaigns):
    """The rows of `folder`/jobs.csv (a `sweep export --csv`) of the finished jobs of the
    campaigns (names separated by commas), each job once (its first campaign's row)."""
    names = campaigns.split(",")
    with open(os.path.join(folder, "jobs.csv"), newline="") as f:
        rows = [j for j in csv.DictReader(f) if j["campaign"] in names and j["state"] == "done"]
    seen, out = set(), []
    for j in sorted(rows, key=lambda j: names.index(j["campaign"])):
        if j["job_id"] not in seen:
            seen.add(j["job_id"])
            out.append(j)
    return out


def size_limit(points):
    """The extrapolation to N -> infinity of means over seeds, as the report's trends against N
    make it (`analysis::fit::fit_size_limit`, MODEL.md): y = a + b N^(-1/3) by least squares
    weighted by 1 / se^2 over the sizes with two seeds or more and a positive standard error.
    points: [(N, [values over seeds])]. Returns (a, its standard error, chi^2 / dof, sizes) or
    None with fewer than three such sizes. The error is scaled by sqrt(chi^2 / dof) when that
    exceeds one."""
    rows = []
    for n, v in points:
        v = [x for x in v if x is not None]
        if len(v) < 2:
            continue
        se = statistics.stdev(v) / math.sqrt(len(v))
        if se > 0 and math.isfinite(se):
            rows.append((n ** (-1.0 / 3.0), sum(v) / len(v), 1.0 / se**2))
    if len(rows) < 3:
        return None
    s = sum(w for _, _, w in rows)
    sx, sy = sum(w * x for x, _, w in rows), sum(w * y for _, y, w in rows)
    sxx, sxy = sum(w * x * x for x, _, w in rows), sum(w * x * y for x, y, w in rows)
    det = s * sxx - sx * sx
    if not det > 0:
        return None
    a, b = (sxx * sy - sx * sxy) / det, (s * sxy - sx * sy) / det
    chi2 = sum(w * (y - a - b * x) ** 2 for x, y, w in rows) / (len(rows) - 2)
    return a, math.sqrt(sxx / det * max(chi2, 1.0)), chi2, len(rows)


def limit_text(points, digits=2):
    """size_limit as table text: "a +- se (chi^2/dof c, k sizes)", or why there is none."""
    r = size_limit(points)
    if r is None:
        return "- (fewer than three sizes with two seeds)"
    a, se, chi2, k = r
    return f"{a:.{digits}f} +- {se:.{digits}f} (chi^2/dof {chi2:.1f}, {k} sizes)"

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


def done_jobs(folder, campaign):
    """The rows of `folder`/jobs.csv (a `sweep export --csv`) of the campaign's finished jobs."""
    with open(os.path.join(folder, "jobs.csv"), newline="") as f:
        return [j for j in csv.DictReader(f) if j["campaign"] == campaign and j["state"] == "done"]

#!/usr/bin/env python3
"""The late-stage tests of VALIDATION.md ("The late stage to 50 t0") on a sweep store.

    python3 scripts/late-stage.py validation/late.sqlite [job_id ...]

Reads the store read-only (Python's standard library only) and prints, for each finished job
(or the jobs named), over the samples from t_c (the first spanning sample) to the end:
  - 1/T against ln t as a straight line, T = 1 / (a + b ln t): b, its standard error, rms in T;
  - a power law T ~ t^-alpha instead: alpha, its standard error, rms in T;
  - the Arrhenius slope s of the rupture rate, ln(rate / N) = c - s dE / T (the late law: 1);
  - the local slopes d(1/T)/d ln t between consecutive samples, beside the law's
    gamma t exp(-1/T) / T^2 with the stored gamma (from the job's `gamma` fit).
"""

import math
import sqlite3
import sys


def line(xs, ys):
    """Least squares y = a + b x: (a, b, standard error of b)."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    b = sxy / sxx
    a = my - b * mx
    res = sum((y - a - b * x) ** 2 for x, y in zip(xs, ys))
    se = math.sqrt(res / (n - 2) / sxx) if n > 2 else float("nan")
    return a, b, se


def rms_rel(pred, ts):
    return math.sqrt(sum((p / t - 1) ** 2 for p, t in zip(pred, ts)) / len(ts))


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    db = sqlite3.connect(f"file:{sys.argv[1]}?mode=ro", uri=True)
    jobs = sys.argv[2:] or [
        r[0] for r in db.execute("select job_id from jobs where state = 'done' order by n, job_id")
    ]
    for job in jobs:
        row = db.execute("select n, t0_theory from jobs where job_id = ?", (job,)).fetchone()
        if row is None:
            sys.exit(f"{sys.argv[1]}: no job {job}")
        n, t0 = row
        s = db.execute(
            "select t, temperature, ruptures, spanning from samples where job_id = ? order by idx",
            (job,),
        ).fetchall()
        first = next((i for i, r in enumerate(s) if r[3]), None)
        if first is None:
            print(f"job {job} (N = {n}): no spanning cluster, no late stage")
            continue
        late = s[first:]
        if len(late) < 4:
            print(f"job {job} (N = {n}): only {len(late)} samples after t_c")
            continue
        t = [r[0] for r in late]
        temp = [r[1] for r in late]
        print(
            f"job {job} (N = {n}): {len(late)} samples from t_c = {t[0] / t0:.2f} t0 to "
            f"{t[-1] / t0:.1f} t0, T from {temp[0]:.4f} to {temp[-1]:.4f}"
        )
        a, b, se = line([math.log(x) for x in t], [1 / y for y in temp])
        pred = [1 / (a + b * math.log(x)) for x in t]
        print(f"  1/T = a + b ln t:     b = {b:.3f} +- {se:.3f}, rms {100 * rms_rel(pred, temp):.2f} % in T")
        c, m, se = line([math.log(x) for x in t], [math.log(y) for y in temp])
        pred = [math.exp(c + m * math.log(x)) for x in t]
        print(f"  T ~ t^-alpha:         alpha = {-m:.4f} +- {se:.4f}, rms {100 * rms_rel(pred, temp):.2f} % in T")
        xs, ys = [], []
        for p, q in zip(late, late[1:]):
            if q[2] > p[2]:
                xs.append(2 / (p[1] + q[1]))
                ys.append(math.log((q[2] - p[2]) / (q[0] - p[0]) / n))
        if len(xs) > 2:
            _, s_, se = line(xs, ys)
            print(f"  Arrhenius:            s = {-s_:.3f} +- {se:.3f} over {len(xs)} intervals (the law: 1)")
        g = db.execute(
            "select value from fits where job_id = ? and name = 'gamma'", (job,)
        ).fetchone()
        gamma = g[0] if g else None
        print("  local d(1/T)/d ln t:  t/t0   data    law" + ("" if gamma else " (no gamma fit)"))
        for (t1, T1), (t2, T2) in zip(zip(t, temp), zip(t[1:], temp[1:])):
            slope = (1 / T2 - 1 / T1) / math.log(t2 / t1)
            tm, Tm = math.sqrt(t1 * t2), 2 / (1 / T1 + 1 / T2)
            law = f"{gamma * tm * math.exp(-1 / Tm) / Tm**2:6.2f}" if gamma else ""
            print(f"                        {tm / t0:5.1f}  {slope:6.2f}  {law}")


if __name__ == "__main__":
    main()

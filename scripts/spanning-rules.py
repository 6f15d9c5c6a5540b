#!/usr/bin/env python3
"""The percolation time by each spanning rule, per film and N (VALIDATION.md, "The percolation
time against N").

    cargo run --release --example percolation -- sweeps/finite-size.toml > rules.csv
    python3 scripts/spanning-rules.py rules.csv [more.csv ...]

Reads the CSV rows that `examples/percolation.rs` prints (one per job; times in t0_theory) and
prints one Markdown row per film and N: for each rule, the mean first time over the jobs where
it held, with its standard error, and in brackets how many of the jobs it held in by their end.
"""

import csv
import math
import statistics
import sys

RULES = [
    ("wrap", "wraps in x or y (t_c)"),
    ("wrap_fine", "wraps, 32x denser"),
    ("walls", "wall to wall, gap d_c - d"),
    ("walls_d", "wall to wall, gap d"),
    ("long", "box-long in x or y"),
    ("long_fine", "box-long, 32x denser"),
    ("half", "largest at half the gas"),
]


def cell(v, jobs):
    if not v:
        return f"- (0/{jobs})"
    m = sum(v) / len(v)
    se = f" +- {statistics.stdev(v) / math.sqrt(len(v)):.2f}" if len(v) > 1 else ""
    return f"{m:.2f}{se} ({len(v)}/{jobs})"


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    groups = {}
    for path in sys.argv[1:]:
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                groups.setdefault((r["film"], int(r["n"])), {})[r["seed"]] = r
    print("| film | N | jobs | " + " | ".join(label for _, label in RULES) + " |")
    print("|" + "---|" * (3 + len(RULES)))
    for (film, n), by_seed in sorted(groups.items()):
        rows = list(by_seed.values())
        cells = [film, str(n), str(len(rows))]
        for key, _ in RULES:
            cells.append(cell([float(r[key]) for r in rows if r[key] != ""], len(rows)))
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()

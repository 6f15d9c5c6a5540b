#!/usr/bin/env python3
"""Folds the export of a later store into a campaign's kept CSVs:

    python3 scripts/validation-merge.py [--add] KEPT NEW

KEPT and NEW are folders written by scripts/validation-export.sh for the same campaign (NEW from
a store that ran some of its jobs again or for the first time), or with --add, NEW of a campaign
that KEPT does not hold yet, kept beside it (the study's scripts read several campaigns). In jobs.csv, a job of NEW
replaces the row of the same job_id in KEPT, in KEPT's order, unless NEW's is not done and
KEPT's is; new jobs go at the end. In samples.csv, d_f_by_sample.csv and largest_two.csv the
rows of every job NEW holds as done replace KEPT's rows of it. The columns must match. Files
are written beside KEPT's and renamed over them, so an interrupted merge leaves KEPT whole.
"""
import csv
import os
import sys


def read(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        return header, list(r)


def write(path, header, rows):
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)
    return tmp


def main():
    args = sys.argv[1:]
    add = args[:1] == ["--add"]
    if add:
        args = args[1:]
    if len(args) != 2:
        sys.exit(__doc__.strip())
    kept, new = args
    jh, jobs = read(os.path.join(kept, "jobs.csv"))
    nh, njobs = read(os.path.join(new, "jobs.csv"))
    if jh != nh:
        sys.exit(f"{new}/jobs.csv: its columns are not those of {kept}/jobs.csv")
    idx, state = jh.index("job_id"), jh.index("state")
    camp = jh.index("campaign")
    others = {r[camp] for r in njobs} - {r[camp] for r in jobs}
    if others and not add:
        sys.exit(
            f"{new}/jobs.csv holds another campaign than {kept}/jobs.csv ({', '.join(sorted(others))});"
            " --add keeps it beside"
        )
    key = lambda r: (r[camp], r[idx])
    by_key = {key(r): r for r in njobs}
    done = {r[idx] for r in njobs if r[state] == "done"}
    out, seen = [], set()
    for r in jobs:
        n = by_key.get(key(r))
        keep_old = n is None or (n[state] != "done" and r[state] == "done")
        out.append(r if keep_old else n)
        seen.add(key(r))
    out += [r for r in njobs if key(r) not in seen]
    pending = [write(os.path.join(kept, "jobs.csv"), jh, out)]
    for name in ["samples.csv", "d_f_by_sample.csv", "largest_two.csv"]:
        h, rows = read(os.path.join(kept, name))
        nh2, nrows = read(os.path.join(new, name))
        if h != nh2:
            sys.exit(f"{new}/{name}: its columns are not those of {kept}/{name}")
        k = h.index("job_id")
        rows = [r for r in rows if r[k] not in done] + [r for r in nrows if r[k] in done]
        pending.append(write(os.path.join(kept, name), h, rows))
    for tmp in pending:
        os.replace(tmp, tmp[: -len(".tmp")])
    print(f"{kept}: {len(done)} done jobs of {new} folded in; {len(out)} jobs", file=sys.stderr)


if __name__ == "__main__":
    main()

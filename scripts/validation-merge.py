#!/usr/bin/env python3
"""Folds the export of a later store into a campaign's kept CSVs:

    python3 scripts/validation-merge.py [--add] KEPT NEW

KEPT and NEW are folders written by scripts/validation-export.sh for the same campaign (NEW from
a store that ran some of its jobs again or for the first time), or with --add, NEW of a campaign
that KEPT does not hold yet, kept beside it (the study's scripts read several campaigns). In jobs.csv, a job of NEW
replaces the row of the same job_id in KEPT, in KEPT's order, unless NEW's is not done and
KEPT's is; new jobs go at the end. In samples.csv, d_f_by_sample.csv and largest_two.csv the
rows of every job NEW holds as done replace KEPT's rows of it. NEW may add columns (an export of
a later schema): KEPT's rows get them empty, as the store holds NULL there. Files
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


def widen(path, header, rows, wide):
    """KEPT's rows under NEW's columns `wide` when those are KEPT's with newer ones added (an
    export of a later schema): a column KEPT lacks is empty in its rows, as the store holds
    NULL in rows written before the column was. Exits when KEPT has a column NEW lacks."""
    if header == wide:
        return rows
    if set(header) - set(wide):
        sys.exit(f"{path}: its columns are not those of the new export (it lacks "
                 f"{', '.join(sorted(set(header) - set(wide)))})")
    at = [header.index(c) if c in header else None for c in wide]
    return [[r[i] if i is not None else "" for i in at] for r in rows]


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
    jobs, jh = widen(os.path.join(kept, "jobs.csv"), jh, jobs, nh), nh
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
        rows, h = widen(os.path.join(kept, name), h, rows, nh2), nh2
        k = h.index("job_id")
        rows = [r for r in rows if r[k] not in done] + [r for r in nrows if r[k] in done]
        pending.append(write(os.path.join(kept, name), h, rows))
    for tmp in pending:
        os.replace(tmp, tmp[: -len(".tmp")])
    print(f"{kept}: {len(done)} done jobs of {new} folded in; {len(out)} jobs", file=sys.stderr)


if __name__ == "__main__":
    main()

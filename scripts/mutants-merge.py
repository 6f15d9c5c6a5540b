#!/usr/bin/env python3
"""One verdict per mutant of a module, from runs made in parts on different commits.

    scripts/mutants-merge.py NEWEST_LIST RUN_LIST:OUTCOMES_DIR ... [--unrun FILE] [--missed FILE]

NEWEST_LIST is `cargo mutants --list -f 'src/MODULE/**/*.rs'` at the commit the merged verdicts
are for. Each run is given as the list of the commit it ran on (made the same way) and its
`mutants.out` directory (the one holding `outcomes.json`), oldest run first: where two runs
tried one mutant, the later verdict is kept.

A shard cuts the list of the commit it runs on, and a change to the code between shards moves
the list (a mutant added or gone, its line moved). So each run's mutants are found by exact
name in its own list, and that list is aligned with the newest one by name without line and
column, in source order: a mutant whose line moved is the same mutant. The mutants of the
newest list that no run tried are written to --unrun (one name a line, to be run with exact
`-F` patterns as scripts/mutants.sh does for its wide pass), the missed ones to --missed.
"""
import argparse
import collections
import difflib
import json
import re
import sys


def names(path):
    with open(path) as f:
        return [line.rstrip("\n") for line in f if line.strip()]


def without_position(name):
    return re.sub(r":\d+:\d+:", ":", name, count=1)


def alignment(old, new):
    """Maps each name of list `old` to its index in list `new`, where the two align."""
    sm = difflib.SequenceMatcher(
        None, [without_position(n) for n in old], [without_position(n) for n in new], autojunk=False
    )
    found = {}
    for a, b, size in sm.get_matching_blocks():
        for i in range(size):
            found[old[a + i]] = b + i
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("newest")
    ap.add_argument("runs", nargs="+", metavar="RUN_LIST:OUTCOMES_DIR")
    ap.add_argument("--unrun")
    ap.add_argument("--missed")
    a = ap.parse_args()
    newest = names(a.newest)
    verdict = {}
    tried = collections.Counter()
    read = gone = 0
    for run in a.runs:
        list_path, _, out = run.partition(":")
        if not out:
            sys.exit(f"error: run '{run}' is not RUN_LIST:OUTCOMES_DIR")
        to_newest = alignment(names(list_path), newest)
        with open(f"{out}/outcomes.json") as f:
            outcomes = json.load(f)["outcomes"]
        for o in outcomes:
            s = o["scenario"]
            if not isinstance(s, dict) or "Mutant" not in s:
                continue  # the baseline
            read += 1
            name = s["Mutant"]["name"]
            if name not in to_newest:
                gone += 1  # no longer in the code
                continue
            i = to_newest[name]
            verdict[i] = o["summary"]
            tried[i] += 1
    unrun = [n for i, n in enumerate(newest) if i not in verdict]
    counts = collections.Counter(verdict.values())
    print(f"{len(newest)} mutants in the newest list; {read} verdicts read from {len(a.runs)} runs")
    print(f"  {gone} of mutants no longer in the code, {sum(1 for t in tried.values() if t > 1)} mutants tried twice or more")
    print(
        f"  tried {len(verdict)}: caught {counts['CaughtMutant']}, missed {counts['MissedMutant']}, "
        f"timed out {counts['Timeout']}, unviable {counts['Unviable']}"
    )
    print(f"  never tried: {len(unrun)}")
    if a.unrun:
        with open(a.unrun, "w") as f:
            f.writelines(n + "\n" for n in unrun)
    if a.missed:
        with open(a.missed, "w") as f:
            f.writelines(newest[i] + "\n" for i in sorted(verdict) if verdict[i] == "MissedMutant")


if __name__ == "__main__":
    main()

#!/usr/bin/env bash
# Wall time of one simulation on K threads against one, runs alternated, medians printed, with
# what the pipeline did per step (run ahead, undone, waits, tasks the runner did itself) and a
# check that every run ended on the same bits. Usage:
#   scripts/threads-bench.sh [REPS] [K...] -- [sweep sim options]
# e.g. scripts/threads-bench.sh 3 2 4 -- --n 262144 --max-events 4000000
# Set SWEEP=path/to/sweep to skip the build.
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-3}
shift || true
ks=()
while [ "$#" -gt 0 ] && [ "$1" != "--" ]; do
    ks+=("$1")
    shift
done
[ "$#" -gt 0 ] && shift
[ "${#ks[@]}" -eq 0 ] && ks=(2)
[ "$#" -eq 0 ] && set -- --n 262144 --max-events 4000000
bin=${SWEEP:-target/release/sweep}
if [ -z "${SWEEP:-}" ]; then cargo build --release --quiet; fi
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for r in $(seq "$reps"); do
    for k in 1 "${ks[@]}"; do
        "$bin" sim "$@" --json --threads "$k" | python3 -c '
import json, sys
d = json.load(sys.stdin)
print(json.dumps({"k": int(sys.argv[1]), "wall": d["wall_seconds"], "events": d["events"],
                  "bits": repr(d["e_kin_final"]), "p": d["parallel"]}))' "$k" >>"$out"
    done
done
python3 - "$out" <<'EOF'
import json, statistics, sys
runs = [json.loads(l) for l in open(sys.argv[1])]
bits = {(r["events"], r["bits"]) for r in runs}
if len(bits) != 1:
    sys.exit(f"the runs ended on different bits: {bits}")
base = statistics.median(r["wall"] for r in runs if r["k"] == 1)
print(f"{'K':>3} {'wall s':>8} {'speedup':>8} {'ahead':>7} {'undone':>9} {'wait reach':>10} "
      f"{'partner':>8} {'queue':>7} {'global':>7} {'serial':>7} {'by runner':>9}")
for k in sorted({r["k"] for r in runs}):
    rs = [r for r in runs if r["k"] == k]
    wall = statistics.median(r["wall"] for r in rs)
    p = rs[-1]["p"]
    steps = max(p["piped"] + p["serial"], 1)
    share = lambda x: f"{x / steps:.2e}"
    tasks = max(p["tasks_runner"] + p["tasks_helpers"], 1)
    print(f"{k:>3} {wall:>8.3f} {base / wall:>8.2f} {p['ahead'] / steps:>7.3f} "
          f"{share(p['undone']):>9} {share(p['waits_reach']):>10} {share(p['waits_partner']):>8} "
          f"{share(p['waits_queue']):>7} {share(p['waits_global']):>7} {share(p['serial']):>7} "
          f"{p['tasks_runner'] / tasks:>9.3f}")
print(f"all {len(runs)} runs ended on the same bits: {bits.pop()}")
EOF

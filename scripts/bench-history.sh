#!/usr/bin/env bash
# Throughput of the simulator at several commits, measured back to back in one run so that the
# ratios mean something on a noisy machine. Usage: scripts/bench-history.sh COMMIT...
# (default: the optimisation steps recorded in BENCHMARKS.md). Builds each commit in a worktree
# under ${SWEEP_HISTORY_DIR:-/tmp/sweep-history}; prints a Markdown table.
set -euo pipefail
top=$(git rev-parse --show-toplevel)
dir=${SWEEP_HISTORY_DIR:-/tmp/sweep-history}
commits=("$@")
[ ${#commits[@]} -gt 0 ] || commits=(c96f5c3 8a4f5e9 a5e4152 1e7c223 HEAD)
mkdir -p "$dir"
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
field() { python3 -c "import json,sys; print(json.load(sys.stdin)['$1'])"; }
echo "| commit | hot: pair events / CPU-s (N = 32768, thin, 5e6 events) | to 2 t0: CPU-s (N = 4096, thin) |"
echo "|---|---|---|"
for c in "${commits[@]}"; do
    sha=$(git -C "$top" rev-parse --short "$c")
    wt="$dir/$sha"
    [ -d "$wt" ] || git -C "$top" worktree add -q --detach "$wt" "$sha"
    (cd "$wt" && cargo build --release -q 2>/dev/null)
    bin="$wt/target/release/sweep"
    hot=$(for _ in 1 2 3; do "$bin" sim --n 32768 --max-events 5000000 --json | field pair_events_per_cpu_second; done | median)
    cl=$(for _ in 1 2 3; do "$bin" sim --n 4096 --t-end-t0 2 --json | field cpu_seconds; done | median)
    printf '| %s | %.3e | %.1f |\n' "$sha" "$hot" "$cl"
done

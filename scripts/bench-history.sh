#!/usr/bin/env bash
# Throughput of the simulator at several commits, measured back to back in one run so that the
# ratios mean something on a noisy machine. Usage: scripts/bench-history.sh COMMIT...
# (default: the optimisation steps recorded in BENCHMARKS.md). A commit may be named twice to
# alternate builds (A B A B). Builds each commit in a worktree under
# ${SWEEP_HISTORY_DIR:-/tmp/sweep-history}; prints a Markdown table, medians of
# ${SWEEP_HISTORY_REPEATS:-3} runs per cell.
#
# SWEEP_HISTORY_WHOLE=1 adds the figure a campaign feels: CPU seconds per t0 of the thick-film
# gas at N = 32768 from 3 to 6 t0, the clustered stretch (`sweep sim --warmup-t0 3 --t-end-t0 3`;
# the untimed warm-up to 3 t0 takes about 10 minutes per run here).
set -euo pipefail
top=$(git rev-parse --show-toplevel)
dir=${SWEEP_HISTORY_DIR:-/tmp/sweep-history}
repeats=${SWEEP_HISTORY_REPEATS:-3}
whole=${SWEEP_HISTORY_WHOLE:-0}
commits=("$@")
[ ${#commits[@]} -gt 0 ] || commits=(c96f5c3 8a4f5e9 a5e4152 1e7c223 HEAD)
mkdir -p "$dir"
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
field() { python3 -c "import json,sys; print(json.load(sys.stdin)['$1'])"; }
head="| commit | hot: pair events / CPU-s (N = 32768, thin, 5e6 events) | to 2 t0: CPU-s (N = 4096, thin) |"
rule="|---|---|---|"
if [ "$whole" = 1 ]; then
    head="$head 3 to 6 t0: CPU-s per t0 (N = 32768, thick) |"
    rule="$rule---|"
fi
echo "$head"
echo "$rule"
for c in "${commits[@]}"; do
    sha=$(git -C "$top" rev-parse --short "$c")
    wt="$dir/$sha"
    [ -d "$wt" ] || git -C "$top" worktree add -q --detach "$wt" "$sha"
    (cd "$wt" && cargo build --release -q 2>/dev/null)
    bin="$wt/target/release/sweep"
    hot=$(for _ in $(seq "$repeats"); do
        "$bin" sim --n 32768 --max-events 5000000 --json | field pair_events_per_cpu_second
    done | median)
    line=$(printf '| %s | %.3e |' "$sha" "$hot")
    cl=$(for _ in $(seq "$repeats"); do "$bin" sim --n 4096 --t-end-t0 2 --json | field cpu_seconds; done | median)
    line="$line $(printf '%.1f |' "$cl")"
    if [ "$whole" = 1 ]; then
        w=$(for _ in $(seq "$repeats"); do
            "$bin" sim --film thick --n 32768 --warmup-t0 3 --t-end-t0 3 --json | field cpu_seconds
        done | median)
        line="$line $(python3 -c "print(f'{$w / 3:.1f}')") |"
    fi
    echo "$line"
done

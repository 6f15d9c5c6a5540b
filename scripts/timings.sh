#!/usr/bin/env bash
# The wall and CPU time of the bundled sweeps on this machine, as the Markdown table that
# README.md and sweeps/README.md quote: each sweep run from scratch into a fresh database with
# all cores, its report written too. Usage: scripts/timings.sh [SWEEP_FILE ...]
# (default: sweeps/quick.toml sweeps/paper-small.toml).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=$PWD/target/release/sweep
files=("$@")
[ ${#files[@]} -gt 0 ] || files=(sweeps/quick.toml sweeps/paper-small.toml)
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
dirty=$(git status --porcelain --untracked-files=no 2>/dev/null | head -c1)
[ -z "$dirty" ] || commit="$commit+changes"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "| sweep file | jobs | wall | CPU | events | commit | date | cores |"
echo "|---|---|---|---|---|---|---|---|"
for f in "${files[@]}"; do
    db=$work/$(basename "$f" .toml).sqlite
    start=$(date +%s.%N)
    "$bin" --db "$db" run "$f" --no-progress --report "$work/report" 2>"$work/log" ||
        { cat "$work/log" >&2; exit 1; }
    end=$(date +%s.%N)
    read -r jobs cpu events < <("$bin" --db "$db" query --csv \
        "select count(*), sum(cpu_seconds), sum(events) from jobs" | tail -1 | tr ',' ' ')
    printf '| `%s` | %s | %.0f s | %.0f CPU-s | %.2g | %s | %s | %s |\n' \
        "$f" "$jobs" "$(awk "BEGIN { print $end - $start }")" "$cpu" "$events" "$commit" "$(date -u +%F)" "$(nproc)"
done

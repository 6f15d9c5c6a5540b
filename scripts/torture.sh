#!/usr/bin/env bash
# The fault soak behind the suite's short fault tests: SWEEP_KILLS random SIGKILLs (default 100)
# of one or both of two runners sharing one store, and SWEEP_FUZZ_CASES fuzzed inputs per parser
# (default 100000; the shard files, at about 7 ms each, take most of the time). Prints the figures
# RELIABILITY.md quotes. About 20 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
export SWEEP_KILLS="${SWEEP_KILLS:-100}" SWEEP_KILL_SEED="${SWEEP_KILL_SEED:-7}"
export SWEEP_FUZZ_CASES="${SWEEP_FUZZ_CASES:-100000}"
export SWEEP_FUZZ_LAST="${SWEEP_FUZZ_LAST:-target/fuzz-last-input.toml}"
cargo test --locked --test suite -- --nocapture --test-threads 1 faults:: fuzz:: 2>&1 |
    grep -E '(fuzz [a-z ]+: |[0-9]+ kills|test result|panicked at|Test failed)' | sed 's/^test [a-z_:]* \.\.\. //'

#!/usr/bin/env bash
# The mutation soak of one module, in two passes (TESTING.md, "Mutation testing").
#
#   scripts/mutants.sh MODULE [fast|wide|both] [cargo-mutants options...]
#
# MODULE is analysis, campaign, runner, store or report (`runner` is src/campaign/runner.rs,
# whose tests simulate, and `campaign` the rest of src/campaign). The fast pass runs every mutant against the
# tests that catch most of them cheaply; the wide pass runs only what the fast pass missed or
# timed out (named one by one, so a sample stays the same sample) against the wider set of tests
# that can also catch it. `both` (the default) runs one pass after the other. Further options go
# to cargo-mutants, e.g. `--shard 0/10 --sharding round-robin` for a sample (the fast pass only),
# or `--in-place` in a scratch clone to skip the copy of the tree.
#
# Results: target/mutants-MODULE/mutants.out (the fast pass) and target/mutants-MODULE-wide/
# mutants.out (the wide pass), each with caught.txt, missed.txt, timeout.txt and unviable.txt,
# and the counts of both printed at the end.
set -euo pipefail
cd "$(dirname "$0")/.."

usage() {
    echo "usage: scripts/mutants.sh analysis|campaign|runner|store|report [fast|wide|both] [cargo-mutants options]" >&2
    exit 64
}

module=${1:-}
[ -n "$module" ] || usage
shift
pass=both
case "${1:-}" in
    fast | wide | both) pass=$1; shift ;;
esac

# Each module's fast and wide tests: the test targets to build and run (cargo options, given to
# cargo-mutants as --cargo-arg, so that the build of every mutant makes only those targets: the
# suite is not rebuilt for a pass that runs only the unit tests), and the names the test
# binaries filter by.
#
# The runner's unit tests (`campaign::runner`) simulate small gases: 11 of the unit tests' 12
# seconds, and 105 s unoptimised. So src/campaign/runner.rs is a module of its own here, whose
# fast pass runs them optimised; the rest of src/campaign and src/analysis, which the runner
# uses, run them in their wide passes. (The names also filter the unit tests: a wide
# pass runs the unit tests its names match, not all of them.) Every wide pass builds the unit
# tests and the suite.
wide_targets=(--lib --test=suite)
# The fast passes of the unit tests alone build with the crate unoptimised (`mutants-o0` in
# Cargo.toml); the passes that simulate keep `mutants`.
fast_profile=mutants
files=(-f "src/$module/**/*.rs")
case "$module" in
    analysis)
        fast_profile=mutants-o0
        fast_targets=(--lib) fast=(--skip campaign::runner)
        wide=(physics report cli campaign::runner)
        ;;
    campaign)
        files=(-f "src/campaign/**/*.rs" -e src/campaign/runner.rs)
        fast_profile=mutants-o0
        fast_targets=(--lib) fast=(--skip campaign::runner)
        wide=(campaign engine grow cli store)
        ;;
    runner)
        files=(-f src/campaign/runner.rs)
        fast_targets=(--lib) fast=()
        wide=(campaign engine grow cli store)
        ;;
    store)
        # The suite's store tests, without those that only re-check the simulator or the drawing
        # (the invariants, which match "restore"; the byte-identical report and the XYZ export,
        # which share a 20-second fixture).
        fast_targets=(--lib --test=suite)
        fast=(store doctor --skip invariants --skip byte_identical --skip extended_xyz
            --skip campaign::runner)
        wide=(store doctor report grow engine)
        ;;
    report)
        fast_profile=mutants-o0
        fast_targets=(--lib) fast=(--skip campaign::runner)
        wide=(report)
        ;;
    *)
        echo "error: unknown module '$module' (expected analysis, campaign, runner, store or report)" >&2
        exit 64
        ;;
esac

# cargo-mutants options for a pass: its targets for every cargo command, and its names after
# a second `--` (the first ends cargo-mutants' options, the second cargo test's). `cargo test`
# itself takes one name only before that second `--`, and a refused command would count as a
# caught mutant without any test having run.
pass_args() {
    local -n targets=$1 names=$2
    local a
    for a in "${targets[@]}"; do printf '%s\n' "--cargo-arg=$a"; done
    if [ ${#names[@]} -gt 0 ]; then
        printf '%s\n' -- --
        printf '%s\n' "${names[@]}"
    fi
}
mapfile -t fast_args < <(pass_args fast_targets fast)
mapfile -t wide_args < <(pass_args wide_targets wide)

if ! command -v cargo-mutants > /dev/null; then
    echo "cargo-mutants is not installed: installing 27.1.0 (about 3 minutes)" >&2
    cargo install cargo-mutants --locked --version 27.1.0
fi

fast_out="$PWD/target/mutants-$module"
wide_out="$PWD/target/mutants-$module-wide"
mkdir -p "$fast_out" "$wide_out"
common=("${files[@]}" --baseline skip --timeout 300 --build-timeout 1800)

count() { cat "$@" 2> /dev/null | grep -c . || true; }
summary() {
    local r=$2/mutants.out
    echo "$1: caught $(count "$r/caught.txt"), missed $(count "$r/missed.txt"), timed out $(count "$r/timeout.txt"), unviable $(count "$r/unviable.txt")"
}
# cargo-mutants exits 2 when a mutant was missed and 3 when one timed out; anything else is a
# failure of the run itself.
run() {
    local status=0
    cargo mutants "$@" || status=$?
    case "$status" in
        0 | 2 | 3) ;;
        *) echo "error: cargo-mutants exited $status" >&2; exit "$status" ;;
    esac
}

if [ "$pass" != wide ]; then
    echo "== fast pass: cargo mutants ${common[*]} --profile $fast_profile $* ${fast_args[*]}" >&2
    run "${common[@]}" --profile "$fast_profile" -o "$fast_out" "$@" "${fast_args[@]}"
fi
summary "$module, fast pass" "$fast_out"
if [ "$pass" != fast ]; then
    # The fast pass's misses and timeouts, each as an exact regular expression of its name.
    # The sample options are left out: the names already are the sample.
    left=()
    while IFS= read -r name || [ -n "$name" ]; do
        [ -n "$name" ] && left+=(-F "^$(printf '%s' "$name" | sed 's/[][\\.*+?^$(){}|]/\\&/g')\$")
    done < <(cat "$fast_out/mutants.out/missed.txt" "$fast_out/mutants.out/timeout.txt" 2> /dev/null)
    # cargo-mutants 27.1 also runs some field-deletion mutants that no -F names
    # (neither -F nor -E filters them out), so the wide pass gives their verdicts too.
    rest=()
    while [ $# -gt 0 ]; do
        case "$1" in
            --shard | --sharding) shift 2 ;;
            --shard=* | --sharding=*) shift ;;
            *) rest+=("$1"); shift ;;
        esac
    done
    if [ ${#left[@]} -eq 0 ]; then
        echo "$module: the fast pass left nothing for the wide pass"
        pass=fast
    else
        echo "== wide pass over the fast pass's missed or timed out: ${wide_args[*]}" >&2
        run "${common[@]}" --profile mutants -o "$wide_out" "${left[@]}" "${rest[@]}" "${wide_args[@]}"
        summary "$module, wide pass" "$wide_out"
    fi
fi
r="$wide_out/mutants.out"
[ "$pass" = fast ] && r="$fast_out/mutants.out"
if [ -s "$r/missed.txt" ]; then
    echo "missed:"
    sed 's/^/  /' "$r/missed.txt"
fi

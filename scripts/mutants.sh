#!/usr/bin/env bash
# The mutation soak of one module, in two passes (TESTING.md, "Mutation testing").
#
#   scripts/mutants.sh MODULE [fast|wide|both] [cargo-mutants options...]
#
# MODULE is analysis, campaign, store or report. The fast pass runs every mutant against the
# tests that catch most of them cheaply; the wide pass (cargo-mutants --iterate) runs only what
# the fast pass missed or timed out against the wider set of tests that can also catch it, and
# adds its verdicts to the same results. `both` (the default) runs one pass after the other.
# Further options go to cargo-mutants, e.g. `--shard 0/10 --sharding round-robin` for a sample,
# or `--in-place` in a scratch clone to skip the copy of the tree.
#
# Results: target/mutants-MODULE/mutants.out (caught.txt and previously_caught.txt, missed.txt,
# timeout.txt, unviable.txt), and the counts printed at the end.
set -euo pipefail
cd "$(dirname "$0")/.."

usage() {
    echo "usage: scripts/mutants.sh analysis|campaign|store|report [fast|wide|both] [cargo-mutants options]" >&2
    exit 64
}

module=${1:-}
[ -n "$module" ] || usage
shift
pass=both
case "${1:-}" in
    fast | wide | both) pass=$1; shift ;;
esac

# The test names go after a second `--`: before it `cargo test` takes one name only, and a
# refused command would count as a caught mutant without any test having run.
case "$module" in
    analysis | campaign | report)
        fast=(--lib)
        ;;
    store)
        # The suite's store tests, without those that only re-check the simulator or the drawing
        # (the invariants, which match "restore"; the byte-identical report and the XYZ export,
        # which share a 20-second fixture).
        fast=(--lib --test suite -- store doctor --skip invariants --skip byte_identical --skip extended_xyz)
        ;;
    *)
        echo "error: unknown module '$module' (expected analysis, campaign, store or report)" >&2
        exit 64
        ;;
esac
case "$module" in
    analysis) wide=(--lib --test suite -- physics report cli) ;;
    campaign) wide=(--lib --test suite -- campaign engine grow cli store) ;;
    store) wide=(--lib --test suite -- store doctor report grow engine) ;;
    report) wide=(--lib --test suite -- report) ;;
esac

if ! command -v cargo-mutants > /dev/null; then
    echo "cargo-mutants is not installed: installing 27.1.0 (about 3 minutes)" >&2
    cargo install cargo-mutants --locked --version 27.1.0
fi

out="$PWD/target/mutants-$module"
mkdir -p "$out"
common=(-f "src/$module/**/*.rs" --profile mutants --baseline skip --timeout 300
    --build-timeout 1800 -o "$out")

r="$out/mutants.out"
count() { cat "$@" 2> /dev/null | grep -c . || true; }
summary() {
    echo "$1: caught $(count "$r/caught.txt"), missed $(count "$r/missed.txt"), timed out $(count "$r/timeout.txt"), unviable $(count "$r/unviable.txt")"
}
# cargo-mutants exits 2 when a mutant was missed and 3 when one timed out; anything else is a
# failure of the run itself.
check() {
    case "$1" in
        0 | 2 | 3) ;;
        *) echo "error: cargo-mutants exited $1 (see $r/debug.log)" >&2; exit "$1" ;;
    esac
}

if [ "$pass" != wide ]; then
    echo "== fast pass: cargo mutants ${common[*]} $* -- ${fast[*]}" >&2
    status=0
    cargo mutants "${common[@]}" "$@" -- "${fast[@]}" || status=$?
    check "$status"
    summary "$module, fast pass"
fi
if [ "$pass" != fast ]; then
    # --iterate skips what caught.txt, previously_caught.txt and unviable.txt name, moves the
    # earlier results to mutants.out.old and lists them all in previously_caught.txt.
    echo "== wide pass over what is left: cargo mutants --iterate ${common[*]} $* -- ${wide[*]}" >&2
    status=0
    cargo mutants --iterate "${common[@]}" "$@" -- "${wide[@]}" || status=$?
    check "$status"
    summary "$module, wide pass (the fast pass's results are in mutants.out.old)"
    echo "$module, both passes: caught or unviable before $(count "$r/previously_caught.txt"), left missed $(count "$r/missed.txt"), timed out $(count "$r/timeout.txt")"
fi
if [ -s "$r/missed.txt" ]; then
    echo "missed:"
    sed 's/^/  /' "$r/missed.txt"
fi

#!/usr/bin/env bash
# The threaded engine's tests under ThreadSanitizer, on the stable toolchain:
#
#     scripts/tsan.sh [TEST FILTER...]      (default: parallel::, the engine's exactness tests)
#
# Builds the suite with `-Zsanitizer=thread` (RUSTC_BOOTSTRAP=1 unlocks the flag on stable; the
# standard library stays uninstrumented, hence `-Cunsafe-allow-abi-mismatch=sanitizer`) into
# target/tsan, runs the filtered tests one at a time, and fails if any report has a frame in
# sweep's own code. Reports inside the standard library alone (libtest's channel, whose atomics
# TSan cannot see without an instrumented std) are counted and printed, not failed on. Tests
# through the store (a campaign) are no use here: sqlx, flume and tokio synchronise through the
# uninstrumented std, and their hundreds of reports drown any other. The first build takes
# about 20 minutes on 2 cores, the default tests about 4.
set -euo pipefail
cd "$(dirname "$0")/.."
filters=("$@")
[ "${#filters[@]}" -eq 0 ] && filters=(parallel::)
target=x86_64-unknown-linux-gnu
export RUSTC_BOOTSTRAP=1 CARGO_TARGET_DIR=target/tsan
export RUSTFLAGS="-Zsanitizer=thread -Cunsafe-allow-abi-mismatch=sanitizer"
exe=$(cargo test --locked --target "$target" --test suite --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json, sys
for l in sys.stdin:
    m = json.loads(l)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "suite" and m.get("executable"):
        print(m["executable"])')
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
for f in "${filters[@]}"; do
    TSAN_OPTIONS="halt_on_error=0 report_signal_unsafe=0" "$exe" "$f" --test-threads 1 >"$log" 2>&1 || status=$?
    grep -E "^test |test result" "$log" || true
    python3 - "$log" "$f" <<'PY' || status=1
import re, sys
text = open(sys.argv[1]).read()
reports = text.split("WARNING: ThreadSanitizer")[1:]
ours = [r for r in reports if re.search(r"\bsweep::", r.split("SUMMARY")[0])]
print(f"{sys.argv[2]}: {len(reports)} TSan reports, {len(ours)} with a frame in sweep's code")
for r in ours:
    print("WARNING: ThreadSanitizer" + r[:4000])
sys.exit(1 if ours else 0)
PY
done
exit "$status"

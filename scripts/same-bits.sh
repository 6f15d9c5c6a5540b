#!/usr/bin/env bash
# Four fixed runs to 2.5 t0 (thin and thick film, walls and periodic; N = 2048, phi = 1.95 %,
# seed 7), printed as `film boundary events e_kin_final`. A change that must not alter the
# trajectory gives the same four lines before and after (e_kin_final is printed in its shortest
# round-trip form, so equal text is equal bits). Usage: scripts/same-bits.sh [path/to/sweep]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/sweep}
if [ "$#" -eq 0 ]; then cargo build --release --quiet; fi
for film in thin thick; do
    for boundary in walls periodic; do
        "$bin" sim --film "$film" --boundary "$boundary" --phi 1.95% --n 2048 --seed 7 \
            --t-end-t0 2.5 --json |
            python3 -c 'import json, sys; d = json.load(sys.stdin); print(sys.argv[1], sys.argv[2], d["events"], repr(d["e_kin_final"]))' "$film" "$boundary" &
    done
done | sort
wait

#!/usr/bin/env bash
# Installs the two extended-XYZ readers that `sweep snapshot` writes for, ASE and OVITO (both
# from PyPI), into a virtual environment at target/xyz-readers (or $SWEEP_XYZ_VENV), for the
# export test (tests/suite/report.rs). Idempotent: does nothing when both already import there.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/venv.sh
ensure_venv "${SWEEP_XYZ_VENV:-target/xyz-readers}" \
    "import ase, ase.io, ovito, ovito.io; print('xyz readers: ase', ase.__version__, 'ovito', '.'.join(map(str, ovito.version)))" \
    ase ovito

#!/usr/bin/env bash
# Installs the two extended-XYZ readers that `sweep snapshot` writes for, ASE and OVITO (both
# from PyPI), into a virtual environment at target/xyz-readers (or $SWEEP_XYZ_VENV), for the
# export test (tests/suite/report.rs). Idempotent: does nothing when both already import there.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${SWEEP_XYZ_VENV:-target/xyz-readers}
if [ -x "$venv/bin/python" ] && "$venv/bin/python" -c "import ase.io, ovito.io" 2>/dev/null; then
    "$venv/bin/python" -c "import ase, ovito; print('xyz readers: ase', ase.__version__, 'ovito', '.'.join(map(str, ovito.version)))"
    exit 0
fi
if ! python3 -m venv --help >/dev/null 2>&1; then
    if [ "$(id -u)" -ne 0 ]; then
        echo "error: python3 with venv is needed (apt-get install python3-venv, as root)" >&2
        exit 1
    fi
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends python3 python3-venv python3-pip >/dev/null
fi
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --disable-pip-version-check ase ovito
"$venv/bin/python" -c "import ase, ovito; print('xyz readers: ase', ase.__version__, 'ovito', '.'.join(map(str, ovito.version)))"

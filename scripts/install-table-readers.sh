#!/usr/bin/env bash
# Installs the readers that `sweep export` writes for, pandas, pyarrow, polars and xarray (all
# from PyPI), into a virtual environment at target/table-readers (or $SWEEP_TABLE_VENV), for
# the export test (tests/suite/export.rs); the validation scripts' test (tests/suite/scripts.rs)
# runs its Python too. Idempotent: does nothing when all four already
# import there.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/venv.sh
ensure_venv "${SWEEP_TABLE_VENV:-target/table-readers}" \
    "import pandas, pyarrow, polars, xarray; print('table readers: pandas', pandas.__version__, 'pyarrow', pyarrow.__version__, 'polars', polars.__version__, 'xarray', xarray.__version__)" \
    pandas pyarrow polars xarray

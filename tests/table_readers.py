"""Reads the tables `sweep export` wrote with pandas, pyarrow and polars, builds an xarray
Dataset of the per-point means over the swept axes, and prints what it found as one JSON
object. Used by tests/suite/export.rs (the readers come from scripts/install-table-readers.sh).

    python tests/table_readers.py PARQUET_DIR CSV_DIR
"""

import json
import math
import sys
from pathlib import Path

import pandas as pd
import polars as pl
import pyarrow.parquet as pq

TABLES = ["jobs", "points", "samples", "distributions"]
PARAMETERS = ["film", "phi", "n", "d_c", "temperature0", "boundary", "restitution", "t_end_t0"]


def same(a, b):
    """Two cells alike: equal, or both missing."""
    missing = lambda x: x is None or (isinstance(x, float) and math.isnan(x))
    return (missing(a) and missing(b)) or a == b


def main(parquet_dir, csv_dir):
    out = {"tables": {}}
    for name in TABLES:
        path = Path(parquet_dir) / f"{name}.parquet"
        arrow = pq.read_table(path)
        frame = pd.read_parquet(path)
        polars = pl.read_parquet(path)
        csv = pd.read_csv(Path(csv_dir) / f"{name}.csv")
        # polars and pandas read the same cells; the CSV has the same rows and columns.
        assert list(polars.columns) == list(frame.columns), name
        for column in frame.columns:
            a, b = frame[column].tolist(), polars[column].to_list()
            assert all(same(x, y) for x, y in zip(a, b)) and len(a) == len(b), (name, column)
        assert list(csv.columns) == list(frame.columns), name
        assert len(csv) == len(frame), name
        for column in frame.select_dtypes("number").columns:
            a, b = frame[column].tolist(), csv[column].tolist()
            assert all(same(x, y) for x, y in zip(a, b)), (name, column)
        out["tables"][name] = {
            "rows": [arrow.num_rows, len(frame), polars.height, len(csv)],
            "columns": list(frame.columns),
            "metadata": {k.decode(): v.decode() for k, v in (arrow.schema.metadata or {}).items()},
        }

    # The per-point means as a Dataset whose dimensions are the swept axes (the parameters
    # with more than one value); the others are constants of the campaign.
    points = pd.read_parquet(Path(parquet_dir) / "points.parquet")
    swept = [p for p in PARAMETERS if points[p].nunique() > 1]
    ds = points.drop(columns=[p for p in PARAMETERS if p not in swept]).set_index(swept).to_xarray()
    first = points.iloc[0]
    at = {p: first[p] for p in swept}
    out["xarray"] = {
        "dims": list(ds.sizes),
        "sizes": [int(ds.sizes[d]) for d in ds.sizes],
        "at": {k: (v.item() if hasattr(v, "item") else v) for k, v in at.items()},
        "t0_ratio": float(ds["t0_ratio"].sel(**at).item()),
        "gamma": float(ds["gamma"].sel(**at).item()),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])

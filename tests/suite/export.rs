//! `sweep export` of the quick campaign, read by the clients it is for: pandas, pyarrow and
//! polars open every table, and xarray builds the per-point means over the swept axes, with
//! the values `sweep query` gives.

use super::campaign::{ok, scalar, stderr, sweep};
use super::report::quick;
use super::util::{python_env, tool_missing};
use std::path::Path;
use std::process::Command;

#[test]
fn the_export_reads_in_pandas_pyarrow_polars_and_xarray() {
    let readers = "import pandas, pyarrow, polars, xarray";
    let Some(python) = python_env("SWEEP_TABLE_VENV", "table-readers", readers) else {
        tool_missing(
            "PANDAS, PYARROW, POLARS AND XARRAY ARE MISSING: the export was not read by them. \
             Install them with scripts/install-table-readers.sh",
        );
        return;
    };
    let (dir, _) = quick();
    let db = dir.path().join("quick.sqlite");
    let (pq, csv) = (
        dir.path().join("export-parquet"),
        dir.path().join("export-csv"),
    );
    let exported = ok(sweep(&db)
        .args(["export", "--campaign", "quick", "--out"])
        .arg(&pq));
    let printed = String::from_utf8(exported.stdout).unwrap();
    ok(sweep(&db).args(["export", "--csv", "--out"]).arg(&csv));
    // What the command printed: each table's name, rows and bytes.
    let rows_of = |table: &str| -> u64 {
        let line = printed.lines().find(|l| l.starts_with(table)).unwrap();
        line.split_whitespace().nth(1).unwrap().parse().unwrap()
    };
    let o = Command::new(&python)
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/table_readers.py"))
        .arg(&pq)
        .arg(&csv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let got: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();

    let count = |sql: &str| -> u64 { scalar(&db, sql).parse().unwrap() };
    let expected = [
        (
            "jobs",
            count("select count(*) from campaign_jobs where campaign = 'quick'"),
        ),
        (
            "points",
            count("select count(*) from exponents_mean where campaign = 'quick'"),
        ),
        (
            "samples",
            count("select count(*) from samples where idx >= 0"),
        ),
    ];
    assert_eq!(expected[0].1, 12);
    assert_eq!(expected[1].1, 4);
    for (table, n) in expected {
        assert_eq!(rows_of(table), n, "{table}");
    }
    assert!(rows_of("distributions") > 12 * 20);
    for table in ["jobs", "points", "samples", "distributions"] {
        let t = &got["tables"][table];
        // pyarrow, pandas, polars and the CSV through pandas: all the rows.
        let n = rows_of(table);
        assert_eq!(t["rows"], serde_json::json!([n, n, n, n]), "{table}");
        assert_eq!(t["metadata"]["sweep.campaign"], "quick", "{table}");
    }
    let columns: Vec<&str> = got["tables"]["jobs"]["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    for c in [
        "job_id",
        "film",
        "phi",
        "seed",
        "state",
        "cpu_seconds",
        "t0",
        "t0_err",
        "gamma_err",
        "xi",
        "xi_err",
        "t_c",
    ] {
        assert!(columns.contains(&c), "jobs has no column {c}: {columns:?}");
    }

    // xarray: one dimension per swept axis, and a value equal to the store's.
    let x = &got["xarray"];
    assert_eq!(x["dims"], serde_json::json!(["film", "phi"]));
    assert_eq!(x["sizes"], serde_json::json!([2, 2]));
    let (film, phi) = (
        x["at"]["film"].as_str().unwrap(),
        x["at"]["phi"].as_f64().unwrap(),
    );
    for column in ["t0_ratio", "gamma"] {
        let stored: f64 = scalar(
            &db,
            &format!(
                "select {column} from exponents_mean where campaign = 'quick' \
                 and film = '{film}' and phi = {phi:?}"
            ),
        )
        .parse()
        .unwrap();
        assert_eq!(
            x[column].as_f64().unwrap(),
            stored,
            "{column} at {film}, {phi}"
        );
    }
}

#[test]
fn export_refuses_an_unknown_table_or_campaign_and_writes_nothing() {
    let (dir, _) = quick();
    let db = dir.path().join("quick.sqlite");
    let out = dir.path().join("export-refused");
    let o = sweep(&db)
        .args(["export", "--tables", "jobs,frames", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let e = stderr(&o);
    assert!(!o.status.success());
    assert!(e.contains("--tables: no table \"frames\""), "{e}");
    let o = sweep(&db)
        .args(["export", "--campaign", "nope", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let e = stderr(&o);
    assert!(!o.status.success());
    assert!(e.contains("nope"), "{e}");
    assert!(!out.exists());
}

//! The store through its public API: a database of an older schema migrated forward with every
//! result kept, and the `exponents_mean` view's means and standard errors over seeds, computed
//! here by hand from the `exponents` rows.

use std::path::Path;
use sweep::exec::{self, RunOptions, StopToken};
use sweep::store::{Cell, Store, open, open_read_only, read_only_query};

fn rt() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap()
}

async fn rows(store: &Store, sql: &str) -> Vec<Vec<Cell>> {
    read_only_query(store, sql).await.unwrap().rows
}

fn real(c: &Cell) -> Option<f64> {
    match c {
        Cell::Real(x) => Some(*x),
        Cell::Integer(i) => Some(*i as f64),
        Cell::Null => None,
        c => panic!("not a number: {c:?}"),
    }
}

/// Everything a job stores, for comparison before and after a migration.
async fn results(store: &Store) -> Vec<Vec<Cell>> {
    let mut all = vec![];
    for q in [
        "select * from jobs order by job_id",
        "select * from samples order by job_id, idx",
        "select * from fits order by job_id, name",
        "select * from distributions order by job_id, idx, kind",
        "select job_id, idx, t, n, frame from snapshots order by job_id, idx",
        "select * from campaigns",
        "select * from plans",
    ] {
        all.extend(rows(store, q).await);
    }
    all
}

/// The mean and the standard error of the mean (sample standard deviation / sqrt(n)) of the
/// values, the latter None below two.
fn mean_se(x: &[f64]) -> (f64, Option<f64>) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let se = (x.len() > 1)
        .then(|| (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt());
    (m, se)
}

/// Each row of `exponents_mean` against the means and standard errors of the `exponents` rows
/// of its point, computed here.
async fn check_means(store: &Store, points: usize, seeds: i64) {
    let point = "campaign, film, phi, n, d_c, temperature0, boundary, restitution, t_end_t0";
    let means = rows(
        store,
        &format!(
            "select {point}, seeds, t0_ratio, t0_ratio_se, gamma, gamma_se, d_f, d_f_se, xi, xi_se
             from exponents_mean order by {point}"
        ),
    )
    .await;
    assert_eq!(means.len(), points, "{means:?}");
    for m in &means {
        assert_eq!(m[9], Cell::Integer(seeds));
        let same = (0..9)
            .map(|k| {
                [
                    "campaign",
                    "film",
                    "phi",
                    "n",
                    "d_c",
                    "temperature0",
                    "boundary",
                    "restitution",
                    "t_end_t0",
                ][k]
            })
            .collect::<Vec<_>>();
        let cond = same
            .iter()
            .enumerate()
            .map(|(k, c)| {
                format!(
                    "{c} = {}",
                    match &m[k] {
                        Cell::Text(s) => format!("'{s}'"),
                        Cell::Real(x) => format!("{x:?}"),
                        Cell::Integer(i) => i.to_string(),
                        c => panic!("{c:?}"),
                    }
                )
            })
            .collect::<Vec<_>>()
            .join(" and ");
        let e = rows(
            store,
            &format!("select t0 / t0_theory, gamma, d_f, xi from exponents where {cond}"),
        )
        .await;
        assert_eq!(e.len() as i64, seeds, "{cond}");
        for (col, at) in [(0, 10), (1, 12), (2, 14), (3, 16)] {
            let v: Vec<f64> = e.iter().filter_map(|r| real(&r[col])).collect();
            let (mean, se) = mean_se(&v);
            let got = real(&m[at]).unwrap();
            assert!(
                (got - mean).abs() <= 1e-12 * mean.abs(),
                "column {at}: {got} against {mean}"
            );
            match (real(&m[at + 1]), se) {
                (Some(g), Some(w)) => assert!(
                    (g - w).abs() <= 1e-9 * w.max(1e-300),
                    "se {at}: {g} against {w}"
                ),
                (None, None) => {}
                (g, w) => panic!("se {at}: {g:?} against {w:?}"),
            }
        }
    }
}

#[test]
fn a_database_of_schema_4_migrates_forward_and_keeps_every_result() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("old.sqlite");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/schema4.sqlite"),
        &db,
    )
    .unwrap();
    rt().block_on(async {
        let old = open_read_only(&db).await.unwrap();
        assert_eq!(old.schema_version().await.unwrap(), 4);
        let before = results(&old).await;
        assert!(before.len() > 100, "the fixture holds results");
        old.close().await;

        let store = open(&db, false).await.unwrap();
        assert!(store.schema_version().await.unwrap() >= 5);
        assert_eq!(
            results(&store).await,
            before,
            "a migration changes no stored row"
        );
        // The views of the new schema: 2 films x 2 seeds of one point each.
        check_means(&store, 2, 2).await;
        // And the migrated store goes on working: its campaign runs (nothing is left to do).
        let s = exec::run_campaign(
            &store,
            &RunOptions::new(None),
            &StopToken::new(),
            &mut |_| {},
        )
        .await
        .unwrap();
        assert_eq!((s.done, s.failed), (0, 0));
    });
}

/// Seeds pool into one point; restitution, boundary or the end do not: planning a campaign
/// again with restitution 0.95 makes new points beside the old ones.
#[test]
fn exponents_mean_averages_seeds_and_keeps_other_parameters_apart() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("s.sqlite");
    let file = |t_end: f64, extra: &str| {
        let f = dir.path().join("m.toml");
        std::fs::write(
            &f,
            format!(
                "name = \"m\"\n[grid]\nfilm = \"thin\"\nphi = \"3.9%\"\nn = 150\nseed = [1, 2, 3]\n\
                 [run]\nt_end_t0 = {t_end}\n{extra}\n"
            ),
        )
        .unwrap();
        f
    };
    rt().block_on(async {
        let store = open(&db, true).await.unwrap();
        for (t_end, extra) in [
            (1.5, ""),
            (1.5, "restitution = 0.95"),
            (1.5, "boundary = \"periodic\""),
            (1.6, ""),
        ] {
            let f = file(t_end, extra);
            let c = exec::plan::load(&f).unwrap();
            exec::plan::plan(&store, &f, &c).await.unwrap();
        }
        let s = exec::run_campaign(
            &store,
            &RunOptions::new(None),
            &StopToken::new(),
            &mut |_| {},
        )
        .await
        .unwrap();
        assert_eq!((s.done, s.failed), (12, 0));
        check_means(&store, 4, 3).await;
    });
}

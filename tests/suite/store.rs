//! The store through its public API: a database of an older schema migrated forward with every
//! result kept, and the `exponents_mean` view's means and standard errors over seeds, computed
//! here by hand from the `exponents` rows.

use super::util::{DryRun, execute, plan, rows, rt, run};
use std::path::Path;
use sweep::exec::{self, RunOptions};
use sweep::store::{Cell, Store, open, open_read_only};

fn real(c: &Cell) -> Option<f64> {
    match c {
        Cell::Real(x) => Some(*x),
        Cell::Integer(i) => Some(*i as f64),
        Cell::Null => None,
        c => panic!("not a number: {c:?}"),
    }
}

/// Everything a job stores, for comparison before and after a migration.
fn crc(bytes: &[u8]) -> i64 {
    crc32c::crc32c(bytes) as i64
}

async fn results(store: &Store) -> Vec<Vec<Cell>> {
    let mut all = vec![];
    for q in [
        "select job_id, film, phi, n, d_c, seed, temperature0, boundary, restitution, t_end_t0,
                t0_theory, config_id, state, attempts, events, cpu_seconds, wall_seconds,
                started_at, finished_at, host from jobs order by job_id",
        // The columns of schema 4 (schema 8 adds box_long, NULL in the rows before it).
        "select job_id, idx, t, t_over_t0, temperature, t_trans, t_rot, t_int, f_trans, f_rot,
                f_int, n_clusters, mean_mass, largest_mass, largest_fraction, spanning,
                coordination, coordination_largest, events, core_collisions, bond_formations,
                captures, ruptures, dc_reflections, wall_hits, cell_crossings, list_exits
         from samples order by job_id, idx",
        "select job_id, name, value, stderr, window_lo, window_hi, points, rms, reason
         from fits order by job_id, name",
        // The final state's distributions moved from -1 to the last sample in schema 7.
        "select job_id, case when kind in ('box_counts', 'partial_clusters') then -1 else idx end,
                kind, data from distributions order by job_id, 2, kind",
        "select job_id, idx, t, n, frame from snapshots order by job_id, idx",
        // Schema 9 adds `threads`, 1 for the campaigns before it.
        "select name, description, created_at from campaigns",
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
        // Schema 9's new columns: one thread per job for the campaigns before it, and the
        // jobs' threads not recorded.
        assert_eq!(
            rows(&store, "select distinct threads from campaigns").await,
            [[Cell::Integer(1)]]
        );
        assert_eq!(
            rows(
                &store,
                "select count(*) from jobs where threads is not null"
            )
            .await,
            [[Cell::Integer(0)]]
        );
        assert_eq!(
            scalar(
                &store,
                "select count(*) from samples where box_long is not null"
            )
            .await,
            Cell::Integer(0),
            "a rule the old rows were not judged by is unknown in them, not false"
        );
        // The views of the new schema: 2 films x 2 seeds of one point each.
        check_means(&store, 2, 2).await;
        // And the migrated store goes on working: its campaign runs (nothing is left to do).
        let s = run(&store, &RunOptions::new(None)).await;
        assert_eq!((s.done, s.failed), (0, 0));
    });
}

/// Seeds pool into one point; restitution and boundary do not: planning a campaign again with
/// restitution 0.95 makes new points beside the old ones. Its end is the campaign's: planned
/// again to 1.6 t0, the jobs planned to 1.5 t0 are the same jobs, run to 1.6 t0.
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
            plan(&store, &f).await;
        }
        let s = run(&store, &RunOptions::new(None)).await;
        assert_eq!((s.done, s.failed), (9, 0));
        check_means(&store, 3, 3).await;
        let ends = rows(
            &store,
            "select distinct t_end_t0 from exponents where restitution = 1.0 and boundary = 'walls'",
        )
        .await;
        assert_eq!(ends, vec![vec![Cell::Real(1.6)]]);
    });
}

async fn scalar(store: &Store, sql: &str) -> Cell {
    rows(store, sql).await.remove(0).remove(0)
}

/// `sweep merge` of a shard when the main database and the shard each hold part of the work:
/// a job done in both keeps the main row; a job done only in the shard becomes done with its
/// attempts and CPU summed; of two checkpoints the furthest wins; fits come only from jobs done
/// in the shard; merging again adds nothing.
#[test]
fn merging_a_shard_that_holds_part_of_the_work() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("main.sqlite");
    let f = dir.path().join("g.toml");
    std::fs::write(
        &f,
        "name = \"g\"\n[grid]\nfilm = \"thin\"\nphi = \"3.9%\"\nn = 150\nseed = [1, 2, 3, 4]\n[run]\nt_end_t0 = 1.2\n",
    )
    .unwrap();
    rt().block_on(async {
        let store = open(&db, true).await.unwrap();
        plan(&store, &f).await;
        let opts = super::util::one_task_dry_run("g", &dir.path().join("shards"));
        let sub = exec::submit::submit(&store, &db, &opts, &DryRun).await.unwrap();
        assert_eq!((sub.jobs, sub.tasks, sub.job_id.as_deref()), (4, 1, None));
        let shard_path = sub.dir.join("task-0.sqlite");
        let shard = open(&shard_path, false).await.unwrap();
        let s = run(&shard, &RunOptions::new(None)).await;
        assert_eq!(s.done, 4);
        shard.close().await;
        let ids: Vec<String> = rows(&store, "select job_id from jobs order by job_id")
            .await
            .into_iter()
            .map(|r| match &r[0] {
                Cell::Text(t) => t.clone(),
                c => panic!("{c:?}"),
            })
            .collect();
        let (j1, j2, j3, j4) = (&ids[0], &ids[1], &ids[2], &ids[3]);
        // The shard: j3 and j4 unfinished again, with checkpoints at samples 40 and 10 (j3 keeps
        // the fits of its finished run, which must not come over).
        execute(&shard_path, &format!(
            "update jobs set state = 'pending' where job_id in ('{j3}', '{j4}');
             insert into checkpoints values ('{j3}', 40, x'0303', 'shard', {}), ('{j4}', 10, x'0404', 'shard', {});",
            crc(&[3, 3]), crc(&[4, 4])
        )).await;
        // The main database: j1 done here too (run again from its row: same results), j2 with an
        // earlier attempt of 5 CPU-s, checkpoints of j3 at sample 20 and of j4 at 30.
        execute(&db, &format!("update jobs set state = 'failed' where job_id != '{j1}'")).await;
        let s = run(&store, &RunOptions::new(None)).await;
        assert_eq!(s.done, 1);
        execute(&db, &format!(
            "update jobs set state = 'pending', error = null where job_id != '{j1}';
             update jobs set attempts = 1, cpu_seconds = 5.0 where job_id = '{j2}';
             insert into checkpoints values ('{j3}', 20, x'3333', 'main', {}), ('{j4}', 30, x'4444', 'main', {});",
            crc(&[0x33, 0x33]), crc(&[0x44, 0x44])
        )).await;
        let j1_before = rows(&store, &format!("select attempts, cpu_seconds, events, finished_at from jobs where job_id = '{j1}'")).await;
        let fits_before = rows(&store, "select * from fits order by job_id, name").await;
        let shard_ro = open_read_only(&shard_path).await.unwrap();
        let shard_j2 = rows(&shard_ro, &format!("select attempts, cpu_seconds from jobs where job_id = '{j2}'")).await;
        shard_ro.close().await;

        let merged = exec::merge::merge_all(&store, std::slice::from_ref(&shard_path)).await.unwrap();
        let counts = merged[0].1;
        assert_eq!(counts.jobs_done, 1, "only j2 is newly done: {counts:?}");
        assert_eq!(counts.checkpoints, 1, "only j3's checkpoint is further: {counts:?}");
        // j1, done in both: the main row is untouched.
        assert_eq!(
            rows(&store, &format!("select attempts, cpu_seconds, events, finished_at from jobs where job_id = '{j1}'")).await,
            j1_before
        );
        // j2: done, attempts and CPU summed.
        let want_cpu = 5.0 + real(&shard_j2[0][1]).unwrap();
        let got = rows(&store, &format!("select state, attempts, cpu_seconds from jobs where job_id = '{j2}'")).await;
        assert_eq!(got[0][0], Cell::Text("done".into()));
        assert_eq!(real(&got[0][1]).unwrap(), 1.0 + real(&shard_j2[0][0]).unwrap());
        assert!((real(&got[0][2]).unwrap() - want_cpu).abs() < 1e-9, "{got:?} against {want_cpu}");
        // The furthest checkpoint wins, with its own checksum: j3's from the shard, j4's from here.
        assert_eq!(
            rows(&store, "select job_id, next_sample, state, crc32c from checkpoints order by job_id").await,
            vec![
                vec![Cell::Text(j3.clone()), Cell::Integer(40), Cell::Blob(vec![3, 3]), Cell::Integer(crc(&[3, 3]))],
                vec![Cell::Text(j4.clone()), Cell::Integer(30), Cell::Blob(vec![0x44, 0x44]), Cell::Integer(crc(&[0x44, 0x44]))],
            ]
        );
        // Fits: j2's came over; none of j3 or j4 (not done in the shard); j1's stayed.
        let fits_after = rows(&store, "select * from fits order by job_id, name").await;
        let of = |fits: &[Vec<Cell>], j: &str| fits.iter().filter(|r| r[0] == Cell::Text(j.to_string())).count();
        assert_eq!((of(&fits_before, j2), of(&fits_after, j2)), (0, 11));
        assert_eq!(of(&fits_after, j3) + of(&fits_after, j4), 0);
        assert_eq!(of(&fits_after, j1), of(&fits_before, j1));
        // Merging again adds nothing.
        let all = |s: &Store| {
            let s = s.clone();
            async move {
                let mut v = rows(&s, "select * from jobs order by job_id").await;
                v.extend(rows(&s, "select * from fits order by job_id, name").await);
                v.extend(rows(&s, "select count(*) from samples").await);
                v.extend(rows(&s, "select job_id, next_sample from checkpoints order by job_id").await);
                v
            }
        };
        let once = all(&store).await;
        let again = exec::merge::merge_all(&store, std::slice::from_ref(&shard_path)).await.unwrap();
        assert_eq!(again[0].1, sweep::store::MergeCounts::default());
        assert_eq!(all(&store).await, once);
        assert_eq!(scalar(&store, "select count(*) from merges").await, Cell::Integer(2));
    });
}

/// A database made by sweep 0.1.0 (schema 6; `tests/fixtures/release-0.1.0.sqlite` holds the
/// campaign of `release-0.1.0.toml`, 4 jobs done, and that of `release-0.1.0-partial.toml`, one
/// job stopped at a checkpoint) migrates to the ids of today, keeping every result: planning
/// its file again adds, extends and refits nothing, the stopped job continues from its old
/// checkpoint to the results of a direct run, and the finished jobs, which kept no end state,
/// are reported as not extendable.
#[test]
fn a_database_of_release_0_1_0_migrates_and_its_campaigns_go_on() {
    let dir = tempfile::tempdir().unwrap();
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let db = dir.path().join("old.sqlite");
    std::fs::copy(fixtures.join("release-0.1.0.sqlite"), &db).unwrap();
    let release = fixtures.join("release-0.1.0.toml");
    let partial = fixtures.join("release-0.1.0-partial.toml");
    let by_point = "select j.film, j.seed, s.idx, s.t, s.temperature, s.n_clusters, s.events
                    from samples s join jobs j using (job_id) order by 1, 2, 3";
    let fits =
        "select j.film, j.seed, f.name, f.value, f.stderr from fits f join jobs j using (job_id)
                order by 1, 2, 3";
    rt().block_on(async {
        let old = open_read_only(&db).await.unwrap();
        assert_eq!(old.schema_version().await.unwrap(), 6);
        let (samples, fitted) = (rows(&old, by_point).await, rows(&old, fits).await);
        assert!(samples.len() > 300 && fitted.len() >= 40);
        let old_ids = rows(&old, "select job_id from jobs order by job_id").await;
        old.close().await;

        let store = exec::open_store(&db, false).await.unwrap();
        assert_eq!(store.schema_version().await.unwrap(), 9);
        // Each job has the id of today of its spec, and had that spec's legacy id.
        let mut want = vec![];
        let mut legacy = vec![];
        for f in [&release, &partial] {
            for j in exec::plan::load(f).unwrap().jobs {
                want.push(vec![Cell::Text(j.id())]);
                legacy.push(vec![Cell::Text(j.legacy_id())]);
            }
        }
        want.sort_by_key(|r| format!("{r:?}"));
        legacy.sort_by_key(|r| format!("{r:?}"));
        assert_eq!(
            rows(&store, "select job_id from jobs order by job_id").await,
            want
        );
        assert_eq!(old_ids, legacy);
        assert_eq!(rows(&store, by_point).await, samples, "every sample kept");
        assert_eq!(rows(&store, fits).await, fitted, "every fit kept");
        check_means(&store, 2, 2).await;

        let c = exec::plan::load(&release).unwrap();
        let p = exec::plan::plan(&store, &c).await.unwrap();
        assert_eq!(
            (p.counts.new, p.extended, p.refitted, p.not_extendable.len()),
            (0, 0, 0, 0),
            "{p:?}"
        );
        // The stopped job continues from the checkpoint 0.1.0 wrote.
        let s = run(&store, &RunOptions::new(None)).await;
        assert_eq!((s.done, s.failed, s.resumed), (1, 0, 1));
        let damage = rows(&store, "select count(*) from damage").await;
        assert_eq!(
            damage,
            vec![vec![Cell::Integer(0)]],
            "the old checkpoint was trusted"
        );
        let direct = open(&dir.path().join("direct.sqlite"), true).await.unwrap();
        plan(&direct, &partial).await;
        run(&direct, &RunOptions::new(None)).await;
        let one = |columns: &str| {
            format!(
                "select {columns} from samples s join campaign_jobs cj using (job_id)
                 where cj.campaign = 'partial' order by idx"
            )
        };
        let all_but_box_long = "s.job_id, s.idx, s.t, s.t_over_t0, s.temperature, s.t_trans,
            s.t_rot, s.t_int, s.f_trans, s.f_rot, s.f_int, s.n_clusters, s.mean_mass,
            s.largest_mass, s.largest_fraction, s.spanning, s.coordination,
            s.coordination_largest, s.events, s.core_collisions, s.bond_formations, s.captures,
            s.ruptures, s.dc_reflections, s.wall_hits, s.cell_crossings, s.list_exits";
        assert_eq!(
            rows(&store, &one(all_but_box_long)).await,
            rows(&direct, &one(all_but_box_long)).await
        );
        // The samples before 0.1.0's checkpoint were not judged box-long; those after it are,
        // as in the direct run.
        let judged = rows(&store, &one("s.box_long is not null")).await;
        let from = judged
            .iter()
            .position(|r| r[0] == Cell::Integer(1))
            .unwrap();
        assert!(from > 0 && judged[from..].iter().all(|r| r[0] == Cell::Integer(1)));
        let both = rows(&store, &one("s.box_long")).await;
        assert_eq!(
            both[from..],
            rows(&direct, &one("s.box_long")).await[from..]
        );
        let q = "select name, value from exponents e join fits using (job_id)
                 where e.campaign = 'partial' and name <> 't_c_long' order by name";
        assert_eq!(rows(&store, q).await, rows(&direct, q).await);
        let q = "select f.reason from exponents e join fits f using (job_id)
                 where e.campaign = 'partial' and f.name = 't_c_long'";
        assert_eq!(
            rows(&store, q).await,
            vec![vec![Cell::Text(
                "box length not recorded from sample 0 on (stored before it was kept)".into()
            )]]
        );
        // Finished by 0.1.0, the jobs kept no end state: a later end cannot extend them.
        let longer = dir.path().join("longer.toml");
        let text = std::fs::read_to_string(&release).unwrap();
        std::fs::write(&longer, text.replace("t_end_t0 = 1.6", "t_end_t0 = 3.2")).unwrap();
        let c = exec::plan::load(&longer).unwrap();
        let p = exec::plan::plan(&store, &c).await.unwrap();
        assert_eq!((p.extended, p.not_extendable.len()), (0, 4), "{p:?}");
    });
}

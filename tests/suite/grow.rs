//! Campaigns that grow: a later end continues the stored jobs from their end states, a changed
//! fit window refits the stored samples, and in both cases the results are those of a campaign
//! planned that way from the start, bit for bit.

use super::util::{DryRun, execute, plan, rows, rt, run};
use std::path::{Path, PathBuf};
use sweep::analysis::schedule::SAME_TIME;
use sweep::exec::{self, RunOptions, plan::Planned};
use sweep::store::{Cell, Store, open};

fn sweep_file(dir: &Path, name: &str, film: &str, t_end: f64, extra: &str) -> PathBuf {
    let f = dir.join(format!("{name}-{t_end}-{}.toml", extra.len()));
    std::fs::write(
        &f,
        format!(
            "name = \"{name}\"\n[grid]\nfilm = {film}\nphi = \"3.9%\"\nn = 200\nseed = [1, 2]\n\
             [run]\nt_end_t0 = {t_end}\nsnapshots_t0 = {frames}\n{extra}\n",
            frames = if t_end >= 2.5 { "[1.0, 2.5]" } else { "[1.0]" }
        ),
    )
    .unwrap();
    f
}

async fn planned(store: &Store, file: &Path) -> Planned {
    let c = exec::plan::load(file).unwrap();
    exec::plan::plan(store, &c).await.unwrap()
}

/// What a campaign stores and shows, in a form to compare between databases: its jobs, the
/// samples and frames it sees, its own fits and the exponents view.
async fn seen(store: &Store, campaign: &str) -> Vec<Vec<Cell>> {
    let mut out = vec![];
    let jobs: Vec<_> = store
        .campaign_jobs(campaign)
        .await
        .unwrap()
        .into_iter()
        .map(|j| (j.job_id, j.state, j.t_end_t0))
        .collect();
    out.push(vec![Cell::Text(format!("{jobs:?}"))]);
    for q in [
        "select * from exponents where campaign = '{c}' order by job_id",
        "select * from exponents_mean where campaign = '{c}'",
    ] {
        out.extend(rows(store, &q.replace("{c}", campaign)).await);
    }
    let samples = store.campaign_samples(campaign, SAME_TIME).await.unwrap();
    out.push(vec![Cell::Text(format!("{samples:?}"))]);
    for kind in ["mass", "gyration", "box_counts", "partial_clusters"] {
        let d = store
            .campaign_distributions(campaign, kind, 0.0, f64::INFINITY, SAME_TIME)
            .await
            .unwrap();
        out.push(vec![Cell::Text(format!("{kind}: {d:?}"))]);
    }
    // Frames by job and time (where a frame is stored is the store's business) with their bytes.
    for (job, idx, t, n) in store.campaign_frames(campaign, SAME_TIME).await.unwrap() {
        let bytes = store.frame(&job, idx).await.unwrap().unwrap();
        out.push(vec![
            Cell::Text(job),
            Cell::Real(t),
            Cell::Integer(n),
            Cell::Integer(crc32c::crc32c(&bytes) as i64),
        ]);
    }
    out
}

/// The export's samples and distributions of `campaign` are the campaign's own view of them,
/// row for row (the export joins the view's places to the rows itself; the reads here take the
/// view whole from SQLite).
async fn export_is_the_view(store: &Store, campaign: &str) {
    use sweep::store::{Table, Value};
    let mut exported = vec![];
    store
        .export_rows::<sweep::store::StoreError>(Table::Samples, campaign, SAME_TIME, |r| {
            let mut v = vec![];
            for x in r {
                v.push(match *x {
                    Value::Text(s) => s.to_string(),
                    Value::Integer(i) => format!("{i}"),
                    Value::Real(x) => format!("{:x}", x.to_bits()),
                    Value::Null => "null".into(),
                });
            }
            exported.push(v.join(" "));
            Ok(())
        })
        .await
        .unwrap();
    let viewed: Vec<String> = store
        .campaign_samples(campaign, SAME_TIME)
        .await
        .unwrap()
        .into_iter()
        .map(|(job, s)| {
            let mut v = vec![job, s.idx.to_string()];
            for x in [s.t, s.t_over_t0, s.temperature, s.t_trans, s.t_rot, s.t_int] {
                v.push(format!("{:x}", x.to_bits()));
            }
            for i in [s.f_trans, s.f_rot, s.f_int, s.n_clusters] {
                v.push(i.to_string());
            }
            v.push(format!("{:x}", s.mean_mass.to_bits()));
            v.push(s.largest_mass.to_string());
            v.push(format!("{:x}", s.largest_fraction.to_bits()));
            v.push(i64::from(s.spanning).to_string());
            v.push(
                s.box_long
                    .map_or("null".into(), |b| i64::from(b).to_string()),
            );
            v.push(format!("{:x}", s.coordination.to_bits()));
            v.push(format!("{:x}", s.coordination_largest.to_bits()));
            v.extend(s.counters.iter().map(|c| c.to_string()));
            v.join(" ")
        })
        .collect();
    assert!(!viewed.is_empty(), "{campaign}");
    assert_eq!(exported, viewed, "{campaign}: samples");
    // Distributions: (job, idx, kind, data) in the export's order; the view's reads give a
    // final state's kind at the campaign's last sample as a per-job row (-1).
    let mut exported = vec![];
    store
        .export_rows::<sweep::store::StoreError>(Table::Distributions, campaign, SAME_TIME, |r| {
            let (Value::Text(job), Value::Integer(idx), Value::Text(kind), Value::Text(data)) =
                (r[0], r[1], r[3], r[4])
            else {
                panic!("{r:?}")
            };
            exported.push((job.to_string(), idx, kind.to_string(), data.to_string()));
            Ok(())
        })
        .await
        .unwrap();
    let kinds: std::collections::BTreeSet<String> =
        exported.iter().map(|(_, _, k, _)| k.clone()).collect();
    assert!(
        kinds.contains("mass") && kinds.contains("box_counts"),
        "{kinds:?}"
    );
    for kind in &kinds {
        let final_kind = kind == "box_counts" || kind == "partial_clusters";
        let mut mine: Vec<(String, i64, String)> = exported
            .iter()
            .filter(|(_, _, k, _)| k == kind)
            .map(|(j, i, _, d)| (j.clone(), if final_kind { -1 } else { *i }, d.clone()))
            .collect();
        let mut theirs = store
            .campaign_distributions(campaign, kind, f64::NEG_INFINITY, f64::INFINITY, SAME_TIME)
            .await
            .unwrap();
        mine.sort();
        theirs.sort();
        assert_eq!(mine, theirs, "{campaign}: {kind}");
    }
}

/// Equal row for row, naming the first row that differs.
fn same(a: &[Vec<Cell>], b: &[Vec<Cell>], what: &str) {
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert_eq!(x, y, "{what}: row {k}");
    }
    assert_eq!(a.len(), b.len(), "{what}");
}

fn count(store_rows: &[Vec<Cell>]) -> i64 {
    match store_rows[0][0] {
        Cell::Integer(i) => i,
        ref c => panic!("{c:?}"),
    }
}

/// A campaign run to 1.6 t0, then its file planned and run to 3.2 t0: the same jobs, continued
/// from their end states (only the events after 1.6 t0 are simulated), and what the campaign
/// stores and shows is that of a second database run straight to 3.2 t0. Both films; and an
/// end off the sample schedule (1.63 t0, whose own last sample the longer run does not have).
#[test]
fn a_longer_end_extends_the_stored_jobs_and_equals_a_direct_run() {
    let dir = tempfile::tempdir().unwrap();
    rt().block_on(async {
        for (films, first_end) in [("[\"thin\", \"thick\"]", 1.6), ("\"thin\"", 1.63)] {
            let short = sweep_file(dir.path(), "g", films, first_end, "");
            let long = sweep_file(dir.path(), "g", films, 3.2, "");
            let tag = format!("{films} from {first_end}");
            let grown = open(&dir.path().join(format!("grown-{first_end}.sqlite")), true)
                .await
                .unwrap();
            plan(&grown, &short).await;
            let first = run(&grown, &RunOptions::new(None)).await;
            let ids = rows(&grown, "select job_id from jobs order by job_id").await;
            let p = planned(&grown, &long).await;
            assert_eq!((p.counts.new, p.extended), (0, ids.len()), "{tag}: {p:?}");
            let waiting = rows(
                &grown,
                "select count(*) from jobs j join end_states e using (job_id) where j.state = 'pending'",
            )
            .await;
            assert_eq!(count(&waiting), ids.len() as i64, "{tag}");
            let more = run(&grown, &RunOptions::new(None)).await;
            assert_eq!(more.done as usize, ids.len(), "{tag}");
            assert_eq!(
                rows(&grown, "select job_id from jobs order by job_id").await,
                ids,
                "{tag}: the same jobs"
            );

            let direct = open(&dir.path().join(format!("direct-{first_end}.sqlite")), true)
                .await
                .unwrap();
            plan(&direct, &long).await;
            let straight = run(&direct, &RunOptions::new(None)).await;
            // Only the later part was simulated: exactly the direct run's events less those
            // of the first run, and well under the direct run's.
            assert_eq!(first.events + more.events, straight.events, "{tag}");
            assert!(
                (more.events as f64) < 0.8 * straight.events as f64,
                "{tag}: {} of {}",
                more.events,
                straight.events
            );
            same(&seen(&grown, "g").await, &seen(&direct, "g").await, &tag);
            export_is_the_view(&grown, "g").await;
            // The stored samples are those of the direct run, but for the first end's own
            // sample where it is no sample of the schedule: kept aside (negative index).
            let stored = "select * from samples where idx >= 0 order by job_id, idx";
            assert_eq!(
                rows(&grown, stored).await,
                rows(&direct, stored).await,
                "{tag}"
            );
            let aside = count(&rows(&grown, "select count(*) from samples where idx < 0").await);
            assert_eq!(aside, if first_end == 1.6 { 0 } else { ids.len() as i64 }, "{tag}");
            grown.close().await;
            direct.close().await;
        }
    });
}

/// A damaged frame of a job waiting to be extended: `doctor --repair` deletes it and drops the
/// job's end state, so that the next run goes from t = 0 and writes the frame again (resumed from
/// the end state, it would never reach it). The campaign then sees what a direct run stores,
/// and the doctor finds nothing.
#[test]
fn a_damaged_frame_of_a_job_waiting_to_be_extended_is_written_again() {
    let dir = tempfile::tempdir().unwrap();
    rt().block_on(async {
        let short = sweep_file(dir.path(), "g", "\"thin\"", 1.6, "");
        let long = sweep_file(dir.path(), "g", "\"thin\"", 3.2, "");
        let path = dir.path().join("grown.sqlite");
        let grown = open(&path, true).await.unwrap();
        plan(&grown, &short).await;
        run(&grown, &RunOptions::new(None)).await;
        planned(&grown, &long).await;
        // One byte of the first frame of the first job.
        let first = rows(
            &grown,
            "select job_id, idx, frame from snapshots where idx >= 0 order by job_id, idx limit 1",
        )
        .await;
        let [Cell::Text(job), Cell::Integer(idx), Cell::Blob(frame)] = &first[0][..] else {
            panic!("{first:?}")
        };
        let mut frame = frame.clone();
        frame[100] ^= 0x10;
        let hex: String = frame.iter().map(|x| format!("{x:02x}")).collect();
        execute(
            &path,
            &format!(
                "update snapshots set frame = x'{hex}' where job_id = '{job}' and idx = {idx}"
            ),
        )
        .await;
        let hour = std::time::Duration::from_secs(3600);
        let d = exec::doctor::doctor(&grown, hour, true).await.unwrap();
        assert_eq!(d.problems.len(), 1, "{:?}", d.problems);
        assert_eq!(d.mended, d.problems, "the frame of a pending job is mended");
        let waiting = rows(
            &grown,
            &format!("select count(*) from end_states where job_id = '{job}'"),
        )
        .await;
        assert_eq!(count(&waiting), 0, "the end state of {job} is dropped");
        run(&grown, &RunOptions::new(None)).await;
        let d = exec::doctor::doctor(&grown, hour, false).await.unwrap();
        assert!(d.problems.is_empty(), "{:?}", d.problems);

        let direct = open(&dir.path().join("direct.sqlite"), true).await.unwrap();
        plan(&direct, &long).await;
        run(&direct, &RunOptions::new(None)).await;
        same(
            &seen(&grown, "g").await,
            &seen(&direct, "g").await,
            "repaired",
        );
        grown.close().await;
        direct.close().await;
    });
}

/// Two campaigns share jobs with different ends: the shorter sees the samples up to its own
/// end, with its own fits, also after the longer one extended the jobs past it; its results are
/// those of a database that ran it alone.
#[test]
fn a_campaign_with_an_earlier_end_keeps_its_own_view_of_shared_jobs() {
    let dir = tempfile::tempdir().unwrap();
    rt().block_on(async {
        let short = sweep_file(dir.path(), "short", "\"thick\"", 1.63, "");
        let long = sweep_file(dir.path(), "long", "\"thick\"", 3.2, "");
        let alone = open(&dir.path().join("alone.sqlite"), true).await.unwrap();
        plan(&alone, &short).await;
        run(&alone, &RunOptions::new(None)).await;
        let both = open(&dir.path().join("both.sqlite"), true).await.unwrap();
        plan(&both, &short).await;
        run(&both, &RunOptions::new(None)).await;
        let p = planned(&both, &long).await;
        assert_eq!((p.counts.new, p.counts.shared, p.extended), (2, 2, 2), "{p:?}");
        // While the jobs wait to be extended, the short campaign still shows them done.
        let alone_seen = seen(&alone, "short").await;
        same(&seen(&both, "short").await, &alone_seen, "waiting");
        run(&both, &RunOptions::new(None)).await;
        same(&seen(&both, "short").await, &alone_seen, "extended");
        for c in ["short", "long"] {
            export_is_the_view(&both, c).await;
        }
        // A third campaign planned later with the short end simulates nothing and sees the
        // same (its end sample was kept aside when the jobs were extended).
        let again = sweep_file(dir.path(), "again", "\"thick\"", 1.63, "");
        let p = planned(&both, &again).await;
        assert_eq!((p.counts.new, p.counts.shared, p.extended), (2, 2, 0), "{p:?}");
        let s = run(&both, &RunOptions::new(None)).await;
        assert_eq!(s.done + s.events, 0);
        let fits = |c: &str| format!("select t0, gamma, d_f, xi, t_c from exponents where campaign = '{c}' order by job_id");
        assert_eq!(rows(&both, &fits("again")).await, rows(&alone, &fits("short")).await);
    });
}

/// A campaign's t0 window changed: planning refits the stored samples (no job is simulated),
/// the t0 fits change and nothing else does; planned back, the old fits return.
#[test]
fn a_changed_window_refits_and_simulates_nothing() {
    let dir = tempfile::tempdir().unwrap();
    rt().block_on(async {
        let before = sweep_file(dir.path(), "w", "[\"thin\", \"thick\"]", 1.6, "");
        let after = sweep_file(
            dir.path(),
            "w",
            "[\"thin\", \"thick\"]",
            1.6,
            "[run.windows]\nt0_min_temperature = 15.0",
        );
        let store = open(&dir.path().join("w.sqlite"), true).await.unwrap();
        plan(&store, &before).await;
        run(&store, &RunOptions::new(None)).await;
        let fits = "select job_id, name, value, stderr, window_lo, window_hi, points, rms, reason
                    from fits f join campaign_jobs cj using (job_id)
                    where f.config_id = cj.config_id order by job_id, name";
        let untouched = [
            "select * from samples order by job_id, idx",
            "select job_id, idx, kind, data from distributions order by job_id, idx, kind",
            "select job_id, idx, t, frame from snapshots order by job_id, idx",
            "select job_id, events, cpu_seconds, finished_at from jobs order by job_id",
        ];
        let mut kept = vec![];
        for q in untouched {
            kept.push(rows(&store, q).await);
        }
        let old = rows(&store, fits).await;
        let p = planned(&store, &after).await;
        assert_eq!((p.counts.new, p.extended, p.refitted), (0, 0, 4), "{p:?}");
        let s = run(&store, &RunOptions::new(None)).await;
        assert_eq!((s.done, s.events), (0, 0), "nothing is simulated");
        let new = rows(&store, fits).await;
        assert_eq!(old.len(), new.len());
        let mut changed = std::collections::BTreeSet::new();
        for (a, b) in old.iter().zip(&new) {
            if a != b {
                changed.insert(format!("{:?}", a[1]));
            }
        }
        assert!(changed.contains("Text(\"t0\")"), "{changed:?}");
        assert!(
            changed.iter().all(|n| n == "Text(\"t0\")" || n == "Text(\"gamma\")"),
            "only the fits that use the t0 window change (gamma is fitted from the t0 fit): {changed:?}"
        );
        for (q, k) in untouched.iter().zip(&kept) {
            assert_eq!(&rows(&store, q).await, k, "{q}");
        }
        // Planned back, the fits of the first windows are the campaign's again, unchanged.
        let p = planned(&store, &before).await;
        assert_eq!(p.refitted, 0, "the first windows' fits are still stored");
        assert_eq!(rows(&store, fits).await, old);
    });
}

/// The commands of a growing campaign: `plan --dry-run` says what it would extend and what that
/// costs, `status` shows the jobs waiting to be extended, `gc --end-states` drops the end states
/// and says what it freed, after which planning the longer file warns that the jobs cannot be
/// extended, and `--rerun-from-start` runs them again from t = 0 to the results of a direct run.
#[test]
fn gc_end_states_frees_them_and_a_later_end_then_runs_again_only_on_request() {
    use super::campaign::{ok, scalar, stderr, sweep};
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("c.sqlite");
    let short = sweep_file(dir.path(), "c", "[\"thin\", \"thick\"]", 1.6, "");
    let long = sweep_file(dir.path(), "c", "[\"thin\", \"thick\"]", 3.2, "");
    ok(sweep(&db).arg("run").arg(&short));
    let dry = ok(sweep(&db).args(["plan", "--dry-run"]).arg(&long));
    let text = String::from_utf8_lossy(&dry.stdout).to_string();
    assert!(text.contains("0 new, 4 to extend, 0 to refit"), "{text}");
    assert!(text.contains("  extend   thin "), "{text}");
    let e = stderr(&ok(sweep(&db).arg("plan").arg(&long)));
    assert!(e.contains("4 finished jobs to be extended"), "{e}");
    let status = String::from_utf8_lossy(&ok(sweep(&db).arg("status")).stdout).to_string();
    assert!(status.contains("4 waiting to be extended"), "{status}");
    ok(sweep(&db).arg("run"));
    let bytes: u64 = scalar(&db, "select sum(length(state)) from end_states")
        .parse()
        .unwrap();
    assert!(bytes > 4 * 200 * 50, "{bytes}");
    let e = stderr(&ok(sweep(&db).args(["gc", "--end-states"])));
    let mib = format!("({:.2} MiB)", bytes as f64 / 1048576.0);
    assert!(e.contains(&format!("dropped 4 end states {mib}")), "{e}");
    assert_eq!(scalar(&db, "select count(*) from end_states"), "0");
    // A later end: refused to extend (with the way out), then run again from t = 0 on request.
    let longer = sweep_file(dir.path(), "c", "[\"thin\", \"thick\"]", 4.0, "");
    let e = stderr(&ok(sweep(&db).arg("plan").arg(&longer)));
    assert!(
        e.contains("warning: 4 finished jobs cannot be extended")
            && e.contains("--rerun-from-start"),
        "{e}"
    );
    assert_eq!(
        scalar(&db, "select count(*) from jobs where state = 'done'"),
        "4"
    );
    let e = stderr(&ok(sweep(&db)
        .args(["plan", "--rerun-from-start"])
        .arg(&longer)));
    assert!(e.contains("4 jobs to be run again from t = 0"), "{e}");
    ok(sweep(&db).arg("run"));
    let direct = dir.path().join("d.sqlite");
    ok(sweep(&direct).arg("run").arg(&longer));
    let q = "select job_id, idx, t, temperature, events from samples where idx >= 0 order by 1, 2";
    assert_eq!(scalar_all(&db, q), scalar_all(&direct, q));
    let q = "select job_id, t0, gamma, d_f, xi from exponents order by 1";
    assert_eq!(scalar_all(&db, q), scalar_all(&direct, q));
}

fn scalar_all(db: &Path, sql: &str) -> String {
    super::campaign::csv(db, sql)
}

/// Extending on a cluster: the jobs waiting to be extended go to a shard with their end states,
/// run there, and merging brings back the longer run (its samples, fits and end state): the
/// campaign then equals a direct run to the later end.
#[test]
fn an_extension_runs_on_a_shard_and_merging_keeps_the_longer_run() {
    let dir = tempfile::tempdir().unwrap();
    rt().block_on(async {
        let short = sweep_file(dir.path(), "s", "[\"thin\", \"thick\"]", 1.6, "");
        let long = sweep_file(dir.path(), "s", "[\"thin\", \"thick\"]", 3.2, "");
        let db = dir.path().join("main.sqlite");
        let store = open(&db, true).await.unwrap();
        plan(&store, &short).await;
        run(&store, &RunOptions::new(None)).await;
        let p = planned(&store, &long).await;
        assert_eq!(p.extended, 4);
        let opts = super::util::one_task_dry_run("s", &dir.path().join("shards"));
        let sub = exec::submit::submit(&store, &db, &opts, &DryRun)
            .await
            .unwrap();
        assert_eq!((sub.jobs, sub.tasks), (4, 1));
        let shard_path = sub.dir.join("task-0.sqlite");
        let shard = open(&shard_path, false).await.unwrap();
        let first_end = rows(&shard, "select count(*) from checkpoints").await;
        assert_eq!(count(&first_end), 4, "the end states go to the shard");
        let s = run(&shard, &RunOptions::new(None)).await;
        assert_eq!((s.done, s.resumed), (4, 4));
        shard.close().await;
        exec::merge::merge_all(&store, std::slice::from_ref(&shard_path))
            .await
            .unwrap();
        let direct = open(&dir.path().join("direct.sqlite"), true).await.unwrap();
        plan(&direct, &long).await;
        run(&direct, &RunOptions::new(None)).await;
        same(
            &seen(&store, "s").await,
            &seen(&direct, "s").await,
            "merged",
        );
        let ends = "select job_id, t, next_sample, state from end_states order by job_id";
        assert_eq!(
            rows(&store, ends).await,
            rows(&direct, ends).await,
            "the longer end state"
        );
    });
}

/// A stopping temperature is the campaign's: jobs stopped cold for one campaign are extended
/// for another that has none, and the first still sees them up to its own first sample colder
/// than its stopping temperature, as a database that ran it alone (where they stopped there).
#[test]
fn a_stopping_temperature_is_the_campaigns_own() {
    let dir = tempfile::tempdir().unwrap();
    rt().block_on(async {
        let cold = sweep_file(
            dir.path(),
            "cold",
            "\"thick\"",
            3.2,
            "stop_temperature = 1.0",
        );
        let full = sweep_file(dir.path(), "full", "\"thick\"", 3.2, "");
        let alone = open(&dir.path().join("alone.sqlite"), true).await.unwrap();
        plan(&alone, &cold).await;
        run(&alone, &RunOptions::new(None)).await;
        let reached = rows(&alone, "select max(t_over_t0) from samples").await;
        assert!(
            matches!(reached[0][0], Cell::Real(t) if t < 1.5),
            "the jobs stop cold well before the end: {reached:?}"
        );
        let both = open(&dir.path().join("both.sqlite"), true).await.unwrap();
        plan(&both, &cold).await;
        run(&both, &RunOptions::new(None)).await;
        let p = planned(&both, &full).await;
        assert_eq!(p.extended, 2, "{p:?}");
        run(&both, &RunOptions::new(None)).await;
        let longer = rows(&both, "select max(t_over_t0) from samples").await;
        assert_eq!(longer, vec![vec![Cell::Real(3.2)]]);
        same(
            &seen(&both, "cold").await,
            &seen(&alone, "cold").await,
            "cold",
        );
        for c in ["cold", "full"] {
            export_is_the_view(&both, c).await;
        }
    });
}

/// A frame time asked for before where the jobs have run cannot be had by extending: planning
/// says so and leaves the jobs; with --rerun-for-snapshots they run again from t = 0, and then
/// hold the frame.
#[test]
fn a_frame_before_the_stored_end_is_had_only_by_running_again() {
    use super::campaign::{ok, scalar, stderr, sweep};
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("f.sqlite");
    let first = sweep_file(dir.path(), "f", "\"thin\"", 1.6, "");
    ok(sweep(&db).arg("run").arg(&first));
    let frames = |db: &Path| scalar(db, "select count(*) from snapshots");
    assert_eq!(frames(&db), "4", "1 t0 and the end, 2 jobs");
    let more = dir.path().join("more.toml");
    let text = std::fs::read_to_string(&first).unwrap();
    std::fs::write(
        &more,
        text.replace("snapshots_t0 = [1.0]", "snapshots_t0 = [0.5, 1.0]"),
    )
    .unwrap();
    let e = stderr(&ok(sweep(&db).arg("plan").arg(&more)));
    assert!(
        e.contains("warning: 2 frames are asked for at times that jobs have already run past")
            && e.contains("at 0.5 t0")
            && e.contains("--rerun-for-snapshots"),
        "{e}"
    );
    assert_eq!(
        scalar(&db, "select count(*) from jobs where state = 'done'"),
        "2"
    );
    let e = stderr(&ok(sweep(&db)
        .args(["plan", "--rerun-for-snapshots"])
        .arg(&more)));
    assert!(e.contains("2 jobs to be run again from t = 0"), "{e}");
    ok(sweep(&db).arg("run"));
    assert_eq!(frames(&db), "6");
    let direct = dir.path().join("d.sqlite");
    ok(sweep(&direct).arg("run").arg(&more));
    let q = "select job_id, idx, t, crc32c from snapshots order by 1, 2";
    assert_eq!(
        super::campaign::csv(&db, q),
        super::campaign::csv(&direct, q)
    );
}

/// A damaged end state is never continued: `sweep doctor` names it, and extending the job
/// starts it over from t = 0 (recorded as damage), to the results of a direct run all the same.
#[test]
fn a_damaged_end_state_is_found_and_never_continued() {
    use super::campaign::{ok, scalar, stderr, sweep};
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("e.sqlite");
    let short = sweep_file(dir.path(), "e", "\"thick\"", 1.6, "");
    let long = sweep_file(dir.path(), "e", "\"thick\"", 3.2, "");
    ok(sweep(&db).arg("run").arg(&short));
    let job = scalar(&db, "select job_id from jobs order by job_id limit 1");
    rt().block_on(super::util::execute(
        &db,
        &format!(
            "update end_states set state = substr(state, 1, 100) || x'ff' || substr(state, 102)
             where job_id = '{job}'"
        ),
    ));
    let out = sweep(&db).arg("doctor").output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), stderr(&out));
    assert!(
        text.contains(&format!("job {job}: the end state")) && text.contains("is damaged"),
        "{text}"
    );
    ok(sweep(&db).arg("plan").arg(&long));
    let e = stderr(&ok(sweep(&db).arg("run")));
    assert!(e.contains("damaged"), "{e}");
    assert_eq!(
        scalar(
            &db,
            &format!("select count(*) from damage where job_id = '{job}'")
        ),
        "1"
    );
    let direct = dir.path().join("d.sqlite");
    ok(sweep(&direct).arg("run").arg(&long));
    let q = "select job_id, idx, t, temperature, events from samples where idx >= 0 order by 1, 2";
    assert_eq!(
        super::campaign::csv(&db, q),
        super::campaign::csv(&direct, q)
    );
    let q = "select job_id, t0, gamma, d_f, xi from exponents order by 1";
    assert_eq!(
        super::campaign::csv(&db, q),
        super::campaign::csv(&direct, q)
    );
}

//! The campaign engine in-process, through `sweep::exec`: two engines on one store, a failed job
//! and its retry, a stop request and the resume from its checkpoint, `stop_after`. (Kills,
//! signals, bad files and the report go through the real binary in `campaign.rs`.)

use super::campaign::sweep_file;
use super::util::{execute, planned, rows, rt, run};
use std::time::Duration;
use sweep::exec::{self, Progress, RunOptions, StopToken};
use sweep::store::{Cell, Store, open};

fn options(workers: usize) -> RunOptions {
    RunOptions {
        workers,
        ..RunOptions::new(None)
    }
}

/// Everything a job stores that must be bit-identical between runs (floats compared as bits,
/// through `Cell`'s equality of the stored values).
async fn results(store: &Store) -> Vec<Vec<Cell>> {
    let mut all = vec![];
    for q in [
        "select * from samples order by job_id, idx",
        "select job_id, name, value, stderr, window_lo, window_hi, points, rms, reason from fits order by job_id, name",
        "select * from distributions order by job_id, idx, kind",
        "select job_id, idx, t, frame from snapshots order by job_id, idx",
        "select job_id, state, events from jobs order by job_id",
    ] {
        all.extend(rows(store, q).await);
    }
    all
}

#[test]
fn two_engines_on_one_store_run_every_job_once() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("s.sqlite");
    let f = sweep_file(dir.path(), "two", "[1, 2, 3]", 250, 1.2);
    rt().block_on(async {
        planned(&db, &f).await.close().await;
        // Two stores (two connection pools), as two processes would have.
        let (a, b) = (
            open(&db, false).await.unwrap(),
            open(&db, false).await.unwrap(),
        );
        let one = options(1);
        let (sa, sb) = tokio::join!(run(&a, &one), run(&b, &one));
        assert_eq!(sa.done + sb.done, 12, "{sa:?} {sb:?}");
        assert!(
            sa.done > 0 && sb.done > 0,
            "both engines worked: {sa:?} {sb:?}"
        );
        assert_eq!(sa.failed + sb.failed + sa.released + sb.released, 0);
        assert_eq!(
            rows(
                &a,
                "select state, count(*), sum(attempts) from jobs group by state"
            )
            .await,
            vec![vec![
                Cell::Text("done".into()),
                Cell::Integer(12),
                Cell::Integer(12)
            ]]
        );
        // A third run finds nothing to do.
        let s = run(&a, &options(2)).await;
        assert_eq!((s.done, s.events), (0, 0));
    });
}

#[test]
fn a_failed_job_is_marked_and_retried_and_the_others_go_on() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("s.sqlite");
    let f = sweep_file(dir.path(), "f", "[1]", 250, 1.0);
    rt().block_on(async {
        let store = planned(&db, &f).await;
        // Damage one job's stored parameters: it no longer matches its id.
        execute(
            &db,
            "update jobs set n = 251 where job_id = (select min(job_id) from jobs)",
        )
        .await;
        let mut seen = vec![];
        let s = exec::run_campaign(&store, &options(2), &StopToken::new(), &mut |p| {
            if let Progress::JobFailed { error, attempt, .. } = p {
                seen.push((attempt, error));
            }
        })
        .await
        .unwrap();
        assert_eq!((s.done, s.failed), (3, 1), "{s:?}");
        assert_eq!(seen.len(), 1);
        assert_eq!(seen[0].0, 1);
        assert!(
            seen[0].1.contains("changed after planning"),
            "{}",
            seen[0].1
        );
        let failed = rows(
            &store,
            "select attempts, error from jobs where state = 'failed'",
        )
        .await;
        assert_eq!(failed.len(), 1);
        assert_eq!(failed[0][0], Cell::Integer(1));
        assert!(matches!(&failed[0][1], Cell::Text(e) if e.contains("changed after planning")));
        // Without retry_failed nothing runs; with it, the repaired job does, on its 2nd attempt.
        execute(&db, "update jobs set n = 250").await;
        assert_eq!(run(&store, &options(2)).await.done, 0);
        let retry = RunOptions {
            retry_failed: true,
            ..options(2)
        };
        let s = run(&store, &retry).await;
        assert_eq!((s.done, s.failed), (1, 0), "{s:?}");
        assert_eq!(
            rows(
                &store,
                "select state, attempts from jobs where attempts = 2"
            )
            .await,
            vec![vec![Cell::Text("done".into()), Cell::Integer(2)]]
        );
    });
}

/// A stop request mid-run checkpoints and releases the running jobs; running again resumes
/// them from their checkpoints, and every stored result equals an uninterrupted run's, bit for
/// bit, for both films.
#[test]
fn a_stopped_campaign_resumes_from_its_checkpoints_to_identical_results() {
    let dir = tempfile::tempdir().unwrap();
    let f = sweep_file(dir.path(), "r", "[5]", 400, 2.0);
    let (straight, stopped) = (dir.path().join("a.sqlite"), dir.path().join("b.sqlite"));
    rt().block_on(async {
        let a = planned(&straight, &f).await;
        assert_eq!(run(&a, &options(2)).await.done, 4);

        let b = planned(&stopped, &f).await;
        let stop = StopToken::new();
        let o = RunOptions {
            checkpoint_every: Duration::from_millis(50),
            ..options(2)
        };
        // Stop as soon as a job is claimed: its worker sees the request within its first
        // chunk of events (a job here has many), checkpoints and releases it.
        let s = exec::run_campaign(&b, &o, &stop, &mut |p| {
            if matches!(p, Progress::Claimed { .. }) {
                stop.stop();
            }
        })
        .await
        .unwrap();
        assert!(
            s.interrupted() && (1..=2).contains(&s.released) && s.done < 4,
            "{s:?}"
        );
        let kept = rows(&b, "select count(*) from checkpoints").await;
        assert_eq!(kept, vec![vec![Cell::Integer(s.released as i64)]]);
        let mut resumed = 0;
        while {
            let s = run(&b, &options(2)).await;
            resumed += s.resumed;
            s.done > 0
        } {}
        assert!(
            resumed >= s.released,
            "{resumed} resumed of {} released",
            s.released
        );
        assert_eq!(
            rows(&b, "select count(*) from checkpoints").await,
            vec![vec![Cell::Integer(0)]]
        );
        assert_eq!(results(&a).await, results(&b).await);
    });
}

/// A checkpoint damaged on disk (one flipped bit, caught by its checksum; or cut short, in a row
/// without a checksum, caught when it is decoded) is never continued: the job starts over, the
/// damage is said and recorded, and the results are those of an uninterrupted run.
#[test]
fn a_damaged_checkpoint_is_never_continued() {
    let dir = tempfile::tempdir().unwrap();
    let f = sweep_file(dir.path(), "d", "[5]", 400, 2.0);
    let (straight, damaged) = (dir.path().join("a.sqlite"), dir.path().join("b.sqlite"));
    rt().block_on(async {
        let a = planned(&straight, &f).await;
        assert_eq!(run(&a, &options(2)).await.done, 4);
        let b = planned(&damaged, &f).await;
        let stop = StopToken::new();
        let o = RunOptions {
            checkpoint_every: Duration::from_millis(50),
            ..options(2)
        };
        exec::run_campaign(&b, &o, &stop, &mut |p| {
            if matches!(p, Progress::Claimed { .. }) {
                stop.stop();
            }
        })
        .await
        .unwrap();
        let kept = rows(&b, "select job_id, state from checkpoints order by job_id").await;
        assert!(!kept.is_empty(), "the stop left checkpoints");
        let hex = |b: &[u8]| b.iter().map(|x| format!("{x:02x}")).collect::<String>();
        let mut expect = vec![];
        for (k, row) in kept.iter().enumerate() {
            let (Cell::Text(job), Cell::Blob(bytes)) = (&row[0], &row[1]) else {
                panic!("{row:?}")
            };
            let mut bytes = bytes.clone();
            let sql = if k == 0 {
                let at = bytes.len() / 2;
                bytes[at] ^= 0x10;
                expect.push((job.clone(), "CRC-32C"));
                format!(
                    "update checkpoints set state = x'{}' where job_id = '{job}'",
                    hex(&bytes)
                )
            } else {
                bytes.truncate(bytes.len() - 9);
                expect.push((job.clone(), "truncated"));
                format!(
                    "update checkpoints set state = x'{}', crc32c = null where job_id = '{job}'",
                    hex(&bytes)
                )
            };
            execute(&damaged, &sql).await;
        }
        let mut said = vec![];
        while exec::run_campaign(&b, &options(2), &StopToken::new(), &mut |p| {
            if let Progress::StartedOver { job_id, error } = p {
                said.push((job_id, error));
            }
        })
        .await
        .unwrap()
        .done
            > 0
        {}
        said.sort();
        assert_eq!(said.len(), expect.len(), "{said:?}");
        for ((job, error), (want_job, want)) in said.iter().zip(&expect) {
            assert_eq!(job, want_job);
            assert!(
                error.contains(&format!("job {job}: the checkpoint")) && error.contains(want),
                "{error}"
            );
        }
        let recorded = rows(
            &b,
            "select job_id, found_by, what, action from damage order by job_id",
        )
        .await;
        assert_eq!(recorded.len(), expect.len(), "{recorded:?}");
        for (r, (job, _)) in recorded.iter().zip(&expect) {
            assert_eq!(r[0], Cell::Text(job.clone()));
            assert_eq!(
                r[1..3],
                [Cell::Text("run".into()), Cell::Text("checkpoint".into())]
            );
        }
        assert_eq!(
            rows(&b, "select count(*) from checkpoints").await,
            vec![vec![Cell::Integer(0)]]
        );
        assert_eq!(
            results(&a).await,
            results(&b).await,
            "the results of an uninterrupted run"
        );
    });
}

#[test]
fn stop_after_ends_a_run_with_the_work_checkpointed() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("s.sqlite");
    let f = dir.path().join("s.toml");
    std::fs::write(
        &f,
        "name = \"s\"\n[grid]\nfilm = \"thick\"\nphi = \"1.95%\"\nn = 400\nseed = [1, 2, 3]\n[run]\nt_end_t0 = 30\n",
    )
    .unwrap();
    rt().block_on(async {
        let store = planned(&db, &f).await;
        // A job runs for many seconds to 30 t0, so that the deadline comes first on any
        // machine.
        let o = RunOptions {
            stop_after: Some(Duration::from_millis(700)),
            ..options(1)
        };
        let mut said = None;
        let t = std::time::Instant::now();
        let s = exec::run_campaign(&store, &o, &StopToken::new(), &mut |p| {
            if let Progress::StopAfter { running } = p {
                said = Some(running);
            }
        })
        .await
        .unwrap();
        assert!(t.elapsed() < Duration::from_secs(20), "{:?}", t.elapsed());
        assert_eq!(said, Some(1));
        assert_eq!((s.done, s.released), (0, 1), "{s:?}");
        // One job was started and checkpointed; the other two were never claimed.
        assert_eq!(
            rows(
                &store,
                "select state, count(*), sum(attempts) from jobs group by state"
            )
            .await,
            vec![vec![
                Cell::Text("pending".into()),
                Cell::Integer(3),
                Cell::Integer(1)
            ]]
        );
        assert_eq!(
            rows(&store, "select count(*) from checkpoints").await,
            vec![vec![Cell::Integer(1)]]
        );
        // The work left counts only the simulated time the started job has left.
        let reached = match &rows(
            &store,
            "select t_over_t0 from samples order by idx desc limit 1",
        )
        .await[0][0]
        {
            Cell::Real(x) => *x,
            c => panic!("{c:?}"),
        };
        assert!(reached > 0.0 && reached < 30.0, "{reached}");
        let points = sweep::store::status(&store, "s").await.unwrap().points;
        assert_eq!(points.len(), 1, "{points:?}");
        assert_eq!(points[0].work, 3.0 * 400.0 * 30.0);
        let want = 3.0 * 400.0 * 30.0 - 400.0 * reached;
        assert!(
            (points[0].work_left - want).abs() < 1e-9 * want,
            "{} against {want}",
            points[0].work_left
        );
    });
}

#[test]
fn options_and_campaigns_that_cannot_run_are_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("s.sqlite");
    let f = sweep_file(dir.path(), "o", "[1]", 250, 1.0);
    rt().block_on(async {
        let store = planned(&db, &f).await;
        let bad = RunOptions {
            heartbeat: Duration::from_secs(200),
            ..options(1)
        };
        let e = exec::run_campaign(&store, &bad, &StopToken::new(), &mut |_| {})
            .await
            .unwrap_err();
        assert!(e.to_string().contains("heartbeat"), "{e}");
        let e = exec::run_campaign(
            &store,
            &RunOptions::new(Some("nope".into())),
            &StopToken::new(),
            &mut |_| {},
        )
        .await
        .unwrap_err();
        assert!(e.to_string().contains("no campaign named \"nope\""), "{e}");
        assert_eq!(
            rows(&store, "select count(*) from jobs where attempts > 0").await,
            vec![vec![Cell::Integer(0)]]
        );
    });
}

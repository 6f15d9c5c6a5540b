//! The store's tests, and the helpers that other modules' tests plan and fill stores with.

use super::*;

/// Job `id` of `n` grains, thin film, phi 0.02, to run config "c".
pub(crate) fn row(id: &str, n: u32) -> JobRow {
    JobRow {
        job_id: id.into(),
        config_id: "c".into(),
        film: "thin",
        phi: 0.02,
        n,
        d_c: 1.07,
        seed: 1,
        temperature0: 45.0,
        boundary: "walls",
        restitution: 1.0,
        t_end_t0: 2.0,
        t0_theory: 500.0,
    }
}

pub(crate) fn run() -> CampaignRun {
    CampaignRun {
        config_id: "c".into(),
        t_end_t0: 2.0,
        stop_temperature: None,
        threads: 1,
    }
}

/// Runs `body` on a new store (and its path) in a temporary directory, on a runtime of one
/// thread.
pub(crate) fn on_a_new_store<F: std::future::Future<Output = ()>>(
    body: impl FnOnce(Store, std::path::PathBuf) -> F,
) {
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.sqlite");
    rt.block_on(async {
        let s = open(&path, true).await.unwrap();
        body(s, path).await
    });
}

/// Plans the one job "a" of campaign "k".
async fn plan_one(s: &Store) {
    plan_a_as(s, "k", None).await
}

/// Plans the one job "a" as campaign `campaign` with `description`.
async fn plan_a_as(s: &Store, campaign: &str, description: Option<&str>) {
    let config = [("c".to_string(), "{\"t_end_t0\":2.0}".to_string())];
    s.plan(
        campaign,
        description,
        &config,
        &[row("a", 100)],
        &run(),
        &[],
        &provenance(),
    )
    .await
    .unwrap();
}

pub(crate) fn provenance() -> Provenance {
    Provenance {
        file: "f.toml".into(),
        file_text: "name = \"k\"".into(),
        sweep_version: "0".into(),
        git_commit: None,
        host: "h".into(),
    }
}

/// Gives job "a" a checkpoint (its bytes are not read here).
async fn put_checkpoint(s: &Store) {
    sqlx::query(
        "INSERT INTO checkpoints (job_id, next_sample, state, saved_at)
         VALUES ('a', 3, x'00', 'then')",
    )
    .execute(s.pool())
    .await
    .unwrap();
}

/// Plans `jobs` as campaign "k", to the one run config "c" (t_end_t0 2).
pub(crate) async fn plan_jobs(s: &Store, jobs: &[JobRow]) {
    let config = [("c".to_string(), "{\"t_end_t0\":2.0}".to_string())];
    s.plan("k", None, &config, jobs, &run(), &[], &provenance())
        .await
        .unwrap();
}

/// Saves job "a"'s checkpoint as the runner does (with its checksum): next sample 3, the
/// state [1, 2, 3].
async fn save_checkpoint(s: &Store) {
    s.apply(&[Write::Checkpoint {
        job_id: "a".into(),
        next_sample: 3,
        state: vec![1, 2, 3],
    }])
    .await
    .unwrap();
}

async fn checkpoints(s: &Store) -> i64 {
    sqlx::query_scalar("SELECT count(*) FROM checkpoints")
        .fetch_one(s.pool())
        .await
        .unwrap()
}

/// A damaged row of job "a", as the doctor reports it.
fn damaged(what: Blob, idx: Option<i64>) -> Problem {
    Problem::Damaged(Damage {
        job_id: "a".into(),
        what,
        idx,
        kind: None,
        detail: "checksum mismatch".into(),
    })
}

/// Claims go longest first (priority n t_end_t0), each job to one claimer; a stale claim is
/// released only while the same claimer holds it; heartbeats touch only the claimer's jobs;
/// failed jobs come back with `retry_failed`.
#[test]
fn claims_heartbeats_releases_and_retries() {
    on_a_new_store(|s, _| async move {
        let config = [("c".to_string(), "{\"t_end_t0\":2.0}".to_string())];
        let jobs = [row("a", 100), row("b", 300), row("c", 200)];
        let counts = s
            .plan("k", None, &config, &jobs, &run(), &[], &provenance())
            .await
            .unwrap();
        assert_eq!((counts.total, counts.new, counts.shared), (3, 3, 0));
        let again = s
            .plan("k", None, &config, &jobs, &run(), &[], &provenance())
            .await
            .unwrap();
        assert_eq!(again.new, 0, "planning again adds nothing");
        let place = Place::default();
        let mut order = vec![];
        for (who, now) in [("w1", 10.0), ("w2", 11.0), ("w1", 12.0)] {
            let c = s.claim(Some("k"), who, &place, now).await.unwrap().unwrap();
            assert!(c.checkpoint.is_none() && c.job.attempts == 1);
            order.push(c.job.job_id);
        }
        assert_eq!(order, ["b", "c", "a"], "longest first");
        assert!(
            s.claim(Some("k"), "w3", &place, 13.0)
                .await
                .unwrap()
                .is_none()
        );
        assert!(
            s.claim(Some("other"), "w3", &place, 13.0)
                .await
                .unwrap()
                .is_none()
        );
        // Heartbeats: only w1's jobs move.
        s.heartbeat("w1", 50.0, &[("a".into(), 7)]).await.unwrap();
        let mut claims = s.running_claims(Some("k")).await.unwrap();
        claims.sort_by(|x, y| x.job_id.cmp(&y.job_id));
        let beats: Vec<(&str, &str, f64)> = claims
            .iter()
            .map(|c| (c.job_id.as_str(), c.claimed_by.as_str(), c.heartbeat_at))
            .collect();
        assert_eq!(
            beats,
            [("a", "w1", 50.0), ("b", "w1", 50.0), ("c", "w2", 11.0)]
        );
        // A stale claim is released once, and only while its claimer still holds it.
        let c = claims.iter().find(|c| c.job_id == "c").unwrap().clone();
        assert!(s.release_stale(&c).await.unwrap());
        assert!(!s.release_stale(&c).await.unwrap(), "already released");
        let back = s
            .claim(Some("k"), "w3", &place, 60.0)
            .await
            .unwrap()
            .unwrap();
        assert_eq!((back.job.job_id.as_str(), back.job.attempts), ("c", 2));
        assert!(!s.release_stale(&c).await.unwrap(), "w3 holds it now");
        // A failure, then a retry.
        let usage = Usage::default();
        s.apply(&[Write::Failed {
            job_id: "c".into(),
            worker: "w3".into(),
            error: "boom".into(),
            usage,
        }])
        .await
        .unwrap();
        assert_eq!(s.retry_failed(Some("k")).await.unwrap(), 1);
        assert_eq!(s.retry_failed(Some("k")).await.unwrap(), 0);
        let again = s
            .claim(Some("k"), "w4", &place, 70.0)
            .await
            .unwrap()
            .unwrap();
        assert_eq!((again.job.job_id.as_str(), again.job.attempts), ("c", 3));
    });
}

/// A job's claim priority is its cost, n t_end_t0 (a product, not a sum: 100 particles for
/// 10 t0 go before 300 for 2 t0), and a campaign's jobs keep their planned order as
/// positions 0, 1, 2, ...
#[test]
fn claims_go_by_n_times_t_end_and_jobs_keep_their_planned_positions() {
    on_a_new_store(|s, _| async move {
        let config = [("c".to_string(), "{\"t_end_t0\":2.0}".to_string())];
        let long = JobRow {
            t_end_t0: 10.0,
            ..row("long", 100)
        };
        let jobs = [row("wide", 300), long, row("small", 50)];
        s.plan("k", None, &config, &jobs, &run(), &[], &provenance())
            .await
            .unwrap();
        let positions: Vec<(String, i64)> = sqlx::query_as(
            "SELECT job_id, position FROM campaign_jobs WHERE campaign = 'k' ORDER BY job_id",
        )
        .fetch_all(s.pool())
        .await
        .unwrap();
        let positions: Vec<(&str, i64)> = positions.iter().map(|(j, p)| (j.as_str(), *p)).collect();
        assert_eq!(positions, [("long", 1), ("small", 2), ("wide", 0)]);
        let place = Place::default();
        let mut order = vec![];
        while let Some(c) = s.claim(Some("k"), "w", &place, 1.0).await.unwrap() {
            order.push(c.job.job_id);
        }
        assert_eq!(order, ["long", "wide", "small"], "1000, 600, 100");
    });
}

/// The doctor reads checksummed rows a page at a time: every row is checked (counted as
/// checked, or as unchecked when it was written before checksums), across full pages too,
/// and a damaged row is found wherever it sits.
#[test]
fn examine_checks_every_row_across_pages() {
    on_a_new_store(|s, _| async move {
        plan_one(&s).await;
        let (problems, seen) = s.examine().await.unwrap();
        assert!(problems.is_empty(), "{problems:?}");
        assert_eq!((seen.jobs, seen.checked, seen.unchecked), (1, 0, 0));
        // Two full pages and one row more; the last row (in key order) is damaged, and one
        // row has no checksum.
        let rows = 2 * super::doctor::PAGE + 1;
        for idx in 0..rows {
            let data = format!("[{idx}]");
            let crc = match idx {
                7 => None,
                i if i == rows - 1 => Some(checksum::crc(b"something else")),
                _ => Some(checksum::crc(data.as_bytes())),
            };
            sqlx::query(
                "INSERT INTO distributions (job_id, idx, kind, data, crc32c)
                 VALUES ('a', ?1, 'mass', ?2, ?3)",
            )
            .bind(idx)
            .bind(&data)
            .bind(crc)
            .execute(s.pool())
            .await
            .unwrap();
        }
        let (problems, seen) = s.examine().await.unwrap();
        assert_eq!(
            (seen.checked, seen.unchecked),
            (rows as u64 - 1, 1),
            "every row is read"
        );
        let damaged: Vec<(String, Option<i64>)> = problems
            .iter()
            .filter_map(|p| match p {
                Problem::Damaged(d) => Some((d.job_id.to_string(), d.idx)),
                _ => None,
            })
            .collect();
        assert_eq!(damaged, [("a".to_string(), Some(rows - 1))], "{problems:?}");
    });
}

/// `--repair` mends only what is still broken and records what it did: a dead claim goes
/// back to pending only while the claimer named in the finding still holds the job, and a
/// damaged end state is recorded with the action taken for an end state (the job stays
/// done), not the one for a frame; so is a damaged checkpoint. A stale checkpoint is deleted
/// only beside a finished job.
#[test]
fn repair_mends_only_what_is_still_broken_and_records_its_action() {
    on_a_new_store(|s, _| async move {
        plan_one(&s).await;
        let place = Place::default();
        s.claim(Some("k"), "w1", &place, 10.0)
            .await
            .unwrap()
            .unwrap();
        let dead = |who: &str| Problem::DeadClaim {
            job_id: "a".into(),
            claimed_by: who.into(),
            heartbeat_age: 100.0,
        };
        let state = || async {
            sqlx::query_scalar::<_, String>("SELECT state FROM jobs WHERE job_id = 'a'")
                .fetch_one(s.pool())
                .await
                .unwrap()
        };
        let mended = s.repair(&[dead("w0")]).await.unwrap();
        assert!(mended.is_empty(), "w1 holds the job, not w0: {mended:?}");
        assert_eq!(state().await, "running");
        let mended = s.repair(&[dead("w1")]).await.unwrap();
        assert_eq!(mended, [dead("w1")]);
        assert_eq!(state().await, "pending");
        // Repairs a damaged row and checks the damage row it records.
        let recorded = |found: Problem, what: &'static str, action: &'static str| {
            let s = &s;
            async move {
                assert_eq!(s.repair(&[found.clone()]).await.unwrap(), [found]);
                let (w, a): (String, String) = sqlx::query_as(
                    "SELECT what, action FROM damage WHERE job_id = 'a' \
                     ORDER BY rowid DESC LIMIT 1",
                )
                .fetch_one(s.pool())
                .await
                .unwrap();
                assert_eq!(w, what);
                assert!(a.starts_with(action), "the action recorded: {a}");
            }
        };
        let stays_done = "deleted; the job stays done";
        recorded(damaged(Blob::EndState, None), "end state", stays_done).await;
        // A checkpoint is stale only beside a finished job: of a pending job it is kept,
        // and the finding is not reported as mended.
        put_checkpoint(&s).await;
        let stale = Problem::StaleCheckpoint { job_id: "a".into() };
        let mended = s.repair(&[stale]).await.unwrap();
        assert!(mended.is_empty(), "the job is pending: {mended:?}");
        assert_eq!(
            checkpoints(&s).await,
            1,
            "the checkpoint of a pending job is kept"
        );
        // A damaged checkpoint is recorded with the checkpoint's own action.
        let from_start = "deleted; the job starts from the beginning";
        recorded(damaged(Blob::Checkpoint, None), "checkpoint", from_start).await;
    });
}

/// A campaign's description is the one it was planned with (the report's page shows it,
/// and a Slurm submission copies it into every shard); none where it was planned without.
#[test]
fn a_campaign_keeps_the_description_it_was_planned_with() {
    on_a_new_store(|s, _| async move {
        plan_one(&s).await;
        let described = Some("Both films at 3.9 %");
        plan_a_as(&s, "d", described).await;
        assert_eq!(
            s.campaign_description("d").await.unwrap().as_deref(),
            described
        );
        assert_eq!(s.campaign_description("k").await.unwrap(), None);
        assert_eq!(s.campaign_description("nobody").await.unwrap(), None);
    });
}

/// A shard is filled with its jobs and the checkpoints they carry, so that killed work
/// resumes there; a job without a checkpoint gets none.
#[test]
fn a_shard_is_filled_with_its_jobs_and_their_checkpoints() {
    on_a_new_store(|s, path| async move {
        plan_jobs(&s, &[row("a", 100), row("b", 200)]).await;
        save_checkpoint(&s).await;
        let jobs = s.unfinished_jobs("k").await.unwrap();
        let shard = open(&path.with_file_name("shard.sqlite"), true)
            .await
            .unwrap();
        shard
            .fill_shard("k", Some("a shard"), &jobs, 3, &provenance())
            .await
            .unwrap();
        // The shard's campaign runs its jobs on the threads the main store's does.
        assert_eq!(shard.campaign_threads(Some("k")).await.unwrap(), 3);
        let planned: Vec<String> = sqlx::query_scalar(
            "SELECT job_id FROM campaign_jobs WHERE campaign = 'k' ORDER BY position",
        )
        .fetch_all(shard.pool())
        .await
        .unwrap();
        assert_eq!(planned, ["a", "b"]);
        let kept: Vec<(String, i64, Vec<u8>)> =
            sqlx::query_as("SELECT job_id, next_sample, state FROM checkpoints")
                .fetch_all(shard.pool())
                .await
                .unwrap();
        assert_eq!(kept, [("a".to_string(), 3, vec![1u8, 2, 3])]);
        assert_eq!(
            shard.unfinished_jobs("k").await.unwrap()[0].checkpoint,
            jobs[0].checkpoint
        );
    });
}

/// `sweep gc --end-states` drops the end states of finished jobs only (of the campaign
/// named, or of all), says how many and how many bytes, and keeps those of the jobs still
/// to be extended.
#[test]
fn dropping_end_states_takes_only_those_of_finished_jobs() {
    on_a_new_store(|s, _| async move {
        plan_jobs(&s, &[row("a", 100), row("b", 100)]).await;
        sqlx::query("UPDATE jobs SET state = 'done' WHERE job_id = 'a'")
            .execute(s.pool())
            .await
            .unwrap();
        for (id, bytes) in [("a", 100), ("b", 30)] {
            sqlx::query(
                "INSERT INTO end_states (job_id, next_sample, t, state, crc32c, saved_at)
                 VALUES (?1, 5, 1000.0, zeroblob(?2), 0, 'then')",
            )
            .bind(id)
            .bind(bytes)
            .execute(s.pool())
            .await
            .unwrap();
        }
        let kept = || async {
            sqlx::query_scalar::<_, String>("SELECT job_id FROM end_states ORDER BY job_id")
                .fetch_all(s.pool())
                .await
                .unwrap()
        };
        let none = drop_end_states(&s, Some("other")).await.unwrap();
        assert_eq!((none.end_states, none.bytes), (0, 0));
        assert_eq!(kept().await, ["a", "b"]);
        let d = drop_end_states(&s, None).await.unwrap();
        assert_eq!((d.end_states, d.bytes), (1, 100));
        assert!(d.file_before > 0 && d.file_after > 0, "{d:?}");
        assert_eq!(kept().await, ["b"]);
    });
}

/// What the cost model is fitted to: the finished jobs that took CPU time, by (film, phi,
/// n), each counting n x its simulated time in t0 (here t_end_t0 = 2: no sample stored).
/// A pending job and a finished one of no CPU time (merged without it) are left out.
#[test]
fn done_work_sums_the_finished_jobs_of_each_point() {
    on_a_new_store(|s, _| async move {
        let jobs = [
            row("a", 100),
            row("b", 100),
            row("c", 200),
            row("d", 100),
            row("e", 100),
        ];
        plan_jobs(&s, &jobs).await;
        for (id, cpu) in [("a", 2.0), ("b", 3.0), ("c", 4.0), ("d", 0.0)] {
            sqlx::query(
                "UPDATE jobs SET state = 'done', cpu_seconds = ?2, events = 10 WHERE job_id = ?1",
            )
            .bind(id)
            .bind(cpu)
            .execute(s.pool())
            .await
            .unwrap();
        }
        let done = done_work(&s).await.unwrap();
        let got: Vec<(i64, i64, i64, f64, f64)> = done
            .iter()
            .map(|p| (p.n, p.jobs, p.events, p.cpu_seconds, p.work))
            .collect();
        assert_eq!(got, [(100, 2, 20, 5.0, 400.0), (200, 1, 10, 4.0, 400.0)]);
        assert!(
            done.iter()
                .all(|p| p.film == "thin" && p.phi == 0.02 && p.state == PointState::Done)
        );
    });
}

/// A job given to a shard carries its checkpoint when the checksum holds, so the shard
/// resumes it; when the checksum fails it carries the damage and no checkpoint, so the
/// shard runs it from the start.
#[test]
fn a_shard_job_carries_its_checkpoint_unless_it_is_damaged() {
    on_a_new_store(|s, _| async move {
        plan_one(&s).await;
        let job = || async { s.unfinished_jobs("k").await.unwrap() };
        let jobs = job().await;
        assert_eq!(jobs.len(), 1);
        assert_eq!(jobs[0].checkpoint, None);
        assert!(jobs[0].damaged.is_none());
        save_checkpoint(&s).await;
        let jobs = job().await;
        assert_eq!(jobs[0].checkpoint, Some((3, vec![1, 2, 3])));
        assert!(jobs[0].damaged.is_none());
        sqlx::query("UPDATE checkpoints SET state = x'010204'")
            .execute(s.pool())
            .await
            .unwrap();
        let jobs = job().await;
        assert_eq!(jobs[0].checkpoint, None);
        assert_eq!(
            jobs[0].damaged.as_ref().map(|d| d.what),
            Some(Blob::Checkpoint)
        );
    });
}

/// Each plan of a campaign is kept with its provenance and counts, in the order made (the
/// report's page lists them); a job's t0_theory is the one it was planned with (the XYZ
/// export's t / t0), and a job not planned has none.
#[test]
fn plans_keep_their_provenance_and_jobs_their_t0() {
    on_a_new_store(|s, _| async move {
        plan_one(&s).await;
        plan_one(&s).await;
        let plans = s.campaign_plans("k").await.unwrap();
        let got: Vec<_> = plans
            .iter()
            .map(|p| {
                (
                    p.file.as_str(),
                    p.file_text.as_str(),
                    p.host.as_str(),
                    p.jobs_total,
                    p.jobs_new,
                )
            })
            .collect();
        assert_eq!(
            got,
            [
                ("f.toml", "name = \"k\"", "h", 1, 1),
                ("f.toml", "name = \"k\"", "h", 1, 0)
            ],
            "the second plan found the job planned"
        );
        assert!(s.campaign_plans("nobody").await.unwrap().is_empty());
        assert_eq!(s.job_t0_theory("a").await.unwrap(), Some(500.0));
        assert_eq!(s.job_t0_theory("zz").await.unwrap(), None);
    });
}

/// A damaged frame of a job that is not done is mended only where the job's next run
/// writes the frame anew: a pending job loses its end state and its checkpoint, so that it
/// runs from t = 0 instead of resuming past the frame; a running job is left as it is
/// (nothing deleted, nothing recorded) until it is done.
#[test]
fn a_damaged_frame_of_a_job_not_done_is_mended_only_by_a_run_from_the_start() {
    on_a_new_store(|s, _| async move {
        plan_one(&s).await;
        let count = |table: &'static str| {
            let s = &s;
            async move {
                sqlx::query_scalar::<_, i64>(sqlx::AssertSqlSafe(format!(
                    "SELECT count(*) FROM {table} WHERE job_id = 'a'"
                )))
                .fetch_one(s.pool())
                .await
                .unwrap()
            }
        };
        // Pending, waiting to be extended from its end state, with a checkpoint too.
        sqlx::query(
            "INSERT INTO end_states (job_id, next_sample, t, state, crc32c, saved_at)
             VALUES ('a', 9, 1000.0, x'00', 0, 'then')",
        )
        .execute(s.pool())
        .await
        .unwrap();
        put_checkpoint(&s).await;
        let frame = damaged(Blob::Frame, Some(2));
        assert_eq!(s.repair(&[frame.clone()]).await.unwrap(), [frame.clone()]);
        assert_eq!(count("end_states").await, 0, "the end state is dropped");
        assert_eq!(count("checkpoints").await, 0, "the checkpoint is dropped");
        assert_eq!(count("damage").await, 1);
        // Running: its worker resumes from what it holds, so nothing is touched now.
        let place = Place::default();
        s.claim(Some("k"), "w1", &place, 10.0)
            .await
            .unwrap()
            .unwrap();
        put_checkpoint(&s).await;
        let mended = s.repair(&[frame]).await.unwrap();
        assert!(mended.is_empty(), "the job is running: {mended:?}");
        assert_eq!(
            count("checkpoints").await,
            1,
            "the running job's checkpoint"
        );
        assert_eq!(count("damage").await, 1, "nothing recorded while it runs");
    });
}

/// Recording damage deletes the job's checkpoint when the checkpoint is what is damaged (it
/// is never continued), and keeps it when the damage is elsewhere: a job extended past its
/// end state and interrupted resumes from its checkpoint, whatever became of the end state.
/// (A damaged frame drops the checkpoint through the requeue instead, tested above.)
#[test]
fn a_damaged_checkpoint_is_deleted_and_other_damage_keeps_it() {
    on_a_new_store(|s, _| async move {
        plan_one(&s).await;
        put_checkpoint(&s).await;
        s.repair(&[damaged(Blob::EndState, None)]).await.unwrap();
        assert_eq!(
            checkpoints(&s).await,
            1,
            "a damaged end state keeps the checkpoint"
        );
        s.repair(&[damaged(Blob::Checkpoint, Some(3))])
            .await
            .unwrap();
        assert_eq!(checkpoints(&s).await, 0, "a damaged checkpoint is deleted");
    });
}

/// A submission is recorded with its tasks: `submissions` gives back its id, counts and
/// directory, and `shards` (what `sweep merge` folds in) every task's shard file, in
/// submission then task order, for that campaign only.
#[test]
fn a_submission_is_recorded_with_its_shards_in_order() {
    on_a_new_store(|s, _| async move {
        plan_one(&s).await;
        let tasks = [
            ("d1/shard-0.sqlite".to_string(), 3),
            ("d1/shard-1.sqlite".to_string(), 2),
        ];
        let first = s
            .record_submission("k", Some("4242"), "d1", "#!/bin/sh", &tasks)
            .await
            .unwrap();
        let second = s
            .record_submission(
                "k",
                None,
                "d2",
                "#!/bin/sh",
                &[("d2/shard-0.sqlite".into(), 1)],
            )
            .await
            .unwrap();
        assert!(second > first, "ids {first} then {second}");
        let subs = s.submissions("k").await.unwrap();
        let seen: Vec<(i64, Option<&str>, i64, i64, &str)> = subs
            .iter()
            .map(|x| {
                (
                    x.submission_id,
                    x.slurm_job_id.as_deref(),
                    x.tasks,
                    x.jobs,
                    x.shard_dir.as_str(),
                )
            })
            .collect();
        assert_eq!(
            seen,
            [
                (first, Some("4242"), 2, 5, "d1"),
                (second, None, 1, 1, "d2")
            ]
        );
        assert_eq!(
            s.shards("k").await.unwrap(),
            [
                "d1/shard-0.sqlite",
                "d1/shard-1.sqlite",
                "d2/shard-0.sqlite"
            ]
        );
        assert!(s.shards("other").await.unwrap().is_empty());
        assert!(s.submissions("other").await.unwrap().is_empty());
    });
}

/// A closed store is one file: closing folds the write-ahead log into the database and
/// removes it, so a shard can be handed on (copied, moved, merged) as that file alone.
#[test]
fn a_closed_store_is_one_file() {
    on_a_new_store(|s, path| async move {
        // The store names its file (`sweep gc` measures the file by that name).
        assert_eq!(s.path(), path.display().to_string());
        plan_one(&s).await;
        s.close().await;
        let wal = path.with_extension("sqlite-wal");
        assert!(
            !wal.exists() || std::fs::metadata(&wal).unwrap().len() == 0,
            "the log is left beside the closed store"
        );
        // The file alone, copied while the store value is still alive.
        let copy = path.with_file_name("copy.sqlite");
        std::fs::copy(&path, &copy).unwrap();
        let c = open_read_only(&copy).await.unwrap();
        let jobs: i64 = sqlx::query_scalar("SELECT count(*) FROM jobs")
            .fetch_one(c.pool())
            .await
            .unwrap();
        assert_eq!(jobs, 1);
        drop(s);
    });
}

/// A campaign is named exactly: none before it is planned, the planned one after, and no
/// other name (what `run`, `report`, `gc` and `merge` check before they read).
#[test]
fn a_campaign_is_found_by_its_exact_name_only() {
    on_a_new_store(|s, _| async move {
        let missing = |r: Result<()>| match r {
            Err(StoreError::NoCampaign(name)) => name,
            other => panic!("expected NoCampaign, got {other:?}"),
        };
        assert_eq!(missing(s.require_campaign("k").await), "k");
        plan_one(&s).await;
        s.require_campaign("k").await.unwrap();
        assert_eq!(missing(s.require_campaign("K").await), "K");
        assert_eq!(missing(s.require_campaign("").await), "");
    });
}

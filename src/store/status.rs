//! Campaign progress by grid point and state, in one grouped query per campaign.

use super::JobId;
use super::{JobState, PointState, Result, Store};
use sqlx::Row;

/// Jobs of one grid point (film, phi, n) in one state.
#[derive(Clone, Debug, PartialEq, sqlx::FromRow)]
pub struct PointStatus {
    pub film: String,
    pub phi: f64,
    pub n: i64,
    pub state: PointState,
    pub jobs: i64,
    pub events: i64,
    pub cpu_seconds: f64,
    /// Sum of n * t_end_t0: the work measure the estimate of remaining CPU time scales with.
    pub work: f64,
    /// Sum of n * (t_end_t0 - the last stored sample's t / t0): the work still ahead of these
    /// jobs (a running or released job has done part of its own).
    pub work_left: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct CampaignStatus {
    pub name: String,
    pub points: Vec<PointStatus>,
    /// Threads each of its jobs runs on.
    pub threads: i64,
}

pub async fn status(store: &Store, campaign: &str) -> Result<CampaignStatus> {
    // A job counts as done for the campaign once the campaign's fits of it exist (while it is
    // extended for another campaign), and a pending job with an end state waits to be extended.
    let points = sqlx::query_as::<_, PointStatus>(concat!(
        "SELECT j.film AS film, j.phi AS phi, j.n AS n,
                CASE WHEN j.state <> 'done' AND ",
        fitted_for_campaign!(),
        " THEN 'done'
                     WHEN j.state = 'pending' AND EXISTS (SELECT 1 FROM end_states e
                       WHERE e.job_id = j.job_id) THEN 'extend'
                     ELSE j.state END AS state,
                COUNT(*) AS jobs, COALESCE(SUM(j.events), 0) AS events,
                COALESCE(SUM(j.cpu_seconds), 0.0) AS cpu_seconds,
                COALESCE(SUM(j.n * j.t_end_t0), 0.0) AS work,
                COALESCE(SUM(j.n * MAX(0.0, j.t_end_t0 - CASE
                    WHEN j.state = 'done' THEN j.t_end_t0
                    WHEN j.attempts = 0 THEN 0.0
                    ELSE COALESCE((SELECT s.t_over_t0 FROM samples s WHERE s.job_id = j.job_id
                                   ORDER BY s.idx DESC LIMIT 1), 0.0) END)), 0.0) AS work_left
         FROM campaign_jobs cj JOIN jobs j ON j.job_id = cj.job_id
         WHERE cj.campaign = ?1
         GROUP BY j.film, j.phi, j.n, 4
         ORDER BY j.film, j.phi, j.n, 4"
    ))
    .bind(campaign)
    .fetch_all(store.pool())
    .await?;
    Ok(CampaignStatus {
        name: campaign.to_string(),
        points,
        threads: store.campaign_threads(Some(campaign)).await?,
    })
}

/// The last stored sample's t / t0 of job `j`, or its end: how far a finished job ran.
macro_rules! reached_t0 {
    () => {
        "COALESCE((SELECT s.t_over_t0 FROM samples s
                    WHERE s.job_id = j.job_id ORDER BY s.idx DESC LIMIT 1), j.t_end_t0)"
    };
}

/// The finished jobs of the whole store run on one thread, by (film, phi, n), what a cost
/// model is fitted to: `work` is the sum of n x the simulated time in t0 (to the last stored
/// sample, so that a job ended early by its stopping rule counts what it ran), `work_left` is 0.
pub async fn done_work(store: &Store) -> Result<Vec<PointStatus>> {
    Ok(sqlx::query_as::<_, PointStatus>(concat!(
        "SELECT j.film AS film, j.phi AS phi, j.n AS n, 'done' AS state, COUNT(*) AS jobs,
                COALESCE(SUM(j.events), 0) AS events,
                COALESCE(SUM(j.cpu_seconds), 0.0) AS cpu_seconds,
                COALESCE(SUM(j.n * ",
        reached_t0!(),
        "), 0.0) AS work,
                0.0 AS work_left
         FROM jobs j WHERE j.state = 'done' AND j.cpu_seconds > 0 AND COALESCE(j.threads, 1) = 1
         GROUP BY j.film, j.phi, j.n ORDER BY j.film, j.phi, j.n"
    ))
    .fetch_all(store.pool())
    .await?)
}

/// Finished jobs run on several threads, by (film, phi, n, threads): their wall time and work
/// (as in [`done_work`]), what a speedup is measured from.
#[derive(Clone, Debug, PartialEq, sqlx::FromRow)]
pub struct ThreadedWork {
    pub film: String,
    pub phi: f64,
    pub n: i64,
    pub threads: i64,
    pub jobs: i64,
    pub wall_seconds: f64,
    pub work: f64,
}

pub async fn threaded_work(store: &Store) -> Result<Vec<ThreadedWork>> {
    Ok(sqlx::query_as::<_, ThreadedWork>(concat!(
        "SELECT j.film AS film, j.phi AS phi, j.n AS n, j.threads AS threads, COUNT(*) AS jobs,
                SUM(j.wall_seconds) AS wall_seconds, SUM(j.n * ",
        reached_t0!(),
        ") AS work
         FROM jobs j WHERE j.state = 'done' AND j.wall_seconds > 0 AND j.threads > 1
         GROUP BY j.film, j.phi, j.n, j.threads ORDER BY j.film, j.phi, j.n, j.threads"
    ))
    .fetch_all(store.pool())
    .await?)
}

/// A stored job as planning sees it: its state, the run config it is run to (JSON text),
/// whether it keeps an end state, and the time of its last stored sample.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredRun {
    pub job_id: JobId,
    pub state: JobState,
    pub config: String,
    pub end_state: bool,
    pub reached: Option<f64>,
    /// The run configs the job has fits of.
    pub fitted: Vec<String>,
}

/// Every stored job's run, by id.
pub async fn stored_runs(store: &Store) -> Result<std::collections::HashMap<String, StoredRun>> {
    let rows = sqlx::query(
        "SELECT j.job_id AS job_id, j.state AS state, c.config AS config,
                EXISTS (SELECT 1 FROM end_states e WHERE e.job_id = j.job_id) AS end_state,
                (SELECT MAX(s.t) FROM samples s WHERE s.job_id = j.job_id AND s.idx >= 0) AS reached,
                (SELECT group_concat(DISTINCT f.config_id) FROM fits f WHERE f.job_id = j.job_id)
                  AS fitted
         FROM jobs j JOIN run_configs c ON c.config_id = j.config_id",
    )
    .fetch_all(store.pool())
    .await?;
    rows.iter()
        .map(|r| {
            let run = StoredRun {
                job_id: r.try_get("job_id")?,
                state: r.try_get("state")?,
                config: r.try_get("config")?,
                end_state: r.try_get("end_state")?,
                reached: r.try_get("reached")?,
                fitted: r
                    .try_get::<Option<String>, _>("fitted")?
                    .map(|t| t.split(',').map(str::to_string).collect())
                    .unwrap_or_default(),
            };
            Ok((run.job_id.to_string(), run))
        })
        .collect()
}

/// The times of a job's stored samples (not those kept from the ends of other runs), in order.
pub async fn sample_times(store: &Store, job_id: &str) -> Result<Vec<f64>> {
    Ok(
        sqlx::query_scalar("SELECT t FROM samples WHERE job_id = ?1 AND idx >= 0 ORDER BY idx")
            .bind(job_id)
            .fetch_all(store.pool())
            .await?,
    )
}

/// The campaign's finished jobs that have no fits made with the campaign's run config.
pub async fn missing_fits(
    store: &Store,
    campaign: &str,
) -> Result<std::collections::HashSet<String>> {
    Ok(sqlx::query_scalar(concat!(
        "SELECT cj.job_id FROM campaign_jobs cj JOIN jobs j ON j.job_id = cj.job_id
         WHERE cj.campaign = ?1 AND j.state = 'done' AND NOT ",
        fitted_for_campaign!()
    ))
    .bind(campaign)
    .fetch_all(store.pool())
    .await?
    .into_iter()
    .collect())
}

/// What dropping end states freed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dropped {
    pub end_states: u64,
    /// The bytes of the states dropped.
    pub bytes: u64,
    /// The database file's size before and after (the file is vacuumed).
    pub file_before: u64,
    pub file_after: u64,
}

/// Drops the end states of the finished jobs (of `campaign`, or all), then vacuums the file so
/// that the space is returned. The jobs stay done; they can no longer be extended, only run
/// again from the start.
pub async fn drop_end_states(store: &Store, campaign: Option<&str>) -> Result<Dropped> {
    let size = |s: &Store| std::fs::metadata(s.path()).map(|m| m.len()).unwrap_or(0);
    let scope = "job_id IN (SELECT j.job_id FROM jobs j WHERE j.state = 'done' AND (?1 IS NULL OR
                   EXISTS (SELECT 1 FROM campaign_jobs cj WHERE cj.job_id = j.job_id AND cj.campaign = ?1)))";
    // Fold the WAL in first, so that the sizes compare the file alone.
    sqlx::query("PRAGMA wal_checkpoint(TRUNCATE)")
        .execute(store.pool())
        .await?;
    let file_before = size(store);
    let (n, bytes): (i64, i64) = sqlx::query_as(sqlx::AssertSqlSafe(format!(
        "SELECT COUNT(*), COALESCE(SUM(length(state)), 0) FROM end_states WHERE {scope}"
    )))
    .bind(campaign)
    .fetch_one(store.pool())
    .await?;
    sqlx::query(sqlx::AssertSqlSafe(format!(
        "DELETE FROM end_states WHERE {scope}"
    )))
    .bind(campaign)
    .execute(store.pool())
    .await?;
    sqlx::query("VACUUM").execute(store.pool()).await?;
    sqlx::query("PRAGMA wal_checkpoint(TRUNCATE)")
        .execute(store.pool())
        .await?;
    Ok(Dropped {
        end_states: n as u64,
        bytes: bytes as u64,
        file_before,
        file_after: size(store),
    })
}

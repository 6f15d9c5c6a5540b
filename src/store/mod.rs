//! The result store: one SQLite file through sqlx, the schema in `migrations/` (embedded).
//! It knows tables and rows, not physics: callers hand it plain rows ([`SampleRow`], [`FitRow`],
//! JSON distributions) and job specs as canonical text.
//!
//! Writers open every transaction as `BEGIN IMMEDIATE` (a deferred transaction that upgrades to
//! a write lock cannot wait on the busy timeout), so several processes can share one file.

/// SQL: whether the campaign's own fits of the job exist (`cj` its `campaign_jobs` row). A job
/// counts as done for a campaign when it is done or when this holds (a job being extended past
/// the campaign's end for another campaign).
macro_rules! fitted_for_campaign {
    () => {
        "EXISTS (SELECT 1 FROM fits f WHERE f.job_id = cj.job_id AND f.config_id = cj.config_id)"
    };
}

/// The samples a campaign sees (`?1` the campaign, `?2` whether jobs not done count), as the
/// common table `v`, with `pos` their place in the campaign's view and `last` the view's last
/// place; `cjobs` are the campaign's jobs. A campaign sees a job's samples up to its own end
/// (and its first sample colder than its stopping temperature): the job's schedule samples up
/// to there and the sample at its end, but not the samples kept from the ends of other runs
/// (index -2 - idx). A job counts as done for the campaign when it is done, or when the
/// campaign's fits of it exist (a job being extended past the campaign's end).
macro_rules! campaign_view {
    // `cut` is MATERIALIZED so that its stopping time (a subquery over the job's samples) is
    // found once per job, not once per sample as an inlined view would, and only for a campaign
    // with a stopping temperature (the subquery reads every sample of the job). The places are
    // numbered over the narrow rows of `place` and joined back to the whole rows: a window
    // sorts every column it is given, and sorting 27 of them took the view twice as long. Both
    // window functions take one window, so the places are sorted once. `place` (job_id, idx,
    // t, pos, last) is also read on its own, by the export.
    // `$tol`: the SQL parameter holding the relative tolerance within which a sample time is
    // the campaign's end (the analysis' `SAME_TIME`, bound by the caller).
    // `$jobs` (optional): the SQL parameter holding a JSON array of job ids to keep to, looked up
    // one by one in the campaign's key.
    ($tol:literal) => {
        campaign_view!(@ $tol;)
    };
    ($tol:literal, $jobs:literal) => {
        campaign_view!(@ $tol; " AND cj.job_id IN (SELECT value FROM json_each(", $jobs, "))")
    };
    (@ $tol:literal; $($filter:literal),*) => {
        concat!(
            "WITH cjobs AS (
           SELECT cj.job_id, cj.t_end, cj.stop_temperature FROM campaign_jobs cj
           JOIN jobs j ON j.job_id = cj.job_id
           WHERE cj.campaign = ?1",
            $($filter,)*
            "
             AND (j.state = 'done' OR ?2 OR ",
            fitted_for_campaign!(),
            ")),
         cut AS MATERIALIZED (
           SELECT c.job_id, c.t_end * (1 + ",
            $tol,
            ") AS hi, c.t_end * (1 - ",
            $tol,
            ") AS lo,
                  CASE WHEN c.stop_temperature IS NOT NULL THEN
                    (SELECT MIN(s.t) FROM samples s WHERE s.job_id = c.job_id AND s.idx >= 0
                       AND s.temperature < c.stop_temperature) END AS cold
           FROM cjobs c),
         place AS (
           SELECT s.job_id, s.idx, s.t, ROW_NUMBER() OVER w - 1 AS pos,
                  COUNT(*) OVER w - 1 AS last
           FROM cut JOIN samples s ON s.job_id = cut.job_id
           WHERE s.t <= cut.hi AND (s.idx >= 0 OR s.t >= cut.lo)
             AND (cut.cold IS NULL OR s.t <= cut.cold)
           WINDOW w AS (PARTITION BY s.job_id ORDER BY s.t
                        ROWS BETWEEN UNBOUNDED PRECEDING AND UNBOUNDED FOLLOWING)),
         v AS (
           SELECT s.*, place.pos, place.last FROM place
           JOIN samples s ON s.job_id = place.job_id AND s.idx = place.idx)
         "
        )
    };
}

mod checksum;
mod claims;
mod doctor;
mod error;
mod export;
mod open;
mod plan;
mod query;
mod raw;
mod read;
mod refit;
mod rows;
mod shard;
mod status;
mod synthetic;
mod writer;

pub use checksum::{Blob, Damage};
pub use doctor::{Examined, Problem};
pub use error::{Result, StoreError};
pub use export::{Column, DIST_COLUMNS, FITS, Kind, Table, Value};
pub use open::{APPLICATION_ID, open, open_read_only};
pub use query::{Cell, QueryResult, read_only_query};
pub use read::{FrameRef, JobExponents, JobInfo, PlanInfo, StoredFit, Window};
pub use rows::{
    CampaignRun, Claim, Claimed, ConfigId, Distribution, EndState, FitRow, JobId, JobRow, JobState,
    Place, PlanCounts, PointState, Provenance, Retarget, SampleRow, StoredJob, Usage, Write,
};
pub use shard::{CheckedShard, MergeCounts, ShardJob, Submission};
pub use status::{
    CampaignStatus, Dropped, PointStatus, StoredRun, ThreadedWork, done_work, drop_end_states,
    missing_fits, sample_times, status, stored_runs, threaded_work,
};
pub use synthetic::Shape as SyntheticShape;
pub(crate) use writer::{record_damage, upsert_fits};

use sqlx::sqlite::SqlitePool;
use sqlx::{Sqlite, Transaction};

/// The store: a pool of connections to one file.
#[derive(Clone, Debug)]
pub struct Store {
    pool: SqlitePool,
    path: String,
}

impl Store {
    pub fn path(&self) -> &str {
        &self.path
    }

    pub(crate) fn pool(&self) -> &SqlitePool {
        &self.pool
    }

    /// Closes every connection (a shard is closed before it is handed to another process).
    pub async fn close(&self) {
        self.pool.close().await
    }

    /// The file's schema version (the newest migration applied to it).
    pub async fn schema_version(&self) -> Result<i64> {
        Ok(sqlx::query_scalar(open::SCHEMA_VERSION)
            .fetch_one(&self.pool)
            .await?)
    }

    /// Refuses a file older than this build's schema, for a command (`what`) that opened it
    /// read-only and reads what a newer migration added.
    pub async fn require_current(&self, what: &str) -> Result<()> {
        let found = self.schema_version().await?;
        let known = open::known_version();
        if found < known {
            return Err(StoreError::Older {
                path: self.path.clone(),
                found,
                known,
                what: what.into(),
            });
        }
        Ok(())
    }

    async fn write_tx(&self) -> Result<Transaction<'static, Sqlite>> {
        Ok(self.pool.begin_with("BEGIN IMMEDIATE").await?)
    }

    /// Names of all campaigns, oldest first.
    pub async fn campaigns(&self) -> Result<Vec<String>> {
        Ok(
            sqlx::query_scalar("SELECT name FROM campaigns ORDER BY created_at, name")
                .fetch_all(&self.pool)
                .await?,
        )
    }

    pub async fn require_campaign(&self, name: &str) -> Result<()> {
        let n: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM campaigns WHERE name = ?1")
            .bind(name)
            .fetch_one(&self.pool)
            .await?;
        if n == 0 {
            return Err(StoreError::NoCampaign(name.to_string()));
        }
        Ok(())
    }
}

/// The tables whose rows name a job (besides `jobs`).
pub(crate) const JOB_TABLES: [&str; 8] = [
    "campaign_jobs",
    "samples",
    "fits",
    "distributions",
    "snapshots",
    "checkpoints",
    "end_states",
    "damage",
];

/// The tables of what a job's runs stored.
pub(crate) const RESULT_TABLES: [&str; 6] = [
    "samples",
    "distributions",
    "snapshots",
    "fits",
    "checkpoints",
    "end_states",
];

#[cfg(test)]
pub(crate) mod tests;

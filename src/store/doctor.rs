//! The store's own examination: SQLite's integrity check, every checksum, and the invariants of
//! the schema, each finding naming the rows it concerns; and the repairs that never delete a
//! good result. Which claims are abandoned is the engine's rule, so claims are examined in
//! `exec::doctor`.

use super::JobId;
use super::checksum::{self, Blob, Damage};
use super::{JOB_TABLES, Result, Store};
use sqlx::Row;

/// What a finding is, and so what `--repair` does about it.
#[derive(Clone, Debug, PartialEq)]
pub enum Problem {
    /// SQLite's `PRAGMA integrity_check` (or `foreign_key_check`) reported this line.
    Integrity(String),
    /// A row that failed its checksum. Repair: record it, delete the row (a checkpoint: the job
    /// starts over; a frame or distribution: the job runs again from t = 0, which writes it
    /// anew). A frame or distribution of a running or failed job is left until the job is done
    /// or pending again: its next run would resume past the deleted row.
    Damaged(Damage),
    /// A done job without samples or without fits. Repair: run it again.
    Incomplete {
        job_id: JobId,
        missing: &'static str,
    },
    /// A checkpoint left for a done job. Repair: delete it (it is not a result).
    StaleCheckpoint { job_id: JobId },
    /// Rows of a job id the `jobs` table does not have. Not repaired: they are no campaign's
    /// result, and deleting rows is left to the user.
    Orphans {
        table: &'static str,
        job_id: JobId,
        rows: i64,
    },
    /// A running job whose claimer is gone. Repair: back to `pending`.
    DeadClaim {
        job_id: JobId,
        claimed_by: String,
        heartbeat_age: f64,
    },
}

impl Problem {
    /// Whether `--repair` can mend it.
    pub fn repairable(&self) -> bool {
        !matches!(self, Problem::Integrity(_) | Problem::Orphans { .. })
    }
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Problem::Integrity(line) => write!(f, "SQLite integrity check: {line}"),
            Problem::Damaged(d) => write!(f, "{d}"),
            Problem::Incomplete { job_id, missing } => {
                write!(f, "job {job_id} is done but has no {missing}")
            }
            Problem::StaleCheckpoint { job_id } => {
                write!(f, "job {job_id} is done but a checkpoint of it is left")
            }
            Problem::Orphans {
                table,
                job_id,
                rows,
            } => write!(
                f,
                "{rows} rows of table {table} belong to job {job_id}, which is not in table jobs"
            ),
            Problem::DeadClaim {
                job_id,
                claimed_by,
                heartbeat_age,
            } => write!(
                f,
                "job {job_id} is claimed by {claimed_by}, which is gone (last heartbeat {heartbeat_age:.0} s ago)"
            ),
        }
    }
}

/// What the examination read.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Examined {
    pub jobs: u64,
    /// Rows whose checksum was checked, and rows written before checksums (unchecked).
    pub checked: u64,
    pub unchecked: u64,
}

/// Rows read per query while checking checksums, so that a large store is never in memory.
pub(super) const PAGE: i64 = 256;

impl Store {
    /// Every check but the claims: integrity, checksums, done jobs complete, no checkpoint of a
    /// done job, no rows of unknown jobs.
    pub async fn examine(&self) -> Result<(Vec<Problem>, Examined)> {
        let mut found = vec![];
        let mut seen = Examined {
            jobs: sqlx::query_scalar::<_, i64>("SELECT count(*) FROM jobs")
                .fetch_one(self.pool())
                .await? as u64,
            ..Examined::default()
        };
        for line in sqlx::query_scalar::<_, String>("PRAGMA integrity_check")
            .fetch_all(self.pool())
            .await?
        {
            if line != "ok" {
                found.push(Problem::Integrity(line));
            }
        }
        self.check_blobs(&mut found, &mut seen).await?;
        for (missing, table) in [("samples", "samples"), ("fits", "fits")] {
            let ids: Vec<String> = sqlx::query_scalar(sqlx::AssertSqlSafe(format!(
                "SELECT job_id FROM jobs j WHERE state = 'done' AND NOT EXISTS
                   (SELECT 1 FROM {table} t WHERE t.job_id = j.job_id) ORDER BY job_id"
            )))
            .fetch_all(self.pool())
            .await?;
            found.extend(ids.into_iter().map(|job_id: String| Problem::Incomplete {
                job_id: job_id.into(),
                missing,
            }));
        }
        let ids: Vec<String> = sqlx::query_scalar(
            "SELECT k.job_id FROM checkpoints k JOIN jobs j ON j.job_id = k.job_id
             WHERE j.state = 'done' ORDER BY k.job_id",
        )
        .fetch_all(self.pool())
        .await?;
        found.extend(ids.into_iter().map(|job_id| Problem::StaleCheckpoint {
            job_id: job_id.into(),
        }));
        for table in JOB_TABLES {
            let rows = sqlx::query(sqlx::AssertSqlSafe(format!(
                "SELECT job_id, count(*) AS n FROM {table} t WHERE NOT EXISTS
                   (SELECT 1 FROM jobs j WHERE j.job_id = t.job_id) GROUP BY job_id ORDER BY job_id"
            )))
            .fetch_all(self.pool())
            .await?;
            for r in &rows {
                found.push(Problem::Orphans {
                    table,
                    job_id: r.try_get("job_id")?,
                    rows: r.try_get("n")?,
                });
            }
        }
        Ok((found, seen))
    }

    /// Checks every checksummed row, a page at a time in key order.
    async fn check_blobs(&self, found: &mut Vec<Problem>, seen: &mut Examined) -> Result<()> {
        // (what, the query of a page after the key (job, idx, kind)).
        let tables = [
            (
                Blob::Checkpoint,
                "SELECT job_id, next_sample AS idx, '' AS kind, state AS bytes, crc32c FROM checkpoints
                 WHERE job_id > ?1 ORDER BY job_id LIMIT ?4",
            ),
            (
                Blob::EndState,
                "SELECT job_id, next_sample AS idx, '' AS kind, state AS bytes, crc32c FROM end_states
                 WHERE job_id > ?1 ORDER BY job_id LIMIT ?4",
            ),
            (
                Blob::Frame,
                "SELECT job_id, idx, '' AS kind, frame AS bytes, crc32c FROM snapshots
                 WHERE (job_id, idx) > (?1, ?2) ORDER BY job_id, idx LIMIT ?4",
            ),
            (
                Blob::Distribution,
                "SELECT job_id, idx, kind, CAST(data AS BLOB) AS bytes, crc32c FROM distributions
                 WHERE (job_id, idx, kind) > (?1, ?2, ?3) ORDER BY job_id, idx, kind LIMIT ?4",
            ),
        ];
        for (what, sql) in tables {
            let mut after = (String::new(), i64::MIN, String::new());
            loop {
                let rows = sqlx::query(sql)
                    .bind(&after.0)
                    .bind(after.1)
                    .bind(&after.2)
                    .bind(PAGE)
                    .fetch_all(self.pool())
                    .await?;
                for r in &rows {
                    // try_get: a file under examination may hold values of the wrong type.
                    let (job, idx, kind): (String, i64, String) =
                        (r.try_get("job_id")?, r.try_get("idx")?, r.try_get("kind")?);
                    let bytes: Vec<u8> = r.try_get("bytes")?;
                    let stored: Option<i64> = r.try_get("crc32c")?;
                    if stored.is_some() {
                        seen.checked += 1;
                    } else {
                        seen.unchecked += 1;
                    }
                    let kind_ref = (what == Blob::Distribution).then_some(kind.as_str());
                    if let Err(d) =
                        checksum::verify(&bytes, stored, &job, what, Some(idx), kind_ref)
                    {
                        found.push(Problem::Damaged(d));
                    }
                    after = (job, idx, kind);
                }
                if (rows.len() as i64) < PAGE {
                    break;
                }
            }
        }
        Ok(())
    }

    /// Checkpoints of jobs not done (those of done jobs are a problem of their own), with their
    /// jobs, a page at a time in job order after `after`. Their checksums are checked by
    /// [`Store::examine`]; the engine decodes them (`exec::doctor`), which the store cannot.
    pub async fn checkpoints_after(
        &self,
        after: &str,
        limit: i64,
    ) -> Result<Vec<(super::StoredJob, Vec<u8>)>> {
        let rows = sqlx::query(
            "SELECT j.job_id, j.film, j.phi, j.n, j.d_c, j.seed, j.temperature0, j.boundary,
                    j.restitution, j.attempts, c.config AS config, k.state AS checkpoint
             FROM checkpoints k JOIN jobs j ON j.job_id = k.job_id
             LEFT JOIN run_configs c ON c.config_id = j.config_id
             WHERE k.job_id > ?1 AND j.state != 'done' ORDER BY k.job_id LIMIT ?2",
        )
        .bind(after)
        .bind(limit)
        .fetch_all(self.pool())
        .await?;
        rows.iter()
            .map(|r| Ok((super::StoredJob::from_row(r)?, r.try_get("checkpoint")?)))
            .collect()
    }

    /// Mends what `--repair` can (see [`Problem`]), each in its own transaction, and records
    /// every damaged row in `damage`. Returns the problems it mended.
    pub async fn repair(&self, problems: &[Problem]) -> Result<Vec<Problem>> {
        let mut mended = vec![];
        for p in problems {
            let mut tx = self.write_tx().await?;
            let done = match p {
                Problem::Damaged(d) => {
                    let action = match d.what {
                        Blob::Checkpoint => "deleted; the job starts from the beginning",
                        Blob::EndState => {
                            "deleted; the job stays done, and a later end runs it again from the start"
                        }
                        _ => {
                            "deleted; the job is queued to run again from the start, which writes it anew"
                        }
                    };
                    super::record_damage(&mut tx, d, "doctor", action).await?;
                    let (key, table) = match d.what {
                        Blob::Checkpoint => ("", "checkpoints"),
                        Blob::EndState => ("", "end_states"),
                        Blob::Frame => (" AND idx = ?2", "snapshots"),
                        Blob::Distribution => (" AND idx = ?2 AND kind = ?3", "distributions"),
                    };
                    // (A checkpoint is already deleted by `record_damage`: deleting it again
                    // changes nothing.)
                    sqlx::query(sqlx::AssertSqlSafe(format!(
                        "DELETE FROM {table} WHERE job_id = ?1{key}"
                    )))
                    .bind(&d.job_id)
                    .bind(d.idx)
                    .bind(&d.kind)
                    .execute(&mut *tx)
                    .await?;
                    match d.what {
                        // Written anew only by a run from the start.
                        Blob::Frame | Blob::Distribution => requeue(&mut tx, &d.job_id).await?,
                        // The job starts over when next claimed; or it stays done.
                        Blob::Checkpoint | Blob::EndState => true,
                    }
                }
                Problem::Incomplete { job_id, .. } => requeue(&mut tx, job_id).await?,
                Problem::StaleCheckpoint { job_id } => {
                    sqlx::query(
                        "DELETE FROM checkpoints WHERE job_id = ?1 AND job_id IN
                                   (SELECT job_id FROM jobs WHERE state = 'done')",
                    )
                    .bind(job_id)
                    .execute(&mut *tx)
                    .await?
                    .rows_affected()
                        > 0
                }
                Problem::DeadClaim {
                    job_id, claimed_by, ..
                } => {
                    sqlx::query(
                        "UPDATE jobs SET state = 'pending', claimed_by = NULL
                         WHERE job_id = ?1 AND state = 'running' AND claimed_by = ?2",
                    )
                    .bind(job_id)
                    .bind(claimed_by)
                    .execute(&mut *tx)
                    .await?
                    .rows_affected()
                        > 0
                }
                Problem::Integrity(_) | Problem::Orphans { .. } => false,
            };
            // What was not mended changed nothing that must stay: a job left as it is keeps
            // its damaged row, found again once the job is done or pending.
            if done {
                tx.commit().await?;
                mended.push(p.clone());
            } else {
                tx.rollback().await?;
            }
        }
        Ok(mended)
    }
}

/// Makes a job run again from t = 0, so that it writes anew whatever was deleted: a done job
/// goes back to `pending`, and the job's end state and checkpoint are dropped (a job resumed
/// from either would not reach the samples before it; a done job is not merely extended). It
/// writes the same bits of what is there (samples, frames and distributions are kept once;
/// fits are replaced by equal ones). A job that is running or failed is left as it is, since
/// its next run resumes from what its worker holds: returns false, and the caller must not
/// commit what it did to the job's rows.
async fn requeue(tx: &mut sqlx::Transaction<'static, sqlx::Sqlite>, job_id: &str) -> Result<bool> {
    let state: Option<String> = sqlx::query_scalar("SELECT state FROM jobs WHERE job_id = ?1")
        .bind(job_id)
        .fetch_optional(&mut **tx)
        .await?;
    if !matches!(state.as_deref(), Some("done" | "pending")) {
        return Ok(false);
    }
    sqlx::query(
        "UPDATE jobs SET state = 'pending', claimed_by = NULL WHERE job_id = ?1 AND state = 'done'",
    )
    .bind(job_id)
    .execute(&mut **tx)
    .await?;
    for table in ["end_states", "checkpoints"] {
        sqlx::query(sqlx::AssertSqlSafe(format!(
            "DELETE FROM {table} WHERE job_id = ?1"
        )))
        .bind(job_id)
        .execute(&mut **tx)
        .await?;
    }
    Ok(true)
}

//! The claim protocol: a worker claims a pending job, keeps its claim alive by heartbeats, and
//! a claim that went stale is released to others.

use super::{Blob, Claim, Claimed, Place, Result, Store, StoredJob, checksum};
use sqlx::Row;

impl Store {
    /// Claims of running jobs (of `campaign`, or of all).
    pub async fn running_claims(&self, campaign: Option<&str>) -> Result<Vec<Claim>> {
        let rows = sqlx::query(
            "SELECT j.job_id AS job_id, j.claimed_by AS claimed_by, j.heartbeat_at AS heartbeat_at
             FROM jobs j
             WHERE j.state = 'running' AND (?1 IS NULL OR EXISTS
               (SELECT 1 FROM campaign_jobs cj WHERE cj.job_id = j.job_id AND cj.campaign = ?1))",
        )
        .bind(campaign)
        .fetch_all(&self.pool)
        .await?;
        rows.iter()
            .map(|r| {
                Ok(Claim {
                    job_id: r.try_get("job_id")?,
                    claimed_by: r
                        .try_get::<Option<String>, _>("claimed_by")?
                        .unwrap_or_default(),
                    heartbeat_at: r.try_get::<Option<f64>, _>("heartbeat_at")?.unwrap_or(0.0),
                })
            })
            .collect()
    }

    /// Returns a stale claim to `pending`, only if it is still held by the same claimer.
    pub async fn release_stale(&self, claim: &Claim) -> Result<bool> {
        let mut tx = self.write_tx().await?;
        let n = sqlx::query(
            "UPDATE jobs SET state = 'pending', claimed_by = NULL
             WHERE job_id = ?1 AND state = 'running' AND claimed_by = ?2",
        )
        .bind(&claim.job_id)
        .bind(&claim.claimed_by)
        .execute(&mut *tx)
        .await?
        .rows_affected();
        tx.commit().await?;
        Ok(n == 1)
    }

    /// Failed jobs (of `campaign`, or all) back to `pending`; returns how many.
    pub async fn retry_failed(&self, campaign: Option<&str>) -> Result<u64> {
        let mut tx = self.write_tx().await?;
        let n = sqlx::query(
            "UPDATE jobs SET state = 'pending', error = NULL WHERE state = 'failed' AND (?1 IS NULL OR EXISTS
               (SELECT 1 FROM campaign_jobs cj WHERE cj.job_id = jobs.job_id AND cj.campaign = ?1))",
        )
        .bind(campaign)
        .execute(&mut *tx)
        .await?
        .rows_affected();
        tx.commit().await?;
        Ok(n)
    }

    /// Atomically claims the next pending job, the longest first (priority = n t_end_t0).
    pub async fn claim(
        &self,
        campaign: Option<&str>,
        worker: &str,
        place: &Place,
        now: f64,
    ) -> Result<Option<Claimed>> {
        let mut tx = self.write_tx().await?;
        // Two statements rather than `?1 IS NULL OR ...`, so that each walks the
        // (state, priority) index in order and stops at the first match.
        let pick = match campaign {
            Some(_) => {
                "SELECT j.job_id FROM jobs j WHERE j.state = 'pending' AND EXISTS
                   (SELECT 1 FROM campaign_jobs cj WHERE cj.campaign = ?1 AND cj.job_id = j.job_id)
                 ORDER BY j.state, j.priority DESC LIMIT 1"
            }
            None => {
                "SELECT j.job_id FROM jobs j WHERE j.state = 'pending' AND ?1 IS NULL
                 ORDER BY j.state, j.priority DESC LIMIT 1"
            }
        };
        let Some(job_id) = sqlx::query_scalar::<_, String>(pick)
            .bind(campaign)
            .fetch_optional(&mut *tx)
            .await?
        else {
            tx.commit().await?;
            return Ok(None);
        };
        let row = sqlx::query(
            "UPDATE jobs SET state = 'running', claimed_by = ?2, heartbeat_at = ?3,
                    attempts = attempts + 1, host = ?4, slurm_job_id = ?5, slurm_task_id = ?6,
                    started_at = COALESCE(started_at, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
             WHERE job_id = ?1 AND state = 'pending'
             RETURNING job_id, film, phi, n, d_c, seed, temperature0, boundary, restitution, attempts,
                       (SELECT config FROM run_configs c WHERE c.config_id = jobs.config_id) AS config,
                       COALESCE((SELECT state FROM checkpoints k WHERE k.job_id = jobs.job_id),
                                (SELECT state FROM end_states e WHERE e.job_id = jobs.job_id)) AS resume,
                       COALESCE((SELECT crc32c FROM checkpoints k WHERE k.job_id = jobs.job_id),
                                (SELECT crc32c FROM end_states e WHERE e.job_id = jobs.job_id)) AS resume_crc,
                       COALESCE((SELECT next_sample FROM checkpoints k WHERE k.job_id = jobs.job_id),
                                (SELECT next_sample FROM end_states e WHERE e.job_id = jobs.job_id)) AS resume_sample",
        )
        .bind(&job_id)
        .bind(worker)
        .bind(now)
        .bind(&place.host)
        .bind(&place.slurm_job_id)
        .bind(place.slurm_task_id)
        .fetch_one(&mut *tx)
        .await?;
        tx.commit().await?;
        let checkpoint = row
            .try_get::<Option<Vec<u8>>, _>("resume")?
            .map(|bytes| -> Result<_> {
                Ok(checksum::verify(
                    &bytes,
                    row.try_get("resume_crc")?,
                    &job_id,
                    Blob::Checkpoint,
                    row.try_get("resume_sample")?,
                    None,
                )
                .map(|()| bytes))
            })
            .transpose()?;
        Ok(Some(Claimed {
            job: StoredJob::from_row(&row)?,
            checkpoint,
        }))
    }

    /// Marks this worker's running jobs alive, with their event counts.
    pub async fn heartbeat(&self, worker: &str, now: f64, events: &[(String, i64)]) -> Result<()> {
        let mut tx = self.write_tx().await?;
        sqlx::query(
            "UPDATE jobs SET heartbeat_at = ?2 WHERE claimed_by = ?1 AND state = 'running'",
        )
        .bind(worker)
        .bind(now)
        .execute(&mut *tx)
        .await?;
        for (job, ev) in events {
            sqlx::query("UPDATE jobs SET events = ?3 WHERE job_id = ?1 AND claimed_by = ?2")
                .bind(job)
                .bind(worker)
                .bind(ev)
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await?;
        Ok(())
    }
}

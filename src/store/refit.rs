//! Refitting: the stored runs of finished jobs read back, and their fits replaced in place
//! (`sweep refit`, after the fit code or its documented rules changed).

use super::{Distribution, FitRow, JOB_TABLES, Result, Store, StoredJob, upsert_fits};
use sqlx::Row;

impl Store {
    /// The finished jobs of a campaign (with `unfinished_too`, all its jobs) as the campaign
    /// planned them (parameters and the campaign's own run config), in plan order.
    pub async fn campaign_specs(
        &self,
        campaign: &str,
        unfinished_too: bool,
    ) -> Result<Vec<StoredJob>> {
        let rows = sqlx::query(
            "SELECT j.job_id, j.film, j.phi, j.n, j.d_c, j.seed, j.temperature0, j.boundary,
                    j.restitution, j.attempts,
                    (SELECT config FROM run_configs c WHERE c.config_id = cj.config_id) AS config
             FROM campaign_jobs cj JOIN jobs j ON j.job_id = cj.job_id AND (j.state = 'done' OR ?2)
             WHERE cj.campaign = ?1 ORDER BY cj.position",
        )
        .bind(campaign)
        .bind(unfinished_too)
        .fetch_all(self.pool())
        .await?;
        rows.iter().map(|r| Ok(StoredJob::from_row(r)?)).collect()
    }

    /// Replaces a finished job's fits under run config `config_id` and the given per-job
    /// distributions, in one transaction.
    pub async fn replace_fits(
        &self,
        job_id: &str,
        config_id: &str,
        fits: &[FitRow],
        distributions: &[Distribution],
    ) -> Result<()> {
        let mut tx = self.write_tx().await?;
        upsert_fits(&mut tx, job_id, config_id, fits).await?;
        for (idx, kind, data) in distributions {
            sqlx::query(
                "INSERT INTO distributions (job_id, idx, kind, data, crc32c) VALUES (?1, ?2, ?3, ?4, ?5)
                 ON CONFLICT DO UPDATE SET data = excluded.data, crc32c = excluded.crc32c",
            )
            .bind(job_id)
            .bind(idx)
            .bind(*kind)
            .bind(data)
            .bind(super::checksum::crc(data.as_bytes()))
            .execute(&mut *tx)
            .await?;
        }
        tx.commit().await?;
        Ok(())
    }
}

impl Store {
    /// Jobs whose ids are of the kind before schema 7 (hashed over the whole run config), with
    /// their run configs and states.
    pub async fn legacy_jobs(&self) -> Result<Vec<(StoredJob, super::JobState, f64)>> {
        let rows = sqlx::query(
            "SELECT j.job_id, j.film, j.phi, j.n, j.d_c, j.seed, j.temperature0, j.boundary,
                    j.restitution, j.attempts,
                    (SELECT config FROM run_configs c WHERE c.config_id = j.config_id) AS config,
                    j.state AS state, j.t_end_t0 AS t_end_t0
             FROM jobs j WHERE j.id_version < 2 ORDER BY j.job_id",
        )
        .fetch_all(self.pool())
        .await?;
        rows.iter()
            .map(|r| {
                Ok((
                    StoredJob::from_row(r)?,
                    r.try_get("state")?,
                    r.try_get("t_end_t0")?,
                ))
            })
            .collect()
    }

    /// Gives jobs their new ids in one transaction: each `(old, new)` of `renames` is renamed in
    /// every table; each `(old, survivor)` of `merged` (a job that is the same job as another
    /// under the new ids, with a shorter run) links its campaigns to the survivor and is deleted
    /// with its rows. Every job left is marked as having an id of the new kind.
    pub async fn reidentify(
        &self,
        renames: &[(String, String)],
        merged: &[(String, String)],
    ) -> Result<()> {
        let mut tx = self.write_tx().await?;
        sqlx::query("PRAGMA defer_foreign_keys = ON")
            .execute(&mut *tx)
            .await?;
        for (old, survivor) in merged {
            sqlx::query(
                "INSERT INTO campaign_jobs (campaign, job_id, position, config_id, t_end_t0, t_end,
                   stop_temperature)
                 SELECT campaign, ?2, position, config_id, t_end_t0, t_end, stop_temperature
                 FROM campaign_jobs WHERE job_id = ?1 AND true ON CONFLICT DO NOTHING",
            )
            .bind(old)
            .bind(survivor)
            .execute(&mut *tx)
            .await?;
            for table in JOB_TABLES {
                sqlx::query(sqlx::AssertSqlSafe(format!(
                    "DELETE FROM {table} WHERE job_id = ?1"
                )))
                .bind(old)
                .execute(&mut *tx)
                .await?;
            }
            sqlx::query("DELETE FROM jobs WHERE job_id = ?1")
                .bind(old)
                .execute(&mut *tx)
                .await?;
        }
        for (old, new) in renames {
            sqlx::query("UPDATE jobs SET job_id = ?2 WHERE job_id = ?1")
                .bind(old)
                .bind(new)
                .execute(&mut *tx)
                .await?;
            for table in JOB_TABLES {
                sqlx::query(sqlx::AssertSqlSafe(format!(
                    "UPDATE {table} SET job_id = ?2 WHERE job_id = ?1"
                )))
                .bind(old)
                .bind(new)
                .execute(&mut *tx)
                .await?;
            }
        }
        sqlx::query("UPDATE jobs SET id_version = 2 WHERE id_version < 2")
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(())
    }
}

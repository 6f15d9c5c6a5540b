//! Refitting: the stored runs of finished jobs read back, and their fits replaced in place
//! (`sweep refit`, after the fit code or its documented rules changed).

use super::{Distribution, FitRow, Result, Store, StoredJob, upsert_fits};

impl Store {
    /// The finished jobs of a campaign (with `unfinished_too`, all its jobs) as they were planned
    /// (parameters and run config), in plan order.
    pub async fn campaign_specs(
        &self,
        campaign: &str,
        unfinished_too: bool,
    ) -> Result<Vec<StoredJob>> {
        let rows = sqlx::query(
            "SELECT j.job_id, j.film, j.phi, j.n, j.d_c, j.seed, j.temperature0, j.boundary,
                    j.restitution, j.attempts,
                    (SELECT config FROM run_configs c WHERE c.config_id = j.config_id)
             FROM campaign_jobs cj JOIN jobs j ON j.job_id = cj.job_id AND (j.state = 'done' OR ?2)
             WHERE cj.campaign = ?1 ORDER BY cj.position",
        )
        .bind(campaign)
        .bind(unfinished_too)
        .fetch_all(self.pool())
        .await?;
        Ok(rows.iter().map(StoredJob::from_row).collect())
    }

    /// Replaces a finished job's fits and the given per-job distributions, in one transaction.
    pub async fn replace_fits(
        &self,
        job_id: &str,
        fits: &[FitRow],
        distributions: &[Distribution],
    ) -> Result<()> {
        let mut tx = self.write_tx().await?;
        upsert_fits(&mut tx, job_id, fits).await?;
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

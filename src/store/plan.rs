//! Planning: a campaign's jobs and run configs added, stored jobs given a new run, jobs reset
//! to run again from the start.

use super::{CampaignRun, JobRow, PlanCounts, Provenance, RESULT_TABLES, Result, Retarget, Store};
use sqlx::{QueryBuilder, Sqlite, Transaction};

impl Store {
    /// Adds a campaign's jobs and their run configs ((id, JSON) pairs), records the campaign's
    /// own run of each job (`run`: its config, end and stopping temperature, replacing what an
    /// earlier plan of the campaign set), and gives the stored jobs in `retarget` their new run.
    /// Jobs already stored are otherwise kept as they are.
    pub async fn plan(
        &self,
        campaign: &str,
        description: Option<&str>,
        configs: &[(String, String)],
        jobs: &[JobRow],
        run: &CampaignRun,
        retarget: &[Retarget],
        prov: &Provenance,
    ) -> Result<PlanCounts> {
        let mut tx = self.write_tx().await?;
        for (id, config) in configs {
            sqlx::query(
                "INSERT INTO run_configs (config_id, config) VALUES (?1, ?2) ON CONFLICT DO NOTHING",
            )
            .bind(id)
            .bind(config)
            .execute(&mut *tx)
            .await?;
        }
        sqlx::query(
            "INSERT INTO campaigns (name, description, created_at, threads)
             VALUES (?1, ?2, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), ?3)
             ON CONFLICT (name) DO UPDATE SET description = COALESCE(excluded.description, description),
                                              threads = excluded.threads",
        )
        .bind(campaign)
        .bind(description)
        .bind(run.threads)
        .execute(&mut *tx)
        .await?;
        let (start, links_before): (i64, i64) = sqlx::query_as(
            "SELECT COALESCE(MAX(position) + 1, 0), COUNT(*) FROM campaign_jobs WHERE campaign = ?1",
        )
        .bind(campaign)
        .fetch_one(&mut *tx)
        .await?;
        let mut inserted_jobs = 0u64;
        // Inserted in job-id order, so that the B-trees keyed by job id grow at their right
        // edge instead of at random pages; the position keeps the file's grid order.
        let mut order: Vec<(usize, &JobRow)> = jobs.iter().enumerate().collect();
        order.sort_unstable_by(|a, b| a.1.job_id.cmp(&b.1.job_id));
        // 14 values per row: 1000 rows stay far below SQLite's 32766 bound variables.
        for chunk in order.chunks(1000) {
            let mut q = QueryBuilder::<Sqlite>::new(
                "INSERT INTO jobs (job_id, film, phi, n, d_c, seed, temperature0, boundary, \
                 restitution, t_end_t0, t0_theory, config_id, priority, id_version) ",
            );
            q.push_values(chunk, |mut b, (_, j)| {
                b.push_bind(j.job_id.clone())
                    .push_bind(j.film)
                    .push_bind(j.phi)
                    .push_bind(j.n as i64)
                    .push_bind(j.d_c)
                    .push_bind(j.seed as i64)
                    .push_bind(j.temperature0)
                    .push_bind(j.boundary)
                    .push_bind(j.restitution)
                    .push_bind(j.t_end_t0)
                    .push_bind(j.t0_theory)
                    .push_bind(j.config_id.clone())
                    .push_bind(j.n as f64 * j.t_end_t0)
                    .push_bind(2i64);
            });
            q.push(" ON CONFLICT (job_id) DO NOTHING");
            inserted_jobs += q.build().execute(&mut *tx).await?.rows_affected();

            let mut q = QueryBuilder::<Sqlite>::new(
                "INSERT INTO campaign_jobs (campaign, job_id, position, config_id, t_end_t0, t_end, \
                 stop_temperature) ",
            );
            q.push_values(chunk, |mut b, (i, j)| {
                b.push_bind(campaign)
                    .push_bind(j.job_id.clone())
                    .push_bind(start + *i as i64)
                    .push_bind(run.config_id.clone())
                    .push_bind(run.t_end_t0)
                    .push_bind(run.t_end_t0 * j.t0_theory)
                    .push_bind(run.stop_temperature);
            });
            q.push(
                " ON CONFLICT DO UPDATE SET config_id = excluded.config_id, \
                 t_end_t0 = excluded.t_end_t0, t_end = excluded.t_end, \
                 stop_temperature = excluded.stop_temperature",
            );
            q.build().execute(&mut *tx).await?;
        }
        // An upsert counts the rows it updated too: the new links are those not there before.
        let after: i64 =
            sqlx::query_scalar("SELECT COUNT(*) FROM campaign_jobs WHERE campaign = ?1")
                .bind(campaign)
                .fetch_one(&mut *tx)
                .await?;
        let linked = (after - links_before) as u64;
        for r in retarget {
            retarget_job(&mut tx, r).await?;
        }
        sqlx::query(
            "INSERT INTO plans (campaign, file, file_text, sweep_version, git_commit, host, planned_at, \
             jobs_total, jobs_new) VALUES (?1, ?2, ?3, ?4, ?5, ?6, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), ?7, ?8)",
        )
        .bind(campaign)
        .bind(&prov.file)
        .bind(&prov.file_text)
        .bind(&prov.sweep_version)
        .bind(&prov.git_commit)
        .bind(&prov.host)
        .bind(jobs.len() as i64)
        .bind(linked as i64)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(PlanCounts {
            total: jobs.len() as u64,
            new: linked,
            shared: linked.saturating_sub(inserted_jobs),
        })
    }
    /// Runs the jobs again from t = 0, each to its new run: every result they stored (samples,
    /// distributions, frames, fits, checkpoint, end state) is deleted and they are queued.
    pub async fn reset_jobs(&self, jobs: &[Retarget]) -> Result<()> {
        let mut tx = self.write_tx().await?;
        for r in jobs {
            retarget_job(&mut tx, r).await?;
            for table in RESULT_TABLES {
                sqlx::query(sqlx::AssertSqlSafe(format!(
                    "DELETE FROM {table} WHERE job_id = ?1"
                )))
                .bind(&r.job_id)
                .execute(&mut *tx)
                .await?;
            }
            sqlx::query(
                "UPDATE jobs SET state = 'pending', claimed_by = NULL, error = NULL, events = 0,
                   finished_at = NULL WHERE job_id = ?1 AND state != 'running'",
            )
            .bind(&r.job_id)
            .execute(&mut *tx)
            .await?;
        }
        tx.commit().await?;
        Ok(())
    }
}

/// Gives a stored job a new run: its run config and end; with `extend`, a finished job goes
/// back to the queue to continue from its end state, its samples from index `keep` on moved
/// aside (index -2 - idx) with their distributions and frames: the last sample of a run whose
/// end is no sample time of the longer run, kept for the campaigns that end there.
async fn retarget_job(tx: &mut Transaction<'static, Sqlite>, r: &Retarget) -> Result<()> {
    sqlx::query(
        "UPDATE jobs SET config_id = ?2, t_end_t0 = ?3, priority = n * ?3 WHERE job_id = ?1",
    )
    .bind(&r.job_id)
    .bind(&r.config_id)
    .bind(r.t_end_t0)
    .execute(&mut **tx)
    .await?;
    if !r.extend {
        return Ok(());
    }
    for table in ["distributions", "snapshots", "samples"] {
        sqlx::query(sqlx::AssertSqlSafe(format!(
            "UPDATE {table} SET idx = -2 - idx WHERE job_id = ?1 AND idx >= ?2"
        )))
        .bind(&r.job_id)
        .bind(r.keep)
        .execute(&mut **tx)
        .await?;
    }
    if r.park_frame {
        sqlx::query("UPDATE snapshots SET idx = -2 - idx WHERE job_id = ?1 AND idx = ?2 - 1")
            .bind(&r.job_id)
            .bind(r.keep)
            .execute(&mut **tx)
            .await?;
    }
    sqlx::query(
        "UPDATE jobs SET state = 'pending', claimed_by = NULL, error = NULL
         WHERE job_id = ?1 AND state = 'done'",
    )
    .bind(&r.job_id)
    .execute(&mut **tx)
    .await?;
    Ok(())
}

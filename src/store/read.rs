//! Bulk reads of one campaign for the report: plain rows, each in one query.

use super::checksum::{self, Blob};
use super::{Result, SampleRow, Store, StoreError};
use sqlx::Row;

/// A job of a campaign as the report needs it.
#[derive(Clone, Debug, PartialEq)]
pub struct JobInfo {
    pub job_id: String,
    pub film: String,
    pub phi: f64,
    pub n: i64,
    pub d_c: f64,
    pub seed: i64,
    pub temperature0: f64,
    pub boundary: String,
    pub restitution: f64,
    pub t0_theory: f64,
    pub t_end_t0: f64,
    pub state: String,
    pub cpu_seconds: f64,
    /// When it finished (UTC, ISO 8601), for a finished job.
    pub finished_at: Option<String>,
}

/// A stored fit of a job.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredFit {
    pub job_id: String,
    pub name: String,
    pub value: Option<f64>,
    pub stderr: Option<f64>,
    /// Where the fit's window starts (in its independent variable).
    pub window_lo: Option<f64>,
    pub reason: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct PlanInfo {
    pub file: String,
    pub file_text: String,
    pub sweep_version: String,
    pub git_commit: Option<String>,
    pub host: String,
    pub planned_at: String,
    pub jobs_total: i64,
    pub jobs_new: i64,
}

impl Store {
    pub async fn campaign_description(&self, campaign: &str) -> Result<Option<String>> {
        Ok(
            sqlx::query_scalar("SELECT description FROM campaigns WHERE name = ?1")
                .bind(campaign)
                .fetch_optional(self.pool())
                .await?
                .flatten(),
        )
    }

    pub async fn campaign_jobs(&self, campaign: &str) -> Result<Vec<JobInfo>> {
        let rows = sqlx::query(
            "SELECT j.job_id, j.film, j.phi, j.n, j.d_c, j.seed, j.temperature0, j.t0_theory, j.t_end_t0,
                    j.state, j.cpu_seconds, j.boundary, j.restitution, j.finished_at
             FROM campaign_jobs cj JOIN jobs j ON j.job_id = cj.job_id
             WHERE cj.campaign = ?1 ORDER BY cj.position",
        )
        .bind(campaign)
        .fetch_all(self.pool())
        .await?;
        Ok(rows
            .iter()
            .map(|r| JobInfo {
                job_id: r.get(0),
                film: r.get(1),
                phi: r.get(2),
                n: r.get(3),
                d_c: r.get(4),
                seed: r.get(5),
                temperature0: r.get(6),
                t0_theory: r.get(7),
                t_end_t0: r.get(8),
                state: r.get(9),
                cpu_seconds: r.get(10),
                boundary: r.get(11),
                restitution: r.get(12),
                finished_at: r.get(13),
            })
            .collect())
    }

    /// Samples of the campaign's finished jobs, by job and index.
    pub async fn campaign_samples(&self, campaign: &str) -> Result<Vec<(String, SampleRow)>> {
        self.campaign_samples_of(campaign, false).await
    }

    /// As [`Store::campaign_samples`]; with `unfinished_too`, also the samples stored so far of
    /// jobs that are not done.
    pub async fn campaign_samples_of(
        &self,
        campaign: &str,
        unfinished_too: bool,
    ) -> Result<Vec<(String, SampleRow)>> {
        let rows = sqlx::query(
            "SELECT s.job_id, s.idx, s.t, s.t_over_t0, s.temperature, s.t_trans, s.t_rot, s.t_int,
                    s.f_trans, s.f_rot, s.f_int, s.n_clusters, s.mean_mass, s.largest_mass,
                    s.largest_fraction, s.spanning, s.coordination, s.coordination_largest, s.events,
                    s.core_collisions, s.bond_formations, s.captures, s.ruptures, s.dc_reflections,
                    s.wall_hits, s.cell_crossings, s.list_exits
             FROM campaign_jobs cj JOIN jobs j ON j.job_id = cj.job_id AND (j.state = 'done' OR ?2)
             JOIN samples s ON s.job_id = j.job_id
             WHERE cj.campaign = ?1 ORDER BY s.job_id, s.idx",
        )
        .bind(campaign)
        .bind(unfinished_too)
        .fetch_all(self.pool())
        .await?;
        Ok(rows
            .iter()
            .map(|r| {
                let mut counters = [0i64; 9];
                for (k, c) in counters.iter_mut().enumerate() {
                    *c = r.get(18 + k);
                }
                (
                    r.get(0),
                    SampleRow {
                        idx: r.get(1),
                        t: r.get(2),
                        t_over_t0: r.get(3),
                        temperature: r.get(4),
                        t_trans: r.get(5),
                        t_rot: r.get(6),
                        t_int: r.get(7),
                        f_trans: r.get(8),
                        f_rot: r.get(9),
                        f_int: r.get(10),
                        n_clusters: r.get(11),
                        mean_mass: r.get(12),
                        largest_mass: r.get(13),
                        largest_fraction: r.get(14),
                        spanning: r.get(15),
                        coordination: r.get(16),
                        coordination_largest: r.get(17),
                        counters,
                    },
                )
            })
            .collect())
    }

    /// Distributions of one kind of the campaign's finished jobs whose sample time lies in
    /// [from_t0, to_t0) t0 (per-job kinds, idx = -1, are always included): (job, idx, JSON).
    pub async fn campaign_distributions(
        &self,
        campaign: &str,
        kind: &str,
        from_t0: f64,
        to_t0: f64,
    ) -> Result<Vec<(String, i64, String)>> {
        self.campaign_distributions_of(campaign, kind, from_t0, to_t0, false)
            .await
    }

    /// As [`Store::campaign_distributions`]; with `unfinished_too`, also those stored so far of
    /// jobs that are not done.
    pub async fn campaign_distributions_of(
        &self,
        campaign: &str,
        kind: &str,
        from_t0: f64,
        to_t0: f64,
        unfinished_too: bool,
    ) -> Result<Vec<(String, i64, String)>> {
        let rows = sqlx::query(
            "SELECT d.job_id, d.idx, d.data, d.crc32c
             FROM campaign_jobs cj JOIN jobs j ON j.job_id = cj.job_id AND (j.state = 'done' OR ?5)
             JOIN distributions d ON d.job_id = j.job_id AND d.kind = ?2
             LEFT JOIN samples s ON s.job_id = d.job_id AND s.idx = d.idx
             WHERE cj.campaign = ?1 AND (d.idx < 0 OR (s.t_over_t0 >= ?3 AND s.t_over_t0 < ?4))
             ORDER BY d.job_id, d.idx",
        )
        .bind(campaign)
        .bind(kind)
        .bind(from_t0)
        .bind(to_t0)
        .bind(unfinished_too)
        .fetch_all(self.pool())
        .await?;
        rows.iter()
            .map(|r| {
                let (job, idx, data): (String, i64, String) = (r.get(0), r.get(1), r.get(2));
                checksum::verify(
                    data.as_bytes(),
                    r.get(3),
                    &job,
                    Blob::Distribution,
                    Some(idx),
                    Some(kind),
                )
                .map_err(StoreError::Damaged)?;
                Ok((job, idx, data))
            })
            .collect()
    }

    pub async fn campaign_fits(&self, campaign: &str) -> Result<Vec<StoredFit>> {
        let rows = sqlx::query(
            "SELECT f.job_id, f.name, f.value, f.stderr, f.reason, f.window_lo
             FROM campaign_jobs cj JOIN jobs j ON j.job_id = cj.job_id AND j.state = 'done'
             JOIN fits f ON f.job_id = j.job_id
             WHERE cj.campaign = ?1",
        )
        .bind(campaign)
        .fetch_all(self.pool())
        .await?;
        Ok(rows
            .iter()
            .map(|r| StoredFit {
                job_id: r.get(0),
                name: r.get(1),
                value: r.get(2),
                stderr: r.get(3),
                reason: r.get(4),
                window_lo: r.get(5),
            })
            .collect())
    }

    pub async fn campaign_plans(&self, campaign: &str) -> Result<Vec<PlanInfo>> {
        let rows = sqlx::query(
            "SELECT file, file_text, sweep_version, git_commit, host, planned_at, jobs_total, jobs_new
             FROM plans WHERE campaign = ?1 ORDER BY plan_id",
        )
        .bind(campaign)
        .fetch_all(self.pool())
        .await?;
        Ok(rows
            .iter()
            .map(|r| PlanInfo {
                file: r.get(0),
                file_text: r.get(1),
                sweep_version: r.get(2),
                git_commit: r.get(3),
                host: r.get(4),
                planned_at: r.get(5),
                jobs_total: r.get(6),
                jobs_new: r.get(7),
            })
            .collect())
    }
}

/// A stored frame's place: (job, sample index, time, particles).
pub type FrameRef = (String, i64, f64, i64);

impl Store {
    /// Job ids that start with `prefix` (a user may type a unique prefix).
    pub async fn jobs_with_prefix(&self, prefix: &str) -> Result<Vec<String>> {
        let pattern = format!("{}%", prefix.replace(['%', '_'], ""));
        Ok(sqlx::query_scalar(
            "SELECT job_id FROM jobs WHERE job_id LIKE ?1 ORDER BY job_id LIMIT 10",
        )
        .bind(pattern)
        .fetch_all(self.pool())
        .await?)
    }

    pub async fn job_t0_theory(&self, job_id: &str) -> Result<Option<f64>> {
        Ok(
            sqlx::query_scalar("SELECT t0_theory FROM jobs WHERE job_id = ?1")
                .bind(job_id)
                .fetch_optional(self.pool())
                .await?,
        )
    }

    /// The frames stored for a job, in time order.
    pub async fn frames_of(&self, job_id: &str) -> Result<Vec<FrameRef>> {
        let rows =
            sqlx::query("SELECT job_id, idx, t, n FROM snapshots WHERE job_id = ?1 ORDER BY idx")
                .bind(job_id)
                .fetch_all(self.pool())
                .await?;
        Ok(rows
            .iter()
            .map(|r| (r.get(0), r.get(1), r.get(2), r.get(3)))
            .collect())
    }

    /// A stored frame's bytes, checked against their checksum: a damaged frame is
    /// [`StoreError::Damaged`], never handed out.
    pub async fn frame(&self, job_id: &str, idx: i64) -> Result<Option<Vec<u8>>> {
        let row = sqlx::query("SELECT frame, crc32c FROM snapshots WHERE job_id = ?1 AND idx = ?2")
            .bind(job_id)
            .bind(idx)
            .fetch_optional(self.pool())
            .await?;
        let Some(row) = row else { return Ok(None) };
        let bytes: Vec<u8> = row.get(0);
        checksum::verify(&bytes, row.get(1), job_id, Blob::Frame, Some(idx), None)
            .map_err(StoreError::Damaged)?;
        Ok(Some(bytes))
    }

    /// The frames of a campaign's finished jobs (without their bytes).
    pub async fn campaign_frames(&self, campaign: &str) -> Result<Vec<FrameRef>> {
        let rows = sqlx::query(
            "SELECT s.job_id, s.idx, s.t, s.n FROM campaign_jobs cj
             JOIN jobs j ON j.job_id = cj.job_id AND j.state = 'done'
             JOIN snapshots s ON s.job_id = j.job_id
             WHERE cj.campaign = ?1 ORDER BY s.job_id, s.idx",
        )
        .bind(campaign)
        .fetch_all(self.pool())
        .await?;
        Ok(rows
            .iter()
            .map(|r| (r.get(0), r.get(1), r.get(2), r.get(3)))
            .collect())
    }
}

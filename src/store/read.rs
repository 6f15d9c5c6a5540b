//! Bulk reads of one campaign for the report: plain rows, each in one query.

use super::JobId;
use super::checksum::{self, Blob};
use super::{Damage, Result, SampleRow, Store, StoreError};
use futures_util::TryStreamExt;
use sqlx::Row;

/// A job of a campaign as the report needs it.
#[derive(Clone, Debug, PartialEq, sqlx::FromRow)]
pub struct JobInfo {
    pub job_id: JobId,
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
    pub state: super::JobState,
    pub cpu_seconds: f64,
    /// When it finished (UTC, ISO 8601), for a finished job.
    pub finished_at: Option<String>,
}

/// A stored fit of a job.
#[derive(Clone, Debug, PartialEq, sqlx::FromRow)]
pub struct StoredFit {
    pub job_id: JobId,
    pub name: String,
    pub value: Option<f64>,
    pub stderr: Option<f64>,
    /// Where the fit's window starts (in its independent variable).
    pub window_lo: Option<f64>,
    pub reason: Option<String>,
}

#[derive(Clone, Debug, PartialEq, sqlx::FromRow)]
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

/// Which of a job's samples a distribution is read at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Window {
    /// The samples with from_t0 <= t / t0 < to_t0.
    Times(f64, f64),
    /// The last sample the campaign sees.
    Last,
}

/// A list of job ids as the JSON array `campaign_view!` keeps to.
fn job_list(jobs: &[String]) -> String {
    serde_json::to_string(jobs).expect("strings serialise")
}

impl Store {
    /// Threads per job of `campaign`, or the most of any campaign's (1 without campaigns).
    pub async fn campaign_threads(&self, campaign: Option<&str>) -> Result<i64> {
        Ok(sqlx::query_scalar(
            "SELECT COALESCE(MAX(threads), 1) FROM campaigns WHERE ?1 IS NULL OR name = ?1",
        )
        .bind(campaign)
        .fetch_one(&self.pool)
        .await?)
    }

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
        Ok(sqlx::query_as::<_, JobInfo>(concat!(
            "SELECT j.job_id AS job_id, j.film AS film, j.phi AS phi, j.n AS n, j.d_c AS d_c,
                    j.seed AS seed, j.temperature0 AS temperature0, j.t0_theory AS t0_theory,
                    cj.t_end_t0 AS t_end_t0,
                    CASE WHEN j.state <> 'done' AND ",
            fitted_for_campaign!(),
            " THEN 'done' ELSE j.state END AS state,
                    j.cpu_seconds AS cpu_seconds, j.boundary AS boundary,
                    j.restitution AS restitution, j.finished_at AS finished_at
             FROM campaign_jobs cj JOIN jobs j ON j.job_id = cj.job_id
             WHERE cj.campaign = ?1 ORDER BY cj.position"
        ))
        .bind(campaign)
        .fetch_all(self.pool())
        .await?)
    }

    /// Samples of the campaign's finished jobs, by job and index.
    pub async fn campaign_samples(
        &self,
        campaign: &str,
        same_time: f64,
    ) -> Result<Vec<(String, SampleRow)>> {
        self.samples_of(campaign, false, None, same_time).await
    }

    /// As [`Store::campaign_samples`]; with `unfinished_too`, also the samples stored so far of
    /// jobs that are not done.
    pub async fn campaign_samples_of(
        &self,
        campaign: &str,
        unfinished_too: bool,
        same_time: f64,
    ) -> Result<Vec<(String, SampleRow)>> {
        self.samples_of(campaign, unfinished_too, None, same_time)
            .await
    }

    /// As [`Store::campaign_samples`], of those of `jobs` only (the campaign's finished jobs
    /// among them), in the same order.
    pub async fn campaign_samples_in(
        &self,
        campaign: &str,
        jobs: &[String],
        same_time: f64,
    ) -> Result<Vec<(String, SampleRow)>> {
        self.samples_of(campaign, false, Some(jobs), same_time)
            .await
    }

    async fn samples_of(
        &self,
        campaign: &str,
        unfinished_too: bool,
        jobs: Option<&[String]>,
        same_time: f64,
    ) -> Result<Vec<(String, SampleRow)>> {
        macro_rules! select {
            () => {
                "SELECT s.job_id AS job_id, s.pos AS idx, s.t, s.t_over_t0, s.temperature, s.t_trans,
                        s.t_rot, s.t_int, s.f_trans, s.f_rot, s.f_int, s.n_clusters, s.mean_mass,
                        s.largest_mass, s.largest_fraction, s.spanning, s.box_long,
                        s.coordination, s.coordination_largest, s.events, s.core_collisions, s.bond_formations,
                        s.captures, s.ruptures, s.dc_reflections, s.wall_hits, s.cell_crossings,
                        s.list_exits
                 FROM v s ORDER BY s.job_id, s.pos"
            };
        }
        let sql = match jobs {
            None => concat!(campaign_view!("?3"), select!()),
            Some(_) => concat!(campaign_view!("?3", "?4"), select!()),
        };
        let mut q = sqlx::query(sql)
            .bind(campaign)
            .bind(unfinished_too)
            .bind(same_time);
        if let Some(jobs) = jobs {
            q = q.bind(job_list(jobs));
        }
        // Each row made a sample as it comes: the driver's rows are not all held at once.
        let mut rows = q.fetch(self.pool());
        let mut out = vec![];
        while let Some(r) = rows.try_next().await? {
            out.push((r.try_get("job_id")?, sqlx::FromRow::from_row(&r)?));
        }
        Ok(out)
    }

    /// Distributions of one kind of the campaign's finished jobs whose sample time lies in
    /// [from_t0, to_t0) t0 (per-job kinds, idx = -1, are always included): (job, idx, JSON).
    pub async fn campaign_distributions(
        &self,
        campaign: &str,
        kind: &str,
        from_t0: f64,
        to_t0: f64,
        same_time: f64,
    ) -> Result<Vec<(String, i64, String)>> {
        self.campaign_distributions_of(campaign, kind, from_t0, to_t0, false, same_time)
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
        same_time: f64,
    ) -> Result<Vec<(String, i64, String)>> {
        // Per-job rows (-1) of the campaign's jobs, and the rows of the samples it sees (by
        // their place in its view). The final state's kinds are kept at the last sample of each
        // run: the campaign gets those of its own end, as per-job rows.
        let rows = sqlx::query(concat!(
            campaign_view!("?6"),
            "SELECT job_id, idx, data, crc32c FROM (
               SELECT d.job_id, -1 AS idx, d.data, d.crc32c FROM cjobs c
               JOIN distributions d ON d.job_id = c.job_id AND d.kind = ?3 AND d.idx = -1
               UNION ALL
               SELECT d.job_id, CASE WHEN ?3 IN ('box_counts', 'partial_clusters') THEN -1
                                     ELSE s.pos END, d.data, d.crc32c
               FROM v s JOIN distributions d ON d.job_id = s.job_id AND d.idx = s.idx AND d.kind = ?3
               WHERE CASE WHEN ?3 IN ('box_counts', 'partial_clusters') THEN s.pos = s.last
                          ELSE s.t_over_t0 >= ?4 AND s.t_over_t0 < ?5 END)
             ORDER BY job_id, idx"
        ))
        .bind(campaign)
        .bind(unfinished_too)
        .bind(kind)
        .bind(from_t0)
        .bind(to_t0)
        .bind(same_time)
        .fetch_all(self.pool())
        .await?;
        rows.iter()
            .map(|r| {
                let (job, idx, data): (String, i64, String) =
                    (r.try_get("job_id")?, r.try_get("idx")?, r.try_get("data")?);
                checksum::verify(
                    data.as_bytes(),
                    r.try_get("crc32c")?,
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

    /// As [`Store::campaign_distributions`] for each of `kinds` at its samples, of those of
    /// `jobs` only (the campaign's finished jobs among them), in one query: one list per kind,
    /// in the order of `kinds`, each in the order of `campaign_distributions`.
    pub async fn campaign_distributions_in(
        &self,
        campaign: &str,
        kinds: &[(&str, Window)],
        jobs: &[String],
        same_time: f64,
    ) -> Result<Vec<Vec<(String, i64, String)>>> {
        // Each kind's samples as {kind: [from, to, last]}, an infinite end as null.
        let finite = |x: f64| x.is_finite().then_some(x);
        let windows: serde_json::Map<String, serde_json::Value> = kinds
            .iter()
            .map(|&(k, w)| {
                let w = match w {
                    Window::Times(lo, hi) => serde_json::json!([finite(lo), finite(hi), false]),
                    Window::Last => serde_json::json!([null, null, true]),
                };
                (k.to_string(), w)
            })
            .collect();
        // One row per job, its distributions packed as a JSON array of [kind, idx, crc32c,
        // data] in (idx, kind) order: a few hundred rows a chunk instead of tens of thousands,
        // each of which costs the driver far more than its bytes.
        let rows = sqlx::query(concat!(
            campaign_view!("?3", "?4"),
            ", w AS MATERIALIZED (SELECT key AS kind, json_extract(value, '$[0]') AS lo,
                          json_extract(value, '$[1]') AS hi, json_extract(value, '$[2]') AS last
                   FROM json_each(?5))
             SELECT job_id, json_group_array(json_array(kind, idx, crc32c, data)
                                             ORDER BY idx, kind) AS packed FROM (
               SELECT d.job_id, -1 AS idx, d.kind, d.data, d.crc32c FROM cjobs c
               JOIN distributions d ON d.job_id = c.job_id AND d.idx = -1
               JOIN w ON w.kind = d.kind
               UNION ALL
               SELECT d.job_id, CASE WHEN d.kind IN ('box_counts', 'partial_clusters') THEN -1
                                     ELSE s.pos END, d.kind, d.data, d.crc32c
               FROM v s JOIN distributions d ON d.job_id = s.job_id AND d.idx = s.idx
               JOIN w ON w.kind = d.kind
               WHERE CASE WHEN d.kind IN ('box_counts', 'partial_clusters') OR w.last
                          THEN s.pos = s.last
                          ELSE (w.lo IS NULL OR s.t_over_t0 >= w.lo)
                               AND (w.hi IS NULL OR s.t_over_t0 < w.hi) END)
             GROUP BY job_id ORDER BY job_id"
        ))
        .bind(campaign)
        .bind(false)
        .bind(same_time)
        .bind(job_list(jobs))
        .bind(serde_json::Value::Object(windows).to_string());
        let mut rows = rows.fetch(self.pool());
        let mut out: Vec<Vec<(String, i64, String)>> = kinds.iter().map(|_| vec![]).collect();
        while let Some(r) = rows.try_next().await? {
            let (job, packed): (String, String) = (r.try_get("job_id")?, r.try_get("packed")?);
            let entries: Vec<(String, i64, Option<i64>, String)> = serde_json::from_str(&packed)
                .map_err(|e| {
                    StoreError::Damaged(Damage {
                        job_id: job.as_str().into(),
                        what: Blob::Distribution,
                        idx: None,
                        kind: None,
                        detail: format!("its distributions cannot be read back: {e}"),
                    })
                })?;
            for (kind, idx, crc, data) in entries {
                checksum::verify(
                    data.as_bytes(),
                    crc,
                    &job,
                    Blob::Distribution,
                    Some(idx),
                    Some(&kind),
                )
                .map_err(StoreError::Damaged)?;
                if let Some(k) = kinds.iter().position(|w| w.0 == kind) {
                    out[k].push((job.clone(), idx, data));
                }
            }
        }
        Ok(out)
    }

    /// The campaign's own fits of its jobs: those made with its run config.
    pub async fn campaign_fits(&self, campaign: &str) -> Result<Vec<StoredFit>> {
        Ok(sqlx::query_as::<_, StoredFit>(
            "SELECT f.job_id AS job_id, f.name AS name, f.value AS value, f.stderr AS stderr,
                    f.reason AS reason, f.window_lo AS window_lo
             FROM campaign_jobs cj
             JOIN fits f ON f.job_id = cj.job_id AND f.config_id = cj.config_id
             WHERE cj.campaign = ?1",
        )
        .bind(campaign)
        .fetch_all(self.pool())
        .await?)
    }

    pub async fn campaign_plans(&self, campaign: &str) -> Result<Vec<PlanInfo>> {
        Ok(sqlx::query_as::<_, PlanInfo>(
            "SELECT file, file_text, sweep_version, git_commit, host, planned_at, jobs_total, jobs_new
             FROM plans WHERE campaign = ?1 ORDER BY plan_id",
        )
        .bind(campaign)
        .fetch_all(self.pool())
        .await?)
    }
}

/// The frames a campaign sees, from its view `v`: at its samples, and at its end when kept aside.
/// The places of the jobs' frames are read first, one search of `snapshots` a job: a frame's
/// row is kilobytes, more than a page holds, and in a table without rowid every comparison of
/// a search reads the whole row, so searching it once for each sample (twice, for the end's
/// frame) took 15 times as long for a campaign of 10^4 jobs.
macro_rules! frames_select {
    () => {
        ", fr AS MATERIALIZED (
           SELECT f.job_id, f.idx, f.t, f.n FROM cjobs c JOIN snapshots f ON f.job_id = c.job_id)
         SELECT f.job_id AS job_id, f.idx AS idx, f.t AS t, f.n AS n FROM v s
         JOIN fr f ON f.job_id = s.job_id
           AND (f.idx = s.idx OR (f.idx = -2 - s.idx AND s.idx >= 0 AND s.pos = s.last))
         ORDER BY f.job_id, s.pos"
    };
}

/// A stored frame's place: (job, sample index, time, particles).
pub type FrameRef = (String, i64, f64, i64);

/// A [`FrameRef`] from a row with the columns job_id, idx, t and n.
fn frame_ref(r: &sqlx::sqlite::SqliteRow) -> Result<FrameRef> {
    Ok((
        r.try_get("job_id")?,
        r.try_get("idx")?,
        r.try_get("t")?,
        r.try_get("n")?,
    ))
}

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
        rows.iter().map(frame_ref).collect()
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
        let bytes: Vec<u8> = row.try_get("frame")?;
        checksum::verify(
            &bytes,
            row.try_get("crc32c")?,
            job_id,
            Blob::Frame,
            Some(idx),
            None,
        )
        .map_err(StoreError::Damaged)?;
        Ok(Some(bytes))
    }

    /// The frames of a campaign's finished jobs that it sees (without their bytes): those at its
    /// samples, and the frame of its end kept aside when a job was extended past it.
    pub async fn campaign_frames(&self, campaign: &str, same_time: f64) -> Result<Vec<FrameRef>> {
        let rows = sqlx::query(concat!(campaign_view!("?3"), frames_select!()))
            .bind(campaign)
            .bind(false)
            .bind(same_time)
            .fetch_all(self.pool())
            .await?;
        rows.iter().map(frame_ref).collect()
    }

    /// As [`Store::campaign_frames`], of those of `jobs` only, in the same order.
    pub async fn campaign_frames_in(
        &self,
        campaign: &str,
        jobs: &[String],
        same_time: f64,
    ) -> Result<Vec<FrameRef>> {
        let rows = sqlx::query(concat!(campaign_view!("?3", "?4"), frames_select!()))
            .bind(campaign)
            .bind(false)
            .bind(same_time)
            .bind(job_list(jobs))
            .fetch_all(self.pool())
            .await?;
        rows.iter().map(frame_ref).collect()
    }
}

/// One job's row of the `exponents` view: its parameters and its campaign's own fits (a fit
/// that failed, or a value the job does not have, is `None`). Read by column name.
#[derive(Clone, Debug, PartialEq, sqlx::FromRow)]
pub struct JobExponents {
    pub campaign: String,
    pub job_id: JobId,
    pub film: String,
    pub phi: f64,
    pub n: i64,
    pub d_c: f64,
    pub seed: i64,
    pub temperature0: f64,
    pub boundary: String,
    pub restitution: f64,
    pub t_end_t0: f64,
    pub t0: Option<f64>,
    pub t0_err: Option<f64>,
    pub t0_theory: f64,
    pub gamma: Option<f64>,
    pub gamma_err: Option<f64>,
    pub d_f: Option<f64>,
    pub d_f_err: Option<f64>,
    pub d_f_box: Option<f64>,
    pub d_f_box_err: Option<f64>,
    pub d_f_box_above: Option<f64>,
    pub d_f_box_above_err: Option<f64>,
    pub l_co: Option<f64>,
    pub xi: Option<f64>,
    pub xi_err: Option<f64>,
    pub t_star: Option<f64>,
    pub t_c: Option<f64>,
    pub t_c_long: Option<f64>,
    pub coordination_asymptotic: Option<f64>,
}

impl Store {
    /// The `exponents` view of a campaign, one row per job, in the order of the jobs' grid
    /// point and seed.
    pub async fn exponents(&self, campaign: &str) -> Result<Vec<JobExponents>> {
        Ok(sqlx::query_as::<_, JobExponents>(
            "SELECT * FROM exponents WHERE campaign = ?1
             ORDER BY film, phi, n, d_c, temperature0, boundary, restitution, seed, job_id",
        )
        .bind(campaign)
        .fetch_all(self.pool())
        .await?)
    }
}

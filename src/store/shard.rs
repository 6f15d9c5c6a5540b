//! Shards for running on a cluster: a slice of a campaign's unfinished jobs in its own SQLite
//! file (one writer per file, never a shared file on a network filesystem), the record of a
//! submitted job array, and merging the shards back (idempotent: unique keys everywhere).

use super::checksum::{self, Blob, Damage};
use super::{JobRow, Provenance, Result, Store, StoreError, Write};
use sqlx::Row;
use std::path::Path;

/// An unfinished job with what a shard needs to run it.
#[derive(Clone, Debug)]
pub struct ShardJob {
    pub row: JobRow,
    pub config: String,
    /// The run config's stopping temperature.
    pub stop_temperature: Option<f64>,
    /// Its last checkpoint, or the end state it is extended from (next sample, bytes), checked
    /// against its checksum.
    pub checkpoint: Option<(i64, Vec<u8>)>,
    /// A checkpoint that failed its checksum: not given to the shard, whose run of the job then
    /// starts from the beginning.
    pub damaged: Option<Damage>,
}

/// What a merge brought in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MergeCounts {
    pub jobs_done: u64,
    pub jobs_failed: u64,
    pub samples: u64,
    pub checkpoints: u64,
}

#[derive(Clone, Debug, PartialEq, sqlx::FromRow)]
pub struct Submission {
    pub submission_id: i64,
    pub slurm_job_id: Option<String>,
    pub tasks: i64,
    pub jobs: i64,
    pub shard_dir: String,
    pub submitted_at: String,
}

fn film(s: &str) -> &'static str {
    if s == "thick" { "thick" } else { "thin" }
}

fn boundary(s: &str) -> &'static str {
    if s == "periodic" { "periodic" } else { "walls" }
}

/// A shard that passed the checks of [`Store::check_shard`], to be merged.
#[derive(Debug)]
pub struct CheckedShard {
    path: String,
}

impl Store {
    /// The campaign's jobs that are not done (pending, failed, or running elsewhere), in plan
    /// order, with their run configs and last checkpoints.
    pub async fn unfinished_jobs(&self, campaign: &str) -> Result<Vec<ShardJob>> {
        let rows = sqlx::query(
            "SELECT j.job_id AS job_id, j.config_id AS config_id, j.film AS film, j.phi AS phi,
                    j.n AS n, j.d_c AS d_c, j.seed AS seed, j.temperature0 AS temperature0,
                    j.boundary AS boundary, j.restitution AS restitution, j.t_end_t0 AS t_end_t0,
                    j.t0_theory AS t0_theory, c.config AS config,
                    COALESCE(k.next_sample, e.next_sample) AS resume_sample,
                    COALESCE(k.state, e.state) AS resume,
                    COALESCE(k.crc32c, e.crc32c) AS resume_crc,
                    json_extract(c.config, '$.stop_temperature') AS stop_temperature
             FROM campaign_jobs cj JOIN jobs j ON j.job_id = cj.job_id
             JOIN run_configs c ON c.config_id = j.config_id
             LEFT JOIN checkpoints k ON k.job_id = j.job_id
             LEFT JOIN end_states e ON e.job_id = j.job_id
             WHERE cj.campaign = ?1 AND j.state != 'done' ORDER BY cj.position",
        )
        .bind(campaign)
        .fetch_all(self.pool())
        .await?;
        rows.iter()
            .map(|r| {
                let job_id: String = r.try_get("job_id")?;
                let (checkpoint, damaged) = match (
                    r.try_get::<Option<i64>, _>("resume_sample")?,
                    r.try_get::<Option<Vec<u8>>, _>("resume")?,
                ) {
                    (Some(n), Some(b)) => {
                        match checksum::verify(
                            &b,
                            r.try_get("resume_crc")?,
                            &job_id,
                            Blob::Checkpoint,
                            Some(n),
                            None,
                        ) {
                            Ok(()) => (Some((n, b)), None),
                            Err(d) => (None, Some(d)),
                        }
                    }
                    _ => (None, None),
                };
                Ok(ShardJob {
                    row: JobRow {
                        job_id: job_id.into(),
                        config_id: r.try_get("config_id")?,
                        film: film(r.try_get::<&str, _>("film")?),
                        phi: r.try_get("phi")?,
                        n: r.try_get::<i64, _>("n")? as u32,
                        d_c: r.try_get("d_c")?,
                        seed: r.try_get::<i64, _>("seed")? as u64,
                        temperature0: r.try_get("temperature0")?,
                        boundary: boundary(r.try_get::<&str, _>("boundary")?),
                        restitution: r.try_get("restitution")?,
                        t_end_t0: r.try_get("t_end_t0")?,
                        t0_theory: r.try_get("t0_theory")?,
                    },
                    config: r.try_get("config")?,
                    stop_temperature: r.try_get("stop_temperature")?,
                    checkpoint,
                    damaged,
                })
            })
            .collect()
    }

    /// Fills a fresh shard with `jobs` of `campaign` (and their checkpoints, so that killed
    /// work resumes).
    pub async fn fill_shard(
        &self,
        campaign: &str,
        description: Option<&str>,
        jobs: &[ShardJob],
        threads: i64,
        prov: &Provenance,
    ) -> Result<()> {
        // The shard's campaign runs each job to the job's own run (fits made there are those
        // of that run config; the main database's campaigns fill in their own on merging).
        let mut configs: Vec<(String, String)> = jobs
            .iter()
            .map(|j| (j.row.config_id.to_string(), j.config.clone()))
            .collect();
        configs.sort();
        configs.dedup();
        for (config_id, _) in &configs {
            let group: Vec<&ShardJob> = jobs
                .iter()
                .filter(|j| &j.row.config_id == config_id)
                .collect();
            let rows: Vec<JobRow> = group.iter().map(|j| j.row.clone()).collect();
            let run = super::CampaignRun {
                config_id: config_id.as_str().into(),
                t_end_t0: group[0].row.t_end_t0,
                stop_temperature: group[0].stop_temperature,
                threads,
            };
            self.plan(campaign, description, &configs, &rows, &run, &[], prov)
                .await?;
        }
        let writes: Vec<Write> = jobs
            .iter()
            .filter_map(|j| {
                j.checkpoint.as_ref().map(|(n, b)| Write::Checkpoint {
                    job_id: j.row.job_id.clone(),
                    next_sample: *n,
                    state: b.clone(),
                })
            })
            .collect();
        if !writes.is_empty() {
            self.apply(&writes).await?;
        }
        Ok(())
    }

    pub async fn record_submission(
        &self,
        campaign: &str,
        slurm_job_id: Option<&str>,
        shard_dir: &str,
        script: &str,
        tasks: &[(String, i64)],
    ) -> Result<i64> {
        let mut tx = self.pool().begin_with("BEGIN IMMEDIATE").await?;
        let id: i64 = sqlx::query_scalar(
            "INSERT INTO submissions (campaign, slurm_job_id, tasks, jobs, shard_dir, script, submitted_at)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, strftime('%Y-%m-%dT%H:%M:%fZ', 'now')) RETURNING submission_id",
        )
        .bind(campaign)
        .bind(slurm_job_id)
        .bind(tasks.len() as i64)
        .bind(tasks.iter().map(|t| t.1).sum::<i64>())
        .bind(shard_dir)
        .bind(script)
        .fetch_one(&mut *tx)
        .await?;
        for (k, (shard, jobs)) in tasks.iter().enumerate() {
            sqlx::query("INSERT INTO submission_tasks (submission_id, task, shard, jobs) VALUES (?1, ?2, ?3, ?4)")
                .bind(id)
                .bind(k as i64)
                .bind(shard)
                .bind(jobs)
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await?;
        Ok(id)
    }

    pub async fn submissions(&self, campaign: &str) -> Result<Vec<Submission>> {
        Ok(sqlx::query_as::<_, Submission>(
            "SELECT submission_id, slurm_job_id, tasks, jobs, shard_dir, submitted_at FROM submissions
             WHERE campaign = ?1 ORDER BY submission_id",
        )
        .bind(campaign)
        .fetch_all(self.pool())
        .await?)
    }

    /// Shard files of all submissions of a campaign.
    pub async fn shards(&self, campaign: &str) -> Result<Vec<String>> {
        Ok(sqlx::query_scalar(
            "SELECT t.shard FROM submission_tasks t JOIN submissions s ON s.submission_id = t.submission_id
             WHERE s.campaign = ?1 ORDER BY s.submission_id, t.task",
        )
        .bind(campaign)
        .fetch_all(self.pool())
        .await?)
    }

    /// Folds a shard into this database. Refuses a file that is not a sweep database, one of
    /// another schema version, or one holding jobs this database's campaigns do not have.
    pub async fn merge(&self, shard: &Path) -> Result<MergeCounts> {
        let checked = self.check_shard(shard).await?;
        self.merge_checked(checked).await
    }

    /// The checks of [`Store::merge`] that read the shard alone: its schema version, SQLite's
    /// own check, every checksum, done jobs complete. They write nothing here, so the next
    /// shard can be checked while this one is merged.
    pub async fn check_shard(&self, shard: &Path) -> Result<CheckedShard> {
        let path = shard.display().to_string();
        // Checks the shard on its own first (clear errors for junk and newer files).
        let s = super::open_read_only(shard).await?;
        let version = s.schema_version().await?;
        let mine = self.schema_version().await?;
        if version != mine {
            s.pool().close().await;
            return Err(StoreError::ShardSchema {
                shard: path,
                version,
                mine,
            });
        }
        // A shard cut short in a copy, or damaged on the way, is refused whole: SQLite's own
        // check, every checksum, done jobs complete (a cut file can read as fewer rows).
        let (problems, _) = match s.examine().await {
            Ok(x) => x,
            Err(e) => {
                s.pool().close().await;
                return Err(StoreError::ShardUnreadable {
                    shard: path,
                    source: Box::new(e),
                });
            }
        };
        s.pool().close().await;
        if !problems.is_empty() {
            let shown: Vec<String> = problems.iter().take(3).map(|p| p.to_string()).collect();
            return Err(StoreError::ShardDamaged {
                shard: path,
                count: problems.len(),
                shown: format!(
                    "{}{}",
                    shown.join("; "),
                    if problems.len() > 3 { "; ..." } else { "" }
                ),
            });
        }
        Ok(CheckedShard { path })
    }

    /// Folds a shard that [`Store::check_shard`] passed into this database, in one
    /// transaction.
    pub async fn merge_checked(&self, shard: CheckedShard) -> Result<MergeCounts> {
        let path = shard.path;
        let mut conn = self.pool().acquire().await?;
        sqlx::query("ATTACH DATABASE ?1 AS shard")
            .bind(&path)
            .execute(&mut *conn)
            .await?;
        let result = async {
            // Each shard's rows land all over this database's trees (job ids are hashes): a
            // page cache of 512 MiB for the merge keeps the pages a merge revisits in memory
            // (SQLite takes it as it needs it; the connection's own 64 MiB is restored after,
            // whatever the merge's outcome).
            sqlx::query("PRAGMA cache_size = -524288")
                .execute(&mut *conn)
                .await?;
            let foreign: Option<String> = sqlx::query_scalar(
                "SELECT scj.campaign FROM shard.campaign_jobs scj WHERE NOT EXISTS
                   (SELECT 1 FROM main.campaign_jobs cj WHERE cj.campaign = scj.campaign AND cj.job_id = scj.job_id)
                 LIMIT 1",
            )
            .fetch_optional(&mut *conn)
            .await?;
            if let Some(c) = foreign {
                return Err(StoreError::ShardForeign {
                    shard: path.clone(),
                    campaign: c,
                });
            }
            sqlx::query("BEGIN IMMEDIATE").execute(&mut *conn).await?;
            let mut counts = MergeCounts::default();
            let step = async {
                // Results of every shard job are deterministic: what is already here is identical.
                counts.samples = sqlx::query(
                    "INSERT INTO main.samples SELECT * FROM shard.samples WHERE true ON CONFLICT DO NOTHING",
                )
                .execute(&mut *conn)
                .await?
                .rows_affected();
                for t in ["distributions", "snapshots"] {
                    sqlx::query(sqlx::AssertSqlSafe(format!(
                        "INSERT INTO main.{t} SELECT * FROM shard.{t} WHERE true ON CONFLICT DO NOTHING"
                    )))
                    .execute(&mut *conn)
                    .await?;
                }
                sqlx::query(
                    "INSERT INTO main.fits SELECT f.* FROM shard.fits f JOIN shard.jobs j ON j.job_id = f.job_id
                     WHERE j.state = 'done' ON CONFLICT DO NOTHING",
                )
                .execute(&mut *conn)
                .await?;
                // Jobs finished in the shard become done here (once: only while not done here).
                counts.jobs_done = sqlx::query(
                    "UPDATE main.jobs SET state = 'done', claimed_by = NULL, error = NULL,
                       attempts = attempts + (SELECT s.attempts FROM shard.jobs s WHERE s.job_id = jobs.job_id),
                       events = (SELECT s.events FROM shard.jobs s WHERE s.job_id = jobs.job_id),
                       cpu_seconds = cpu_seconds + (SELECT s.cpu_seconds FROM shard.jobs s WHERE s.job_id = jobs.job_id),
                       wall_seconds = wall_seconds + (SELECT s.wall_seconds FROM shard.jobs s WHERE s.job_id = jobs.job_id),
                       started_at = COALESCE(started_at, (SELECT s.started_at FROM shard.jobs s WHERE s.job_id = jobs.job_id)),
                       finished_at = (SELECT s.finished_at FROM shard.jobs s WHERE s.job_id = jobs.job_id),
                       host = (SELECT s.host FROM shard.jobs s WHERE s.job_id = jobs.job_id),
                       slurm_job_id = (SELECT s.slurm_job_id FROM shard.jobs s WHERE s.job_id = jobs.job_id),
                       slurm_task_id = (SELECT s.slurm_task_id FROM shard.jobs s WHERE s.job_id = jobs.job_id)
                     WHERE state != 'done' AND job_id IN (SELECT job_id FROM shard.jobs WHERE state = 'done')",
                )
                .execute(&mut *conn)
                .await?
                .rows_affected();
                counts.jobs_failed = sqlx::query(
                    "UPDATE main.jobs SET state = 'failed',
                       error = (SELECT s.error FROM shard.jobs s WHERE s.job_id = jobs.job_id),
                       attempts = attempts + (SELECT s.attempts FROM shard.jobs s WHERE s.job_id = jobs.job_id)
                     WHERE state = 'pending' AND job_id IN (SELECT job_id FROM shard.jobs WHERE state = 'failed')",
                )
                .execute(&mut *conn)
                .await?
                .rows_affected();
                // End states of jobs finished in the shard: the longer run's is kept.
                sqlx::query(
                    "INSERT INTO main.end_states SELECT e.* FROM shard.end_states e
                     JOIN shard.jobs j ON j.job_id = e.job_id WHERE j.state = 'done' AND true
                     ON CONFLICT (job_id) DO UPDATE SET next_sample = excluded.next_sample,
                       t = excluded.t, state = excluded.state, crc32c = excluded.crc32c,
                       saved_at = excluded.saved_at WHERE excluded.t > end_states.t",
                )
                .execute(&mut *conn)
                .await?;
                // Unfinished work: keep the furthest checkpoint.
                counts.checkpoints = sqlx::query(
                    "INSERT INTO main.checkpoints SELECT k.* FROM shard.checkpoints k JOIN main.jobs j ON j.job_id = k.job_id
                     WHERE j.state != 'done' AND true
                     ON CONFLICT (job_id) DO UPDATE SET next_sample = excluded.next_sample, state = excluded.state,
                       saved_at = excluded.saved_at, crc32c = excluded.crc32c
                       WHERE excluded.next_sample > checkpoints.next_sample",
                )
                .execute(&mut *conn)
                .await?
                .rows_affected();
                sqlx::query(
                    "DELETE FROM main.checkpoints WHERE job_id IN (SELECT job_id FROM main.jobs WHERE state = 'done')",
                )
                .execute(&mut *conn)
                .await?;
                sqlx::query(
                    "INSERT INTO main.merges (shard, merged_at, jobs_done, samples)
                     VALUES (?1, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), ?2, ?3)",
                )
                .bind(&path)
                .bind(counts.jobs_done as i64)
                .bind(counts.samples as i64)
                .execute(&mut *conn)
                .await?;
                Ok::<_, StoreError>(())
            }
            .await;
            match step {
                Ok(()) => {
                    sqlx::query("COMMIT").execute(&mut *conn).await?;
                    Ok(counts)
                }
                Err(e) => {
                    let _ = sqlx::query("ROLLBACK").execute(&mut *conn).await;
                    Err(e)
                }
            }
        }
        .await;
        let _ = sqlx::query("DETACH DATABASE shard")
            .execute(&mut *conn)
            .await;
        let _ = sqlx::query(super::open::CACHE_SIZE)
            .execute(&mut *conn)
            .await;
        result
    }
}

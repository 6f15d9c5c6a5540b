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

mod checksum;
mod doctor;
mod open;
mod query;
mod read;
mod refit;
mod shard;
mod status;

pub use checksum::{Blob, Damage};
pub use doctor::{Examined, Problem};
pub use open::{APPLICATION_ID, open, open_read_only};
pub use query::{Cell, QueryResult, read_only_query};
pub use read::{FrameRef, JobExponents, JobInfo, PlanInfo, StoredFit};
pub use shard::{MergeCounts, ShardJob, Submission};
pub use status::{
    CampaignStatus, Dropped, PointStatus, StoredRun, done_work, drop_end_states, missing_fits,
    sample_times, status, stored_runs,
};

use sqlx::sqlite::SqlitePool;
use sqlx::{QueryBuilder, Row, Sqlite, Transaction};

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("no database at {0} (plan a sweep first: `sweep plan sweeps/quick.toml`)")]
    Missing(String),
    #[error("{path} is not a SQLite database (corrupt or another kind of file): {detail}")]
    NotSqlite { path: String, detail: String },
    #[error("{path} is a SQLite database but not a sweep database (it has tables: {tables})")]
    Foreign { path: String, tables: String },
    #[error(
        "{path} was written by a newer sweep (schema version {found}; this sweep {version} knows up to {known}): \
         upgrade sweep to read it"
    )]
    Newer {
        path: String,
        found: i64,
        known: i64,
        version: &'static str,
    },
    #[error(
        "{path} is at schema version {found} and this sweep reads version {known}: {what} \
         writes nothing, so it does not migrate the file; a command that writes (`sweep run`, \
         `plan` or `refit`) migrates it, on a copy if the original must stay as it is"
    )]
    Older {
        path: String,
        found: i64,
        known: i64,
        what: String,
    },
    #[error("{0}")]
    Damaged(Damage),
    #[error("no campaign named {0:?} in the database")]
    NoCampaign(String),
    #[error(transparent)]
    Sql(#[from] sqlx::Error),
    #[error(transparent)]
    Migrate(#[from] sqlx::migrate::MigrateError),
    #[error("{0}")]
    Io(String),
}

pub type Result<T> = std::result::Result<T, StoreError>;

/// The store: a pool of connections to one file.
#[derive(Clone, Debug)]
pub struct Store {
    pool: SqlitePool,
    path: String,
}

/// A job as planned: its id, its run config's id, and the columns users query by.
#[derive(Clone, Debug, PartialEq)]
pub struct JobRow {
    pub job_id: String,
    pub config_id: String,
    pub film: &'static str,
    pub phi: f64,
    pub n: u32,
    pub d_c: f64,
    pub seed: u64,
    pub temperature0: f64,
    pub boundary: &'static str,
    pub restitution: f64,
    pub t_end_t0: f64,
    pub t0_theory: f64,
}

/// How a campaign runs and fits its jobs: its run config, its end (in t0) and its stopping
/// temperature. The campaign sees each job's samples up to its own end.
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignRun {
    pub config_id: String,
    pub t_end_t0: f64,
    pub stop_temperature: Option<f64>,
}

/// A stored job given a new run by a plan: see `Store::plan`.
#[derive(Clone, Debug, PartialEq)]
pub struct Retarget {
    pub job_id: String,
    /// The run config the job is run to from now on, and its end.
    pub config_id: String,
    pub t_end_t0: f64,
    /// A finished job, queued again to continue from its end state.
    pub extend: bool,
    /// The stored samples that are samples of the new run: those before this index.
    pub keep: i64,
    /// Whether the frame at the last kept sample (the end of the shorter run) is no frame of
    /// the new run: it is then kept aside for the campaigns that end there.
    pub park_frame: bool,
}

/// The state a finished job can be extended from: its samples so far and its end time.
#[derive(Clone, Debug, PartialEq)]
pub struct EndState {
    pub next_sample: i64,
    pub t: f64,
    pub state: Vec<u8>,
}

/// Where a plan came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Provenance {
    pub file: String,
    pub file_text: String,
    pub sweep_version: String,
    pub git_commit: Option<String>,
    pub host: String,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PlanCounts {
    pub total: u64,
    /// Jobs added to this campaign by this plan.
    pub new: u64,
    /// Of the new ones, jobs that were already stored (from another campaign, maybe done).
    pub shared: u64,
}

/// One row of `samples`.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleRow {
    pub idx: i64,
    pub t: f64,
    pub t_over_t0: f64,
    pub temperature: f64,
    pub t_trans: f64,
    pub t_rot: f64,
    pub t_int: f64,
    pub f_trans: i64,
    pub f_rot: i64,
    pub f_int: i64,
    pub n_clusters: i64,
    pub mean_mass: f64,
    pub largest_mass: i64,
    pub largest_fraction: f64,
    pub spanning: bool,
    pub coordination: f64,
    pub coordination_largest: f64,
    /// events, core_collisions, bond_formations, captures, ruptures, dc_reflections, wall_hits,
    /// cell_crossings, list_exits.
    pub counters: [i64; 9],
}

/// One row of `fits`.
#[derive(Clone, Debug, PartialEq)]
pub struct FitRow {
    pub name: &'static str,
    pub value: Option<f64>,
    pub stderr: Option<f64>,
    pub window: Option<(f64, f64)>,
    pub points: Option<i64>,
    pub rms: Option<f64>,
    pub reason: Option<String>,
}

/// A distribution: (sample index or -1 for the job, kind, JSON rows).
pub type Distribution = (i64, &'static str, String);

/// A job as stored: its planned columns and its run config's text, from which the caller rebuilds
/// (and checks against the id) the job's spec. Claims and refits read jobs in this form.
#[derive(Clone, Debug)]
pub struct StoredJob {
    pub job_id: String,
    pub film: String,
    pub phi: f64,
    pub n: i64,
    pub d_c: f64,
    pub seed: i64,
    pub temperature0: f64,
    pub boundary: String,
    pub restitution: f64,
    /// The run config's JSON text.
    pub config: String,
    pub attempts: i64,
}

impl StoredJob {
    /// A job from the columns job_id, film, phi, n, d_c, seed, temperature0, boundary,
    /// restitution, attempts and the run config's text, in that order.
    pub(crate) fn from_row(row: &sqlx::sqlite::SqliteRow) -> StoredJob {
        StoredJob {
            job_id: row.get(0),
            film: row.get(1),
            phi: row.get(2),
            n: row.get(3),
            d_c: row.get(4),
            seed: row.get(5),
            temperature0: row.get(6),
            boundary: row.get(7),
            restitution: row.get(8),
            attempts: row.get(9),
            config: row.get::<Option<String>, _>(10).unwrap_or_default(),
        }
    }
}

/// A job handed to a worker: the job and, if it ran before, its last checkpoint, or the damage
/// that its checksum revealed (the bytes are then withheld).
#[derive(Clone, Debug)]
pub struct Claimed {
    pub job: StoredJob,
    pub checkpoint: Option<std::result::Result<Vec<u8>, Damage>>,
}

/// Where a job runs (stored with it): the host, and the Slurm array job and task if any.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Place {
    pub host: String,
    pub slurm_job_id: Option<String>,
    pub slurm_task_id: Option<i64>,
}

/// A running job's claim as stored.
#[derive(Clone, Debug)]
pub struct Claim {
    pub job_id: String,
    pub claimed_by: String,
    pub heartbeat_at: f64,
}

/// What the single writer applies, in order, batched into transactions.
#[derive(Debug)]
pub enum Write {
    Sample {
        job_id: String,
        row: SampleRow,
        distributions: Vec<Distribution>,
    },
    Checkpoint {
        job_id: String,
        next_sample: i64,
        state: Vec<u8>,
    },
    /// A frame of the gas (stored once per job and sample index).
    Frame {
        job_id: String,
        idx: i64,
        t: f64,
        particles: i64,
        frame: Vec<u8>,
    },
    /// The final fits (made with run config `config_id`), distributions, the end state and the
    /// state `done`, in one transaction.
    Done {
        job_id: String,
        worker: String,
        config_id: String,
        end_state: EndState,
        fits: Vec<FitRow>,
        distributions: Vec<Distribution>,
        usage: Usage,
    },
    Failed {
        job_id: String,
        worker: String,
        error: String,
        usage: Usage,
    },
    /// Damage found in a stored row: recorded in `damage` with what was done about it, and a
    /// damaged checkpoint deleted (the job then starts from the beginning).
    Damage {
        damage: Damage,
        found_by: &'static str,
        action: String,
    },
    /// Stopped on request after its checkpoint: back to `pending`.
    Released {
        job_id: String,
        worker: String,
        usage: Usage,
    },
}

/// Resources a job used in one attempt.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Usage {
    pub events: i64,
    pub cpu_seconds: f64,
    pub wall_seconds: f64,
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
            "INSERT INTO campaigns (name, description, created_at)
             VALUES (?1, ?2, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
             ON CONFLICT (name) DO UPDATE SET description = COALESCE(excluded.description, description)",
        )
        .bind(campaign)
        .bind(description)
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

    /// Claims of running jobs (of `campaign`, or of all).
    pub async fn running_claims(&self, campaign: Option<&str>) -> Result<Vec<Claim>> {
        let rows = sqlx::query(
            "SELECT j.job_id, j.claimed_by, j.heartbeat_at FROM jobs j
             WHERE j.state = 'running' AND (?1 IS NULL OR EXISTS
               (SELECT 1 FROM campaign_jobs cj WHERE cj.job_id = j.job_id AND cj.campaign = ?1))",
        )
        .bind(campaign)
        .fetch_all(&self.pool)
        .await?;
        Ok(rows
            .iter()
            .map(|r| Claim {
                job_id: r.get(0),
                claimed_by: r.get::<Option<String>, _>(1).unwrap_or_default(),
                heartbeat_at: r.get::<Option<f64>, _>(2).unwrap_or(0.0),
            })
            .collect())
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
                       (SELECT config FROM run_configs c WHERE c.config_id = jobs.config_id),
                       COALESCE((SELECT state FROM checkpoints k WHERE k.job_id = jobs.job_id),
                                (SELECT state FROM end_states e WHERE e.job_id = jobs.job_id)),
                       COALESCE((SELECT crc32c FROM checkpoints k WHERE k.job_id = jobs.job_id),
                                (SELECT crc32c FROM end_states e WHERE e.job_id = jobs.job_id)),
                       COALESCE((SELECT next_sample FROM checkpoints k WHERE k.job_id = jobs.job_id),
                                (SELECT next_sample FROM end_states e WHERE e.job_id = jobs.job_id))",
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
        let checkpoint = row.get::<Option<Vec<u8>>, _>(11).map(|bytes| {
            checksum::verify(
                &bytes,
                row.get(12),
                &job_id,
                Blob::Checkpoint,
                row.get(13),
                None,
            )
            .map(|()| bytes)
        });
        Ok(Some(Claimed {
            job: StoredJob::from_row(&row),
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

    /// Applies a batch of writes in one transaction.
    pub async fn apply(&self, batch: &[Write]) -> Result<()> {
        let mut tx = self.write_tx().await?;
        for w in batch {
            apply_one(&mut tx, w).await?;
        }
        tx.commit().await?;
        Ok(())
    }
}

async fn insert_distributions(
    tx: &mut Transaction<'static, Sqlite>,
    job_id: &str,
    d: &[Distribution],
) -> Result<()> {
    for (idx, kind, data) in d {
        sqlx::query(
            "INSERT INTO distributions (job_id, idx, kind, data, crc32c) VALUES (?1, ?2, ?3, ?4, ?5)
             ON CONFLICT DO NOTHING",
        )
        .bind(job_id)
        .bind(idx)
        .bind(*kind)
        .bind(data)
        .bind(checksum::crc(data.as_bytes()))
        .execute(&mut **tx)
        .await?;
    }
    Ok(())
}

/// Records a finding in `damage`; a damaged checkpoint is deleted (never continued).
pub(crate) async fn record_damage(
    tx: &mut Transaction<'static, Sqlite>,
    damage: &Damage,
    found_by: &str,
    action: &str,
) -> Result<()> {
    sqlx::query(
        "INSERT INTO damage (job_id, found_at, found_by, what, idx, kind, detail, action)
         VALUES (?1, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), ?2, ?3, ?4, ?5, ?6, ?7)",
    )
    .bind(&damage.job_id)
    .bind(found_by)
    .bind(damage.what.as_str())
    .bind(damage.idx)
    .bind(&damage.kind)
    .bind(&damage.detail)
    .bind(action)
    .execute(&mut **tx)
    .await?;
    if damage.what == Blob::Checkpoint {
        sqlx::query("DELETE FROM checkpoints WHERE job_id = ?1")
            .bind(&damage.job_id)
            .execute(&mut **tx)
            .await?;
    }
    Ok(())
}

async fn apply_one(tx: &mut Transaction<'static, Sqlite>, w: &Write) -> Result<()> {
    match w {
        Write::Sample {
            job_id,
            row: s,
            distributions,
        } => {
            // A resumed job repeats the samples after its checkpoint: identical, so kept once.
            let mut q = sqlx::query(
                "INSERT INTO samples (job_id, idx, t, t_over_t0, temperature, t_trans, t_rot, t_int,
                   f_trans, f_rot, f_int, n_clusters, mean_mass, largest_mass, largest_fraction, spanning,
                   coordination, coordination_largest, events, core_collisions, bond_formations, captures,
                   ruptures, dc_reflections, wall_hits, cell_crossings, list_exits)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18,
                   ?19, ?20, ?21, ?22, ?23, ?24, ?25, ?26, ?27)
                 ON CONFLICT (job_id, idx) DO NOTHING",
            )
            .bind(job_id)
            .bind(s.idx)
            .bind(s.t)
            .bind(s.t_over_t0)
            .bind(s.temperature)
            .bind(s.t_trans)
            .bind(s.t_rot)
            .bind(s.t_int)
            .bind(s.f_trans)
            .bind(s.f_rot)
            .bind(s.f_int)
            .bind(s.n_clusters)
            .bind(s.mean_mass)
            .bind(s.largest_mass)
            .bind(s.largest_fraction)
            .bind(s.spanning)
            .bind(s.coordination)
            .bind(s.coordination_largest);
            for c in s.counters {
                q = q.bind(c);
            }
            q.execute(&mut **tx).await?;
            insert_distributions(tx, job_id, distributions).await?;
        }
        Write::Checkpoint {
            job_id,
            next_sample,
            state,
        } => {
            sqlx::query(
                "INSERT INTO checkpoints (job_id, next_sample, state, saved_at, crc32c)
                 VALUES (?1, ?2, ?3, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), ?4)
                 ON CONFLICT (job_id) DO UPDATE SET next_sample = excluded.next_sample,
                   state = excluded.state, saved_at = excluded.saved_at, crc32c = excluded.crc32c",
            )
            .bind(job_id)
            .bind(next_sample)
            .bind(state.as_slice())
            .bind(checksum::crc(state))
            .execute(&mut **tx)
            .await?;
        }
        Write::Frame {
            job_id,
            idx,
            t,
            particles,
            frame,
        } => {
            sqlx::query(
                "INSERT INTO snapshots (job_id, idx, t, n, frame, crc32c) VALUES (?1, ?2, ?3, ?4, ?5, ?6)
                 ON CONFLICT (job_id, idx) DO NOTHING",
            )
            .bind(job_id)
            .bind(idx)
            .bind(t)
            .bind(particles)
            .bind(frame.as_slice())
            .bind(checksum::crc(frame))
            .execute(&mut **tx)
            .await?;
        }
        Write::Done {
            job_id,
            worker,
            config_id,
            end_state,
            fits,
            distributions,
            usage,
        } => {
            let n = sqlx::query(
                "UPDATE jobs SET state = 'done', claimed_by = NULL, error = NULL,
                   finished_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now'),
                   events = ?3, cpu_seconds = cpu_seconds + ?4, wall_seconds = wall_seconds + ?5
                 WHERE job_id = ?1 AND claimed_by = ?2 AND state = 'running'",
            )
            .bind(job_id)
            .bind(worker)
            .bind(usage.events)
            .bind(usage.cpu_seconds)
            .bind(usage.wall_seconds)
            .execute(&mut **tx)
            .await?
            .rows_affected();
            if n == 0 {
                // Our claim was taken over (we were thought dead): the other run stores it.
                tracing::warn!(
                    job_id,
                    "claim lost before the job finished; its results are left to the new claimer"
                );
                return Ok(());
            }
            upsert_fits(tx, job_id, config_id, fits).await?;
            insert_distributions(tx, job_id, distributions).await?;
            sqlx::query("DELETE FROM checkpoints WHERE job_id = ?1")
                .bind(job_id)
                .execute(&mut **tx)
                .await?;
            sqlx::query(
                "INSERT INTO end_states (job_id, next_sample, t, state, crc32c, saved_at)
                 VALUES (?1, ?2, ?3, ?4, ?5, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
                 ON CONFLICT (job_id) DO UPDATE SET next_sample = excluded.next_sample,
                   t = excluded.t, state = excluded.state, crc32c = excluded.crc32c,
                   saved_at = excluded.saved_at",
            )
            .bind(job_id)
            .bind(end_state.next_sample)
            .bind(end_state.t)
            .bind(end_state.state.as_slice())
            .bind(checksum::crc(&end_state.state))
            .execute(&mut **tx)
            .await?;
        }
        Write::Failed {
            job_id,
            worker,
            error,
            usage,
        } => {
            sqlx::query(
                "UPDATE jobs SET state = 'failed', claimed_by = NULL, error = ?3,
                   cpu_seconds = cpu_seconds + ?4, wall_seconds = wall_seconds + ?5
                 WHERE job_id = ?1 AND claimed_by = ?2",
            )
            .bind(job_id)
            .bind(worker)
            .bind(error)
            .bind(usage.cpu_seconds)
            .bind(usage.wall_seconds)
            .execute(&mut **tx)
            .await?;
        }
        Write::Damage {
            damage,
            found_by,
            action,
        } => record_damage(tx, damage, found_by, action).await?,
        Write::Released {
            job_id,
            worker,
            usage,
        } => {
            sqlx::query(
                "UPDATE jobs SET state = 'pending', claimed_by = NULL, events = ?3,
                   cpu_seconds = cpu_seconds + ?4, wall_seconds = wall_seconds + ?5
                 WHERE job_id = ?1 AND claimed_by = ?2 AND state = 'running'",
            )
            .bind(job_id)
            .bind(worker)
            .bind(usage.events)
            .bind(usage.cpu_seconds)
            .bind(usage.wall_seconds)
            .execute(&mut **tx)
            .await?;
        }
    }
    Ok(())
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

impl Store {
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

/// Writes a job's fits under a run config, replacing any stored under the same names.
async fn upsert_fits(
    tx: &mut Transaction<'static, Sqlite>,
    job_id: &str,
    config_id: &str,
    fits: &[FitRow],
) -> Result<()> {
    for f in fits {
        sqlx::query(
            "INSERT INTO fits (job_id, config_id, name, value, stderr, window_lo, window_hi, points, \
               rms, reason)
             VALUES (?1, ?10, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)
             ON CONFLICT (job_id, config_id, name) DO UPDATE SET value = excluded.value,
               stderr = excluded.stderr, window_lo = excluded.window_lo,
               window_hi = excluded.window_hi, points = excluded.points, rms = excluded.rms,
               reason = excluded.reason",
        )
        .bind(job_id)
        .bind(f.name)
        .bind(f.value)
        .bind(f.stderr)
        .bind(f.window.map(|w| w.0))
        .bind(f.window.map(|w| w.1))
        .bind(f.points)
        .bind(f.rms)
        .bind(&f.reason)
        .bind(config_id)
        .execute(&mut **tx)
        .await?;
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Job `id` of `n` grains, thin film, phi 0.02, to run config "c".
    pub(crate) fn row(id: &str, n: u32) -> JobRow {
        JobRow {
            job_id: id.into(),
            config_id: "c".into(),
            film: "thin",
            phi: 0.02,
            n,
            d_c: 1.07,
            seed: 1,
            temperature0: 45.0,
            boundary: "walls",
            restitution: 1.0,
            t_end_t0: 2.0,
            t0_theory: 500.0,
        }
    }

    pub(crate) fn run() -> CampaignRun {
        CampaignRun {
            config_id: "c".into(),
            t_end_t0: 2.0,
            stop_temperature: None,
        }
    }

    /// Runs `body` on a new store (and its path) in a temporary directory, on a runtime of one
    /// thread.
    pub(crate) fn on_a_new_store<F: std::future::Future<Output = ()>>(
        body: impl FnOnce(Store, std::path::PathBuf) -> F,
    ) {
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.sqlite");
        rt.block_on(async {
            let s = open(&path, true).await.unwrap();
            body(s, path).await
        });
    }

    /// Plans the one job "a" of campaign "k".
    async fn plan_one(s: &Store) {
        plan_a_as(s, "k", None).await
    }

    /// Plans the one job "a" as campaign `campaign` with `description`.
    async fn plan_a_as(s: &Store, campaign: &str, description: Option<&str>) {
        let config = [("c".to_string(), "{\"t_end_t0\":2.0}".to_string())];
        s.plan(
            campaign,
            description,
            &config,
            &[row("a", 100)],
            &run(),
            &[],
            &provenance(),
        )
        .await
        .unwrap();
    }

    pub(crate) fn provenance() -> Provenance {
        Provenance {
            file: "f.toml".into(),
            file_text: "name = \"k\"".into(),
            sweep_version: "0".into(),
            git_commit: None,
            host: "h".into(),
        }
    }

    /// Gives job "a" a checkpoint (its bytes are not read here).
    async fn put_checkpoint(s: &Store) {
        sqlx::query(
            "INSERT INTO checkpoints (job_id, next_sample, state, saved_at)
             VALUES ('a', 3, x'00', 'then')",
        )
        .execute(s.pool())
        .await
        .unwrap();
    }

    /// Plans `jobs` as campaign "k", to the one run config "c" (t_end_t0 2).
    pub(crate) async fn plan_jobs(s: &Store, jobs: &[JobRow]) {
        let config = [("c".to_string(), "{\"t_end_t0\":2.0}".to_string())];
        s.plan("k", None, &config, jobs, &run(), &[], &provenance())
            .await
            .unwrap();
    }

    /// Saves job "a"'s checkpoint as the runner does (with its checksum): next sample 3, the
    /// state [1, 2, 3].
    async fn save_checkpoint(s: &Store) {
        s.apply(&[Write::Checkpoint {
            job_id: "a".into(),
            next_sample: 3,
            state: vec![1, 2, 3],
        }])
        .await
        .unwrap();
    }

    async fn checkpoints(s: &Store) -> i64 {
        sqlx::query_scalar("SELECT count(*) FROM checkpoints")
            .fetch_one(s.pool())
            .await
            .unwrap()
    }

    /// A damaged row of job "a", as the doctor reports it.
    fn damaged(what: Blob, idx: Option<i64>) -> Problem {
        Problem::Damaged(Damage {
            job_id: "a".into(),
            what,
            idx,
            kind: None,
            detail: "checksum mismatch".into(),
        })
    }

    /// Claims go longest first (priority n t_end_t0), each job to one claimer; a stale claim is
    /// released only while the same claimer holds it; heartbeats touch only the claimer's jobs;
    /// failed jobs come back with `retry_failed`.
    #[test]
    fn claims_heartbeats_releases_and_retries() {
        on_a_new_store(|s, _| async move {
            let config = [("c".to_string(), "{\"t_end_t0\":2.0}".to_string())];
            let jobs = [row("a", 100), row("b", 300), row("c", 200)];
            let counts = s
                .plan("k", None, &config, &jobs, &run(), &[], &provenance())
                .await
                .unwrap();
            assert_eq!((counts.total, counts.new, counts.shared), (3, 3, 0));
            let again = s
                .plan("k", None, &config, &jobs, &run(), &[], &provenance())
                .await
                .unwrap();
            assert_eq!(again.new, 0, "planning again adds nothing");
            let place = Place::default();
            let mut order = vec![];
            for (who, now) in [("w1", 10.0), ("w2", 11.0), ("w1", 12.0)] {
                let c = s.claim(Some("k"), who, &place, now).await.unwrap().unwrap();
                assert!(c.checkpoint.is_none() && c.job.attempts == 1);
                order.push(c.job.job_id);
            }
            assert_eq!(order, ["b", "c", "a"], "longest first");
            assert!(
                s.claim(Some("k"), "w3", &place, 13.0)
                    .await
                    .unwrap()
                    .is_none()
            );
            assert!(
                s.claim(Some("other"), "w3", &place, 13.0)
                    .await
                    .unwrap()
                    .is_none()
            );
            // Heartbeats: only w1's jobs move.
            s.heartbeat("w1", 50.0, &[("a".into(), 7)]).await.unwrap();
            let mut claims = s.running_claims(Some("k")).await.unwrap();
            claims.sort_by(|x, y| x.job_id.cmp(&y.job_id));
            let beats: Vec<(&str, &str, f64)> = claims
                .iter()
                .map(|c| (c.job_id.as_str(), c.claimed_by.as_str(), c.heartbeat_at))
                .collect();
            assert_eq!(
                beats,
                [("a", "w1", 50.0), ("b", "w1", 50.0), ("c", "w2", 11.0)]
            );
            // A stale claim is released once, and only while its claimer still holds it.
            let c = claims.iter().find(|c| c.job_id == "c").unwrap().clone();
            assert!(s.release_stale(&c).await.unwrap());
            assert!(!s.release_stale(&c).await.unwrap(), "already released");
            let back = s
                .claim(Some("k"), "w3", &place, 60.0)
                .await
                .unwrap()
                .unwrap();
            assert_eq!((back.job.job_id.as_str(), back.job.attempts), ("c", 2));
            assert!(!s.release_stale(&c).await.unwrap(), "w3 holds it now");
            // A failure, then a retry.
            let usage = Usage::default();
            s.apply(&[Write::Failed {
                job_id: "c".into(),
                worker: "w3".into(),
                error: "boom".into(),
                usage,
            }])
            .await
            .unwrap();
            assert_eq!(s.retry_failed(Some("k")).await.unwrap(), 1);
            assert_eq!(s.retry_failed(Some("k")).await.unwrap(), 0);
            let again = s
                .claim(Some("k"), "w4", &place, 70.0)
                .await
                .unwrap()
                .unwrap();
            assert_eq!((again.job.job_id.as_str(), again.job.attempts), ("c", 3));
        });
    }

    /// A job's claim priority is its cost, n t_end_t0 (a product, not a sum: 100 particles for
    /// 10 t0 go before 300 for 2 t0), and a campaign's jobs keep their planned order as
    /// positions 0, 1, 2, ...
    #[test]
    fn claims_go_by_n_times_t_end_and_jobs_keep_their_planned_positions() {
        on_a_new_store(|s, _| async move {
            let config = [("c".to_string(), "{\"t_end_t0\":2.0}".to_string())];
            let long = JobRow {
                t_end_t0: 10.0,
                ..row("long", 100)
            };
            let jobs = [row("wide", 300), long, row("small", 50)];
            s.plan("k", None, &config, &jobs, &run(), &[], &provenance())
                .await
                .unwrap();
            let positions: Vec<(String, i64)> = sqlx::query_as(
                "SELECT job_id, position FROM campaign_jobs WHERE campaign = 'k' ORDER BY job_id",
            )
            .fetch_all(s.pool())
            .await
            .unwrap();
            let positions: Vec<(&str, i64)> =
                positions.iter().map(|(j, p)| (j.as_str(), *p)).collect();
            assert_eq!(positions, [("long", 1), ("small", 2), ("wide", 0)]);
            let place = Place::default();
            let mut order = vec![];
            while let Some(c) = s.claim(Some("k"), "w", &place, 1.0).await.unwrap() {
                order.push(c.job.job_id);
            }
            assert_eq!(order, ["long", "wide", "small"], "1000, 600, 100");
        });
    }

    /// The doctor reads checksummed rows a page at a time: every row is checked (counted as
    /// checked, or as unchecked when it was written before checksums), across full pages too,
    /// and a damaged row is found wherever it sits.
    #[test]
    fn examine_checks_every_row_across_pages() {
        on_a_new_store(|s, _| async move {
            plan_one(&s).await;
            let (problems, seen) = s.examine().await.unwrap();
            assert!(problems.is_empty(), "{problems:?}");
            assert_eq!((seen.jobs, seen.checked, seen.unchecked), (1, 0, 0));
            // Two full pages and one row more; the last row (in key order) is damaged, and one
            // row has no checksum.
            let rows = 2 * super::doctor::PAGE + 1;
            for idx in 0..rows {
                let data = format!("[{idx}]");
                let crc = match idx {
                    7 => None,
                    i if i == rows - 1 => Some(checksum::crc(b"something else")),
                    _ => Some(checksum::crc(data.as_bytes())),
                };
                sqlx::query(
                    "INSERT INTO distributions (job_id, idx, kind, data, crc32c)
                     VALUES ('a', ?1, 'mass', ?2, ?3)",
                )
                .bind(idx)
                .bind(&data)
                .bind(crc)
                .execute(s.pool())
                .await
                .unwrap();
            }
            let (problems, seen) = s.examine().await.unwrap();
            assert_eq!(
                (seen.checked, seen.unchecked),
                (rows as u64 - 1, 1),
                "every row is read"
            );
            let damaged: Vec<(String, Option<i64>)> = problems
                .iter()
                .filter_map(|p| match p {
                    Problem::Damaged(d) => Some((d.job_id.clone(), d.idx)),
                    _ => None,
                })
                .collect();
            assert_eq!(damaged, [("a".to_string(), Some(rows - 1))], "{problems:?}");
        });
    }

    /// `--repair` mends only what is still broken and records what it did: a dead claim goes
    /// back to pending only while the claimer named in the finding still holds the job, and a
    /// damaged end state is recorded with the action taken for an end state (the job stays
    /// done), not the one for a frame; so is a damaged checkpoint. A stale checkpoint is deleted
    /// only beside a finished job.
    #[test]
    fn repair_mends_only_what_is_still_broken_and_records_its_action() {
        on_a_new_store(|s, _| async move {
            plan_one(&s).await;
            let place = Place::default();
            s.claim(Some("k"), "w1", &place, 10.0)
                .await
                .unwrap()
                .unwrap();
            let dead = |who: &str| Problem::DeadClaim {
                job_id: "a".into(),
                claimed_by: who.into(),
                heartbeat_age: 100.0,
            };
            let state = || async {
                sqlx::query_scalar::<_, String>("SELECT state FROM jobs WHERE job_id = 'a'")
                    .fetch_one(s.pool())
                    .await
                    .unwrap()
            };
            let mended = s.repair(&[dead("w0")]).await.unwrap();
            assert!(mended.is_empty(), "w1 holds the job, not w0: {mended:?}");
            assert_eq!(state().await, "running");
            let mended = s.repair(&[dead("w1")]).await.unwrap();
            assert_eq!(mended, [dead("w1")]);
            assert_eq!(state().await, "pending");
            // Repairs a damaged row and checks the damage row it records.
            let recorded = |found: Problem, what: &'static str, action: &'static str| {
                let s = &s;
                async move {
                    assert_eq!(s.repair(&[found.clone()]).await.unwrap(), [found]);
                    let (w, a): (String, String) = sqlx::query_as(
                        "SELECT what, action FROM damage WHERE job_id = 'a' \
                         ORDER BY rowid DESC LIMIT 1",
                    )
                    .fetch_one(s.pool())
                    .await
                    .unwrap();
                    assert_eq!(w, what);
                    assert!(a.starts_with(action), "the action recorded: {a}");
                }
            };
            let stays_done = "deleted; the job stays done";
            recorded(damaged(Blob::EndState, None), "end state", stays_done).await;
            // A checkpoint is stale only beside a finished job: of a pending job it is kept,
            // and the finding is not reported as mended.
            put_checkpoint(&s).await;
            let stale = Problem::StaleCheckpoint { job_id: "a".into() };
            let mended = s.repair(&[stale]).await.unwrap();
            assert!(mended.is_empty(), "the job is pending: {mended:?}");
            assert_eq!(
                checkpoints(&s).await,
                1,
                "the checkpoint of a pending job is kept"
            );
            // A damaged checkpoint is recorded with the checkpoint's own action.
            let from_start = "deleted; the job starts from the beginning";
            recorded(damaged(Blob::Checkpoint, None), "checkpoint", from_start).await;
        });
    }

    /// A campaign's description is the one it was planned with (the report's page shows it,
    /// and a Slurm submission copies it into every shard); none where it was planned without.
    #[test]
    fn a_campaign_keeps_the_description_it_was_planned_with() {
        on_a_new_store(|s, _| async move {
            plan_one(&s).await;
            let described = Some("Both films at 3.9 %");
            plan_a_as(&s, "d", described).await;
            assert_eq!(
                s.campaign_description("d").await.unwrap().as_deref(),
                described
            );
            assert_eq!(s.campaign_description("k").await.unwrap(), None);
            assert_eq!(s.campaign_description("nobody").await.unwrap(), None);
        });
    }

    /// A shard is filled with its jobs and the checkpoints they carry, so that killed work
    /// resumes there; a job without a checkpoint gets none.
    #[test]
    fn a_shard_is_filled_with_its_jobs_and_their_checkpoints() {
        on_a_new_store(|s, path| async move {
            plan_jobs(&s, &[row("a", 100), row("b", 200)]).await;
            save_checkpoint(&s).await;
            let jobs = s.unfinished_jobs("k").await.unwrap();
            let shard = open(&path.with_file_name("shard.sqlite"), true)
                .await
                .unwrap();
            shard
                .fill_shard("k", Some("a shard"), &jobs, &provenance())
                .await
                .unwrap();
            let planned: Vec<String> = sqlx::query_scalar(
                "SELECT job_id FROM campaign_jobs WHERE campaign = 'k' ORDER BY position",
            )
            .fetch_all(shard.pool())
            .await
            .unwrap();
            assert_eq!(planned, ["a", "b"]);
            let kept: Vec<(String, i64, Vec<u8>)> =
                sqlx::query_as("SELECT job_id, next_sample, state FROM checkpoints")
                    .fetch_all(shard.pool())
                    .await
                    .unwrap();
            assert_eq!(kept, [("a".to_string(), 3, vec![1u8, 2, 3])]);
            assert_eq!(
                shard.unfinished_jobs("k").await.unwrap()[0].checkpoint,
                jobs[0].checkpoint
            );
        });
    }

    /// `sweep gc --end-states` drops the end states of finished jobs only (of the campaign
    /// named, or of all), says how many and how many bytes, and keeps those of the jobs still
    /// to be extended.
    #[test]
    fn dropping_end_states_takes_only_those_of_finished_jobs() {
        on_a_new_store(|s, _| async move {
            plan_jobs(&s, &[row("a", 100), row("b", 100)]).await;
            sqlx::query("UPDATE jobs SET state = 'done' WHERE job_id = 'a'")
                .execute(s.pool())
                .await
                .unwrap();
            for (id, bytes) in [("a", 100), ("b", 30)] {
                sqlx::query(
                    "INSERT INTO end_states (job_id, next_sample, t, state, crc32c, saved_at)
                     VALUES (?1, 5, 1000.0, zeroblob(?2), 0, 'then')",
                )
                .bind(id)
                .bind(bytes)
                .execute(s.pool())
                .await
                .unwrap();
            }
            let kept = || async {
                sqlx::query_scalar::<_, String>("SELECT job_id FROM end_states ORDER BY job_id")
                    .fetch_all(s.pool())
                    .await
                    .unwrap()
            };
            let none = drop_end_states(&s, Some("other")).await.unwrap();
            assert_eq!((none.end_states, none.bytes), (0, 0));
            assert_eq!(kept().await, ["a", "b"]);
            let d = drop_end_states(&s, None).await.unwrap();
            assert_eq!((d.end_states, d.bytes), (1, 100));
            assert!(d.file_before > 0 && d.file_after > 0, "{d:?}");
            assert_eq!(kept().await, ["b"]);
        });
    }

    /// What the cost model is fitted to: the finished jobs that took CPU time, by (film, phi,
    /// n), each counting n x its simulated time in t0 (here t_end_t0 = 2: no sample stored).
    /// A pending job and a finished one of no CPU time (merged without it) are left out.
    #[test]
    fn done_work_sums_the_finished_jobs_of_each_point() {
        on_a_new_store(|s, _| async move {
            let jobs = [
                row("a", 100),
                row("b", 100),
                row("c", 200),
                row("d", 100),
                row("e", 100),
            ];
            plan_jobs(&s, &jobs).await;
            for (id, cpu) in [("a", 2.0), ("b", 3.0), ("c", 4.0), ("d", 0.0)] {
                sqlx::query("UPDATE jobs SET state = 'done', cpu_seconds = ?2, events = 10 WHERE job_id = ?1")
                    .bind(id)
                    .bind(cpu)
                    .execute(s.pool())
                    .await
                    .unwrap();
            }
            let done = done_work(&s).await.unwrap();
            let got: Vec<(i64, i64, i64, f64, f64)> = done
                .iter()
                .map(|p| (p.n, p.jobs, p.events, p.cpu_seconds, p.work))
                .collect();
            assert_eq!(got, [(100, 2, 20, 5.0, 400.0), (200, 1, 10, 4.0, 400.0)]);
            assert!(
                done.iter()
                    .all(|p| p.film == "thin" && p.phi == 0.02 && p.state == "done")
            );
        });
    }

    /// A job given to a shard carries its checkpoint when the checksum holds, so the shard
    /// resumes it; when the checksum fails it carries the damage and no checkpoint, so the
    /// shard runs it from the start.
    #[test]
    fn a_shard_job_carries_its_checkpoint_unless_it_is_damaged() {
        on_a_new_store(|s, _| async move {
            plan_one(&s).await;
            let job = || async { s.unfinished_jobs("k").await.unwrap() };
            let jobs = job().await;
            assert_eq!(jobs.len(), 1);
            assert_eq!(jobs[0].checkpoint, None);
            assert!(jobs[0].damaged.is_none());
            save_checkpoint(&s).await;
            let jobs = job().await;
            assert_eq!(jobs[0].checkpoint, Some((3, vec![1, 2, 3])));
            assert!(jobs[0].damaged.is_none());
            sqlx::query("UPDATE checkpoints SET state = x'010204'")
                .execute(s.pool())
                .await
                .unwrap();
            let jobs = job().await;
            assert_eq!(jobs[0].checkpoint, None);
            assert_eq!(
                jobs[0].damaged.as_ref().map(|d| d.what),
                Some(Blob::Checkpoint)
            );
        });
    }

    /// Each plan of a campaign is kept with its provenance and counts, in the order made (the
    /// report's page lists them); a job's t0_theory is the one it was planned with (the XYZ
    /// export's t / t0), and a job not planned has none.
    #[test]
    fn plans_keep_their_provenance_and_jobs_their_t0() {
        on_a_new_store(|s, _| async move {
            plan_one(&s).await;
            plan_one(&s).await;
            let plans = s.campaign_plans("k").await.unwrap();
            let got: Vec<_> = plans
                .iter()
                .map(|p| {
                    (
                        p.file.as_str(),
                        p.file_text.as_str(),
                        p.host.as_str(),
                        p.jobs_total,
                        p.jobs_new,
                    )
                })
                .collect();
            assert_eq!(
                got,
                [
                    ("f.toml", "name = \"k\"", "h", 1, 1),
                    ("f.toml", "name = \"k\"", "h", 1, 0)
                ],
                "the second plan found the job planned"
            );
            assert!(s.campaign_plans("nobody").await.unwrap().is_empty());
            assert_eq!(s.job_t0_theory("a").await.unwrap(), Some(500.0));
            assert_eq!(s.job_t0_theory("zz").await.unwrap(), None);
        });
    }

    /// A damaged frame of a job that is not done is mended only where the job's next run
    /// writes the frame anew: a pending job loses its end state and its checkpoint, so that it
    /// runs from t = 0 instead of resuming past the frame; a running job is left as it is
    /// (nothing deleted, nothing recorded) until it is done.
    #[test]
    fn a_damaged_frame_of_a_job_not_done_is_mended_only_by_a_run_from_the_start() {
        on_a_new_store(|s, _| async move {
            plan_one(&s).await;
            let count = |table: &'static str| {
                let s = &s;
                async move {
                    sqlx::query_scalar::<_, i64>(sqlx::AssertSqlSafe(format!(
                        "SELECT count(*) FROM {table} WHERE job_id = 'a'"
                    )))
                    .fetch_one(s.pool())
                    .await
                    .unwrap()
                }
            };
            // Pending, waiting to be extended from its end state, with a checkpoint too.
            sqlx::query(
                "INSERT INTO end_states (job_id, next_sample, t, state, crc32c, saved_at)
                 VALUES ('a', 9, 1000.0, x'00', 0, 'then')",
            )
            .execute(s.pool())
            .await
            .unwrap();
            put_checkpoint(&s).await;
            let frame = damaged(Blob::Frame, Some(2));
            assert_eq!(s.repair(&[frame.clone()]).await.unwrap(), [frame.clone()]);
            assert_eq!(count("end_states").await, 0, "the end state is dropped");
            assert_eq!(count("checkpoints").await, 0, "the checkpoint is dropped");
            assert_eq!(count("damage").await, 1);
            // Running: its worker resumes from what it holds, so nothing is touched now.
            let place = Place::default();
            s.claim(Some("k"), "w1", &place, 10.0)
                .await
                .unwrap()
                .unwrap();
            put_checkpoint(&s).await;
            let mended = s.repair(&[frame]).await.unwrap();
            assert!(mended.is_empty(), "the job is running: {mended:?}");
            assert_eq!(
                count("checkpoints").await,
                1,
                "the running job's checkpoint"
            );
            assert_eq!(count("damage").await, 1, "nothing recorded while it runs");
        });
    }

    /// Recording damage deletes the job's checkpoint when the checkpoint is what is damaged (it
    /// is never continued), and keeps it when the damage is elsewhere: a job extended past its
    /// end state and interrupted resumes from its checkpoint, whatever became of the end state.
    /// (A damaged frame drops the checkpoint through the requeue instead, tested above.)
    #[test]
    fn a_damaged_checkpoint_is_deleted_and_other_damage_keeps_it() {
        on_a_new_store(|s, _| async move {
            plan_one(&s).await;
            put_checkpoint(&s).await;
            s.repair(&[damaged(Blob::EndState, None)]).await.unwrap();
            assert_eq!(
                checkpoints(&s).await,
                1,
                "a damaged end state keeps the checkpoint"
            );
            s.repair(&[damaged(Blob::Checkpoint, Some(3))])
                .await
                .unwrap();
            assert_eq!(checkpoints(&s).await, 0, "a damaged checkpoint is deleted");
        });
    }

    /// A submission is recorded with its tasks: `submissions` gives back its id, counts and
    /// directory, and `shards` (what `sweep merge` folds in) every task's shard file, in
    /// submission then task order, for that campaign only.
    #[test]
    fn a_submission_is_recorded_with_its_shards_in_order() {
        on_a_new_store(|s, _| async move {
            plan_one(&s).await;
            let tasks = [
                ("d1/shard-0.sqlite".to_string(), 3),
                ("d1/shard-1.sqlite".to_string(), 2),
            ];
            let first = s
                .record_submission("k", Some("4242"), "d1", "#!/bin/sh", &tasks)
                .await
                .unwrap();
            let second = s
                .record_submission(
                    "k",
                    None,
                    "d2",
                    "#!/bin/sh",
                    &[("d2/shard-0.sqlite".into(), 1)],
                )
                .await
                .unwrap();
            assert!(second > first, "ids {first} then {second}");
            let subs = s.submissions("k").await.unwrap();
            let seen: Vec<(i64, Option<&str>, i64, i64, &str)> = subs
                .iter()
                .map(|x| {
                    (
                        x.submission_id,
                        x.slurm_job_id.as_deref(),
                        x.tasks,
                        x.jobs,
                        x.shard_dir.as_str(),
                    )
                })
                .collect();
            assert_eq!(
                seen,
                [
                    (first, Some("4242"), 2, 5, "d1"),
                    (second, None, 1, 1, "d2")
                ]
            );
            assert_eq!(
                s.shards("k").await.unwrap(),
                [
                    "d1/shard-0.sqlite",
                    "d1/shard-1.sqlite",
                    "d2/shard-0.sqlite"
                ]
            );
            assert!(s.shards("other").await.unwrap().is_empty());
            assert!(s.submissions("other").await.unwrap().is_empty());
        });
    }

    /// A closed store is one file: closing folds the write-ahead log into the database and
    /// removes it, so a shard can be handed on (copied, moved, merged) as that file alone.
    #[test]
    fn a_closed_store_is_one_file() {
        on_a_new_store(|s, path| async move {
            // The store names its file (`sweep gc` measures the file by that name).
            assert_eq!(s.path(), path.display().to_string());
            plan_one(&s).await;
            s.close().await;
            let wal = path.with_extension("sqlite-wal");
            assert!(
                !wal.exists() || std::fs::metadata(&wal).unwrap().len() == 0,
                "the log is left beside the closed store"
            );
            // The file alone, copied while the store value is still alive.
            let copy = path.with_file_name("copy.sqlite");
            std::fs::copy(&path, &copy).unwrap();
            let c = open_read_only(&copy).await.unwrap();
            let jobs: i64 = sqlx::query_scalar("SELECT count(*) FROM jobs")
                .fetch_one(c.pool())
                .await
                .unwrap();
            assert_eq!(jobs, 1);
            drop(s);
        });
    }

    /// A campaign is named exactly: none before it is planned, the planned one after, and no
    /// other name (what `run`, `report`, `gc` and `merge` check before they read).
    #[test]
    fn a_campaign_is_found_by_its_exact_name_only() {
        on_a_new_store(|s, _| async move {
            let missing = |r: Result<()>| match r {
                Err(StoreError::NoCampaign(name)) => name,
                other => panic!("expected NoCampaign, got {other:?}"),
            };
            assert_eq!(missing(s.require_campaign("k").await), "k");
            plan_one(&s).await;
            s.require_campaign("k").await.unwrap();
            assert_eq!(missing(s.require_campaign("K").await), "K");
            assert_eq!(missing(s.require_campaign("").await), "");
        });
    }
}

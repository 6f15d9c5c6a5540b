//! The rows the store takes and hands out: plain data, named after its tables' columns.

use super::Damage;
use sqlx::Row;

/// A job as planned: its id, its run config's id, and the columns users query by.
#[derive(Clone, Debug, PartialEq)]
pub struct JobRow {
    pub job_id: JobId,
    pub config_id: ConfigId,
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
    pub config_id: ConfigId,
    pub t_end_t0: f64,
    pub stop_temperature: Option<f64>,
    /// Threads each of the campaign's jobs runs on (1 to 256).
    pub threads: i64,
}

/// A stored job given a new run by a plan: see `Store::plan`.
#[derive(Clone, Debug, PartialEq)]
pub struct Retarget {
    pub job_id: JobId,
    /// The run config the job is run to from now on, and its end.
    pub config_id: ConfigId,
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
    /// Whether a cluster wraps or is box-long; `None` in rows stored before it was recorded.
    pub box_long: Option<bool>,
    pub coordination: f64,
    pub coordination_largest: f64,
    /// events, core_collisions, bond_formations, captures, ruptures, dc_reflections, wall_hits,
    /// cell_crossings, list_exits.
    pub counters: [i64; 9],
}

/// The event counters of a sample, in the order of [`SampleRow::counters`]: their columns.
pub const COUNTERS: [&str; 9] = [
    "events",
    "core_collisions",
    "bond_formations",
    "captures",
    "ruptures",
    "dc_reflections",
    "wall_hits",
    "cell_crossings",
    "list_exits",
];

impl<'r> sqlx::FromRow<'r, sqlx::sqlite::SqliteRow> for SampleRow {
    /// By column name: a row with the columns of `samples` (its index as `idx`).
    fn from_row(r: &'r sqlx::sqlite::SqliteRow) -> std::result::Result<Self, sqlx::Error> {
        let mut counters = [0i64; 9];
        for (c, name) in counters.iter_mut().zip(COUNTERS) {
            *c = r.try_get(name)?;
        }
        Ok(SampleRow {
            idx: r.try_get("idx")?,
            t: r.try_get("t")?,
            t_over_t0: r.try_get("t_over_t0")?,
            temperature: r.try_get("temperature")?,
            t_trans: r.try_get("t_trans")?,
            t_rot: r.try_get("t_rot")?,
            t_int: r.try_get("t_int")?,
            f_trans: r.try_get("f_trans")?,
            f_rot: r.try_get("f_rot")?,
            f_int: r.try_get("f_int")?,
            n_clusters: r.try_get("n_clusters")?,
            mean_mass: r.try_get("mean_mass")?,
            largest_mass: r.try_get("largest_mass")?,
            largest_fraction: r.try_get("largest_fraction")?,
            spanning: r.try_get("spanning")?,
            box_long: r.try_get("box_long")?,
            coordination: r.try_get("coordination")?,
            coordination_largest: r.try_get("coordination_largest")?,
            counters,
        })
    }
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
    pub job_id: JobId,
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
    /// A job from a row with the columns job_id, film, phi, n, d_c, seed, temperature0,
    /// boundary, restitution and attempts, and the run config's text as `config` (read by
    /// name; a job whose run config is missing reads as an empty text).
    pub(crate) fn from_row(
        row: &sqlx::sqlite::SqliteRow,
    ) -> std::result::Result<StoredJob, sqlx::Error> {
        Ok(StoredJob {
            job_id: row.try_get("job_id")?,
            film: row.try_get("film")?,
            phi: row.try_get("phi")?,
            n: row.try_get("n")?,
            d_c: row.try_get("d_c")?,
            seed: row.try_get("seed")?,
            temperature0: row.try_get("temperature0")?,
            boundary: row.try_get("boundary")?,
            restitution: row.try_get("restitution")?,
            attempts: row.try_get("attempts")?,
            config: row
                .try_get::<Option<String>, _>("config")?
                .unwrap_or_default(),
        })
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
    pub job_id: JobId,
    pub claimed_by: String,
    pub heartbeat_at: f64,
}

/// What the single writer applies, in order, batched into transactions.
#[derive(Debug)]
pub enum Write {
    Sample {
        job_id: JobId,
        row: SampleRow,
        distributions: Vec<Distribution>,
    },
    Checkpoint {
        job_id: JobId,
        next_sample: i64,
        state: Vec<u8>,
    },
    /// A frame of the gas (stored once per job and sample index).
    Frame {
        job_id: JobId,
        idx: i64,
        t: f64,
        particles: i64,
        frame: Vec<u8>,
    },
    /// The final fits (made with run config `config_id`), distributions, the end state and the
    /// state `done`, in one transaction.
    Done {
        job_id: JobId,
        worker: String,
        config_id: ConfigId,
        end_state: EndState,
        fits: Vec<FitRow>,
        distributions: Vec<Distribution>,
        usage: Usage,
    },
    Failed {
        job_id: JobId,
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
        job_id: JobId,
        worker: String,
        usage: Usage,
    },
}

/// Resources a job used in one attempt.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Usage {
    pub events: i64,
    /// CPU of the simulation: of its one thread, or threads x wall time on several (their
    /// helpers wait by spinning, so that is the CPU they hold).
    pub cpu_seconds: f64,
    pub wall_seconds: f64,
    /// Threads the attempt ran on (the job keeps the most of its attempts).
    pub threads: i64,
}

/// A job's state as stored (the `jobs.state` column, checked by the schema).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, sqlx::Type)]
#[sqlx(rename_all = "lowercase")]
pub enum JobState {
    /// Waiting to be claimed (new, released with a checkpoint, or to be extended).
    Pending,
    /// Claimed by a worker.
    Running,
    /// Finished, with its fits.
    Done,
    /// Its last attempt failed (`sweep run --retry-failed` queues it again).
    Failed,
}

impl JobState {
    /// The stored text.
    pub fn as_str(self) -> &'static str {
        match self {
            JobState::Pending => "pending",
            JobState::Running => "running",
            JobState::Done => "done",
            JobState::Failed => "failed",
        }
    }
}

impl std::fmt::Display for JobState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Where a campaign's job stands in `sweep status`: its state, except that a job the campaign
/// has its fits of counts as done, and a pending job with an end state waits to be extended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, sqlx::Type)]
#[sqlx(rename_all = "lowercase")]
pub enum PointState {
    Pending,
    Running,
    Done,
    Failed,
    /// Pending, to continue from its end state to a later end.
    Extend,
}

impl PointState {
    pub fn as_str(self) -> &'static str {
        match self {
            PointState::Pending => "pending",
            PointState::Running => "running",
            PointState::Done => "done",
            PointState::Failed => "failed",
            PointState::Extend => "extend",
        }
    }
    /// Whether the job still has simulation ahead of it.
    pub fn has_work_left(self) -> bool {
        matches!(
            self,
            PointState::Pending | PointState::Running | PointState::Extend
        )
    }
}

/// Defines a string id type of the store: stored and bound as TEXT, shown as its text, and
/// usable as a `&str` (it derefs to one).
macro_rules! text_id {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(
            Clone,
            Debug,
            Default,
            PartialEq,
            Eq,
            PartialOrd,
            Ord,
            Hash,
            sqlx::Type,
            serde::Serialize,
            serde::Deserialize,
        )]
        #[sqlx(transparent)]
        #[serde(transparent)]
        pub struct $name(pub String);

        impl $name {
            /// The id's text.
            pub fn as_str(&self) -> &str {
                &self.0
            }
        }
        impl std::ops::Deref for $name {
            type Target = str;
            fn deref(&self) -> &str {
                &self.0
            }
        }
        impl std::borrow::Borrow<str> for $name {
            fn borrow(&self) -> &str {
                &self.0
            }
        }
        impl AsRef<str> for $name {
            fn as_ref(&self) -> &str {
                &self.0
            }
        }
        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(&self.0)
            }
        }
        impl From<String> for $name {
            fn from(s: String) -> $name {
                $name(s)
            }
        }
        impl From<&str> for $name {
            fn from(s: &str) -> $name {
                $name(s.to_string())
            }
        }
        impl From<$name> for String {
            fn from(id: $name) -> String {
                id.0
            }
        }
        impl PartialEq<str> for $name {
            fn eq(&self, other: &str) -> bool {
                self.0 == other
            }
        }
        impl PartialEq<&str> for $name {
            fn eq(&self, other: &&str) -> bool {
                self.0 == *other
            }
        }
        impl PartialEq<String> for $name {
            fn eq(&self, other: &String) -> bool {
                &self.0 == other
            }
        }
        impl PartialEq<$name> for String {
            fn eq(&self, other: &$name) -> bool {
                self == &other.0
            }
        }
    };
}

text_id!(
    /// A job's id: 16 hex digits of SHA-256 over its identity (`campaign::JobSpec::id`).
    JobId
);
text_id!(
    /// A run config's id: 16 hex digits of SHA-256 over its canonical text.
    ConfigId
);

//! The campaign engine: what `sweep` does with the simulator and the store together. Planning a
//! sweep file, running a campaign's jobs on a worker pool with one writer, refitting stored
//! samples, submitting to a batch scheduler and merging its shards. A test, a notebook or
//! another binary can drive a whole campaign through these functions; the command line only
//! parses arguments, calls one of them and prints.
//!
//! This module prints nothing: what a caller may want to show comes back in return values or
//! through the [`engine::Progress`] callback.

pub mod clock;
pub mod doctor;
pub mod engine;
pub mod merge;
pub mod plan;
pub mod refit;
pub mod rows;
pub mod single;
pub mod submit;

pub use engine::{Ended, Progress, RunOptions, StopToken, Summary, run_campaign};

use crate::store::{Store, StoreError};
use std::path::PathBuf;

/// What can go wrong in the engine, each naming what it was doing.
#[derive(Debug, thiserror::Error)]
pub enum ExecError {
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error(transparent)]
    Spec(#[from] crate::campaign::SpecError),
    #[error(transparent)]
    Sched(#[from] crate::sched::SchedError),
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
    #[error(transparent)]
    Export(#[from] crate::export::ExportError),
    #[error("cannot read {what} {}: {source}", path.display())]
    Read {
        what: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot write {what} {}: {source}", path.display())]
    Write {
        what: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("invariant broken at t = {t}: {what}")]
    Invariant {
        t: f64,
        #[source]
        what: crate::sim::Violation,
    },
    #[error("cannot start the store's runtime: {0}")]
    Runtime(#[source] std::io::Error),
    #[error(
        "no job id starts with {prefix:?} (see `sweep query \"select job_id, film, phi, n, seed from jobs\"`)"
    )]
    NoJob { prefix: String },
    #[error("{prefix:?} is the start of several job ids ({some}...): give more of it")]
    AmbiguousJob { prefix: String, some: String },
    #[error(
        "job {job} has no stored frames (frames are stored when a job finishes, and at `snapshots_t0`)"
    )]
    NoFrames { job: String },
    #[error(transparent)]
    Build(#[from] crate::campaign::BuildError),
    #[error("no campaigns in {0}: run a sweep first")]
    NoCampaigns(String),
    /// An option out of its range (the message names it).
    #[error("{0}")]
    Options(String),
    /// Stored rows that contradict each other.
    #[error("job {job}: {what}")]
    Inconsistent { job: String, what: String },
    #[error("job {job}: {source}")]
    StoredJob {
        job: String,
        #[source]
        source: rows::StoredJobError,
    },
    #[error("cannot merge {}: {source}", shard.display())]
    Merge {
        shard: PathBuf,
        #[source]
        source: StoreError,
    },
    #[error("cannot start the worker pool: {0}")]
    Pool(#[from] rayon::ThreadPoolBuildError),
    #[error("the writer task failed: {0}")]
    Writer(String),
    #[error(
        "cannot store results in {path}: {source} (what was stored before is intact; the jobs resume from their checkpoints when `sweep run` is started again)"
    )]
    Storing {
        path: String,
        #[source]
        source: StoreError,
    },
}

/// The campaigns a command acts on: the one named (which must exist), or every campaign, oldest
/// first.
pub async fn campaigns_in_scope(
    store: &Store,
    campaign: Option<&str>,
) -> Result<Vec<String>, ExecError> {
    match campaign {
        Some(c) => {
            store.require_campaign(c).await?;
            Ok(vec![c.to_string()])
        }
        None => Ok(store.campaigns().await?),
    }
}

/// A campaign picked by [`campaign_or_newest`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Picked {
    pub name: String,
    /// How many campaigns there were to pick from when none was named (0 when it was named).
    pub among: usize,
}

/// The campaign named (which must exist), or else the newest one.
pub async fn campaign_or_newest(store: &Store, named: Option<&str>) -> Result<Picked, ExecError> {
    if let Some(c) = named {
        store.require_campaign(c).await?;
        return Ok(Picked {
            name: c.to_string(),
            among: 0,
        });
    }
    let all = store.campaigns().await?;
    match all.last() {
        None => Err(ExecError::NoCampaigns(store.path().to_string())),
        Some(last) => Ok(Picked {
            name: last.clone(),
            among: all.len(),
        }),
    }
}

/// Opens a store for reading and writing (see [`crate::store::open`]) and gives the jobs planned
/// before schema 7 the ids of today (see [`migrate_ids`]).
pub async fn open_store(path: &std::path::Path, create: bool) -> Result<Store, ExecError> {
    let store = crate::store::open(path, create).await?;
    migrate_ids(&store).await?;
    Ok(store)
}

/// Re-identifies the jobs planned before schema 7, whose ids hashed their whole run config, by
/// the ids of today (parameters and schedule only), keeping every result. Jobs that become one
/// (the same point run to two ends) keep the one that is done and ran furthest; the others'
/// campaigns link to it, and their own rows go (a shorter run of the same trajectory: its
/// campaigns see the survivor's samples up to their end, and are fitted again). Returns how
/// many jobs were re-identified.
pub async fn migrate_ids(store: &Store) -> Result<usize, ExecError> {
    let legacy = store.legacy_jobs().await?;
    if legacy.is_empty() {
        return Ok(0);
    }
    let mut groups: std::collections::BTreeMap<String, Vec<(bool, f64, String)>> =
        Default::default();
    for (job, state, t_end_t0) in &legacy {
        let spec = rows::spec_of_legacy(job).map_err(|source| ExecError::StoredJob {
            job: job.job_id.to_string(),
            source,
        })?;
        groups.entry(spec.id()).or_default().push((
            *state == crate::store::JobState::Done,
            t_end_t0.to_owned(),
            job.job_id.to_string(),
        ));
    }
    let (mut renames, mut merged) = (vec![], vec![]);
    for (new, mut list) in groups {
        list.sort_by(|a, b| b.0.cmp(&a.0).then(b.1.total_cmp(&a.1)).then(a.2.cmp(&b.2)));
        let survivor = list[0].2.clone();
        for (_, _, old) in &list[1..] {
            merged.push((old.clone(), survivor.clone()));
        }
        renames.push((survivor, new));
    }
    store.reidentify(&renames, &merged).await?;
    for c in store.campaigns().await? {
        refit::fill(store, &c).await?;
    }
    Ok(legacy.len())
}

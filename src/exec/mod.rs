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

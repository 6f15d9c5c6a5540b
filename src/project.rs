//! The front door: a [`Project`] is one result store and everything a user does with it, as
//! plain blocking calls. Open or create a store, plan a sweep file or a [`Campaign`] built in
//! code, run it with options, a stop token and a progress callback, refit, report, export,
//! query and close. The caller needs no async runtime: the project owns one.
//!
//! ```no_run
//! use sweep::{Project, RunOptions, StopToken};
//! let project = Project::create("sweep.sqlite")?;
//! let campaign = sweep::load_sweep_file("sweeps/quick.toml")?;
//! project.plan(&campaign)?;
//! let summary = project.run(&RunOptions::new(Some(campaign.name.clone())), &StopToken::new(), |_| {})?;
//! println!("{} jobs done", summary.done);
//! for e in project.exponents(&campaign.name)? {
//!     println!("{} phi {} seed {}: t0 {:?}", e.film, e.phi, e.seed, e.t0);
//! }
//! project.close();
//! # Ok::<(), sweep::Error>(())
//! ```
//!
//! The command line is a client of this type like any other program: each command parses its
//! arguments, calls one method and prints.

use crate::analysis::frame::Frame;
use crate::campaign::{Campaign, CostModel};
use crate::exec;
use crate::store::{self, Store};
use std::path::{Path, PathBuf};
use std::time::Duration;

pub use crate::exec::ExecError;
pub use crate::exec::Picked;
pub use crate::exec::doctor::Diagnosis;
pub use crate::exec::engine::{Ended, Progress, RunOptions, StopToken, Summary};
pub use crate::exec::plan::{DryRun, Options as PlanOptions, Planned};
pub use crate::exec::refit::{Mode as RefitMode, Refitted};
pub use crate::exec::single::{Queue, SimOptions, SimRun, Tuning, simulate};
pub use crate::exec::submit::{SubmitOptions, Submitted};
pub use crate::export::{
    ExportError, ExportedFile, Format as ExportFormat, Options as ExportOptions, csv_field,
};
pub use crate::report::Built;
pub use crate::sched::Scheduler;
pub use crate::sched::slurm::{Slurm, parse_time as parse_slurm_time};
pub use crate::store::{
    CampaignStatus, Cell, ConfigId, Dropped, FitRow, JobExponents, JobId, JobState, MergeCounts,
    PointState, PointStatus, Problem, QueryResult, Submission, Table as ExportTable,
};

/// Every error of the library: each names what it was doing, the file, the campaign or the job.
pub type Error = ExecError;

/// Reads and validates a sweep file; nothing is written anywhere.
pub fn load_sweep_file(path: impl AsRef<Path>) -> Result<Campaign, Error> {
    exec::plan::load(path.as_ref())
}

/// A result store opened for use: its SQLite file, and the runtime its calls run on.
pub struct Project {
    store: Store,
    runtime: tokio::runtime::Runtime,
}

/// A stored frame of a job's gas, picked by [`Project::frame`].
#[derive(Debug)]
pub struct FrameAt {
    pub job_id: JobId,
    /// The sample index the frame was taken at.
    pub idx: i64,
    /// The time, in units of MODEL.md.
    pub t: f64,
    /// The job's closed-form t0.
    pub t0: f64,
    pub frame: Frame,
}

/// One stored frame's place: the sample index, its time and the particle count.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameInfo {
    pub idx: i64,
    pub t: f64,
    pub particles: i64,
}

/// The async runtime of the store: two threads are plenty for one SQLite file.
fn runtime() -> Result<tokio::runtime::Runtime, Error> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(ExecError::Runtime)
}

impl Project {
    /// Opens the store at `path` for reading and writing, creating it if it is missing, and
    /// brings an older schema up to date (the jobs planned before schema 7 get today's ids).
    pub fn create(path: impl AsRef<Path>) -> Result<Project, Error> {
        Project::with(|| exec::open_store(path.as_ref(), true))
    }

    /// Opens an existing store for reading and writing (a missing file is an error), bringing
    /// an older schema up to date.
    pub fn open(path: impl AsRef<Path>) -> Result<Project, Error> {
        Project::with(|| exec::open_store(path.as_ref(), false))
    }

    /// Opens an existing store without writing to it (an older schema is read as it is; see
    /// [`Project::require_current`]).
    pub fn open_read_only(path: impl AsRef<Path>) -> Result<Project, Error> {
        let path = path.as_ref().to_path_buf();
        Project::with(|| async move { Ok(store::open_read_only(&path).await?) })
    }

    fn with<F, Fut>(open: F) -> Result<Project, Error>
    where
        F: FnOnce() -> Fut,
        Fut: std::future::Future<Output = Result<Store, Error>>,
    {
        let runtime = runtime()?;
        let store = runtime.block_on(open())?;
        Ok(Project { store, runtime })
    }

    fn block<T>(&self, f: impl std::future::Future<Output = Result<T, Error>>) -> Result<T, Error> {
        self.runtime.block_on(f)
    }

    /// The store's file.
    pub fn path(&self) -> &str {
        self.store.path()
    }

    /// Refuses a store of an older schema, which only a writable open migrates (`doing` names
    /// what needed the current schema, for the message).
    pub fn require_current(&self, doing: &str) -> Result<(), Error> {
        self.block(async { Ok(self.store.require_current(doing).await?) })
    }

    /// The campaigns, oldest first.
    pub fn campaigns(&self) -> Result<Vec<String>, Error> {
        self.block(async { Ok(self.store.campaigns().await?) })
    }

    /// The campaigns a command acts on: the one named (which must exist), or every campaign.
    pub fn campaigns_in_scope(&self, campaign: Option<&str>) -> Result<Vec<String>, Error> {
        self.block(exec::campaigns_in_scope(&self.store, campaign))
    }

    /// The campaign named (which must exist), or else the newest one.
    pub fn campaign_or_newest(&self, named: Option<&str>) -> Result<Picked, Error> {
        self.block(exec::campaign_or_newest(&self.store, named))
    }

    /// Stores a campaign's jobs (see [`Project::plan_with`]) with the default options.
    pub fn plan(&self, campaign: &Campaign) -> Result<Planned, Error> {
        self.plan_with(campaign, PlanOptions::default())
    }

    /// Stores a campaign's jobs: new ones are added, stored ones it runs further are extended
    /// from their end states or moved to its end, finished ones are fitted with its windows.
    /// Planning twice adds nothing.
    pub fn plan_with(&self, campaign: &Campaign, opts: PlanOptions) -> Result<Planned, Error> {
        self.block(exec::plan::plan_with(&self.store, campaign, opts))
    }

    /// What planning `campaign` would do and what it would cost, writing nothing.
    pub fn dry_run(&self, campaign: &Campaign) -> Result<DryRun, Error> {
        self.block(exec::plan::dry_run(Some(&self.store), campaign))
    }

    /// [`Project::dry_run`] against the store at `path` if it exists, or against an empty
    /// store (the default cost model) if it does not; nothing is created.
    pub fn dry_run_at(path: impl AsRef<Path>, campaign: &Campaign) -> Result<DryRun, Error> {
        let path = path.as_ref();
        if path.exists() {
            let project = Project::open_read_only(path)?;
            project.require_current("plan --dry-run")?;
            project.dry_run(campaign)
        } else {
            runtime()?.block_on(exec::plan::dry_run(None, campaign))
        }
    }

    /// Runs the pending jobs of `opts.campaign` (or of every campaign) until none is left or
    /// `stop` is set, calling `progress` on the way. Failed jobs are counted in the summary;
    /// the error is for a store that cannot be read or written.
    pub fn run(
        &self,
        opts: &RunOptions,
        stop: &StopToken,
        mut progress: impl FnMut(Progress) + Send,
    ) -> Result<Summary, Error> {
        self.block(exec::run_campaign(&self.store, opts, stop, &mut progress))
    }

    /// Fits a campaign's stored runs again with this build's fits (see [`RefitMode`]).
    pub fn refit(&self, campaign: &str, mode: RefitMode) -> Result<Refitted, Error> {
        self.block(exec::refit::refit(&self.store, campaign, mode))
    }

    /// The campaign's report (figures, CSVs and `index.html`) written into the folder `out`.
    pub fn report(&self, campaign: &str, out: impl AsRef<Path>) -> Result<Built, Error> {
        self.block(async { Ok(crate::report::build(&self.store, campaign, out.as_ref()).await?) })
    }

    /// Writes `campaign`'s tidy tables into the folder `out`, one file per table (Parquet or
    /// CSV): the jobs with their fits, the per-point means, the samples and the distributions.
    pub fn export(
        &self,
        campaign: &str,
        out: impl AsRef<Path>,
        options: &ExportOptions,
    ) -> Result<Vec<ExportedFile>, Error> {
        self.block(async {
            Ok(crate::export::export(&self.store, campaign, out.as_ref(), options).await?)
        })
    }

    /// Read-only SQL over the store, as typed cells.
    pub fn query(&self, sql: &str) -> Result<QueryResult, Error> {
        self.block(async { Ok(store::read_only_query(&self.store, sql).await?) })
    }

    /// Each job's fitted exponents in `campaign` (the `exponents` view), by job.
    pub fn exponents(&self, campaign: &str) -> Result<Vec<JobExponents>, Error> {
        self.block(async {
            self.store.require_campaign(campaign).await?;
            Ok(self.store.exponents(campaign).await?)
        })
    }

    /// A campaign's jobs by state over its grid, with the CPU spent.
    pub fn status(&self, campaign: &str) -> Result<CampaignStatus, Error> {
        self.block(async { Ok(store::status(&self.store, campaign).await?) })
    }

    /// The cost model fitted to the store's finished jobs (the default without any).
    pub fn cost_model(&self) -> Result<CostModel, Error> {
        self.block(exec::plan::cost_model(&self.store))
    }

    /// A campaign's batch submissions, oldest first.
    pub fn submissions(&self, campaign: &str) -> Result<Vec<Submission>, Error> {
        self.block(async { Ok(self.store.submissions(campaign).await?) })
    }

    /// Examines the store; with `repair`, mends what can be mended without deleting a good
    /// result. A claim is dead when its process is gone from this host or its heartbeat is
    /// older than `stale_after`.
    pub fn doctor(&self, stale_after: Duration, repair: bool) -> Result<Diagnosis, Error> {
        self.block(exec::doctor::doctor(&self.store, stale_after, repair))
    }

    /// Drops the end states of a campaign's finished jobs (or of every campaign's): those jobs
    /// can then only be run again from the start, not extended.
    pub fn drop_end_states(&self, campaign: Option<&str>) -> Result<Dropped, Error> {
        self.block(async {
            if let Some(c) = campaign {
                self.store.require_campaign(c).await?;
            }
            Ok(store::drop_end_states(&self.store, campaign).await?)
        })
    }

    /// Packs a campaign's unfinished jobs into shards and submits them to `scheduler` as one
    /// array (shards beside the store unless `opts.shard_dir` says otherwise).
    pub fn submit(
        &self,
        opts: &SubmitOptions,
        scheduler: &dyn crate::sched::Scheduler,
    ) -> Result<Submitted, Error> {
        let db = PathBuf::from(self.store.path());
        self.block(exec::submit::submit(&self.store, &db, opts, scheduler))
    }

    /// The shard files of a campaign's submissions (or of every campaign's) that exist.
    pub fn recorded_shards(&self, campaign: Option<&str>) -> Result<Vec<PathBuf>, Error> {
        self.block(exec::merge::recorded_shards(&self.store, campaign))
    }

    /// Merges each shard in turn (idempotent) and says what each added.
    pub fn merge(&self, shards: &[PathBuf]) -> Result<Vec<(PathBuf, MergeCounts)>, Error> {
        self.block(exec::merge::merge_all(&self.store, shards))
    }

    /// The one job whose id starts with `prefix`.
    pub fn find_job(&self, prefix: &str) -> Result<String, Error> {
        let ids = self.block(async { Ok(self.store.jobs_with_prefix(prefix).await?) })?;
        match ids.as_slice() {
            [] => Err(ExecError::NoJob {
                prefix: prefix.to_string(),
            }),
            [one] => Ok(one.clone()),
            many => Err(ExecError::AmbiguousJob {
                prefix: prefix.to_string(),
                some: many.join(", "),
            }),
        }
    }

    /// The frames stored for a job, in time order, and the job's t0.
    pub fn frames(&self, job_id: &str) -> Result<(Vec<FrameInfo>, f64), Error> {
        self.block(async {
            let frames = self.store.frames_of(job_id).await?;
            let t0 = self
                .store
                .job_t0_theory(job_id)
                .await?
                .ok_or_else(|| ExecError::NoJob {
                    prefix: job_id.to_string(),
                })?;
            let list = frames
                .into_iter()
                .map(|(_, idx, t, particles)| FrameInfo { idx, t, particles })
                .collect();
            Ok((list, t0))
        })
    }

    /// A job's stored frame nearest `t_t0` (in t0), or its last frame without one; checked
    /// against its checksum and decoded.
    pub fn frame(&self, job_id: &str, t_t0: Option<f64>) -> Result<FrameAt, Error> {
        let (frames, t0) = self.frames(job_id)?;
        let pick = match t_t0 {
            None => frames.last(),
            Some(x) => frames
                .iter()
                .min_by(|p, q| (p.t / t0 - x).abs().total_cmp(&(q.t / t0 - x).abs())),
        };
        let Some(pick) = pick else {
            return Err(ExecError::NoFrames {
                job: job_id.to_string(),
            });
        };
        let bytes = self
            .block(async { Ok(self.store.frame(job_id, pick.idx).await?) })?
            .ok_or_else(|| ExecError::NoFrames {
                job: job_id.to_string(),
            })?;
        let frame = Frame::decode(&bytes).map_err(|e| ExecError::Inconsistent {
            job: job_id.to_string(),
            what: e.to_string(),
        })?;
        Ok(FrameAt {
            job_id: job_id.into(),
            idx: pick.idx,
            t: pick.t,
            t0,
            frame,
        })
    }

    /// Closes the store, checkpointing its write-ahead log into the file, so that a copy of
    /// the file alone holds every result.
    pub fn close(self) {
        self.runtime.block_on(self.store.close());
    }
}

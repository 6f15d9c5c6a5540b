//! Planning: a sweep file read and validated, then its jobs added to a store.

use super::{ExecError, clock::host, rows::job_row};
use crate::analysis::schedule::same_time;
use crate::campaign::cost::{CostModel, Done, DoneThreaded, Source};
use crate::campaign::{Campaign, parse};
use crate::campaign::{JobSpec, RunConfig};
use crate::store::{CampaignRun, JobState, PlanCounts, Provenance, Retarget, Store};
use std::path::Path;

/// Reads and validates a sweep file; nothing is written anywhere.
pub fn load(path: &Path) -> Result<Campaign, ExecError> {
    let text = std::fs::read_to_string(path).map_err(|source| ExecError::Read {
        what: "the sweep file",
        path: path.to_path_buf(),
        source,
    })?;
    Ok(parse(&path.display().to_string(), &text)?)
}

/// Where a plan or a submission came from: `file` and its text, this build and this host.
pub fn provenance(file: String, file_text: String) -> Provenance {
    Provenance {
        file,
        file_text,
        sweep_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit: option_env!("SWEEP_GIT_COMMIT").map(str::to_string),
        host: host(),
    }
}

/// What planning does to one job of the file.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Not stored: added.
    New,
    /// Stored and as far as the file needs, fitted with the file's run config: left alone.
    Leave,
    /// Finished, and the file's windows or (earlier) end are new for it: its stored samples are
    /// fitted again; nothing is simulated.
    Refit,
    /// Finished, and the file runs it further: continued from its end state (at `from_t0`).
    Extend { run: RunConfig, from_t0: f64 },
    /// Not finished: from now on run to the file's (later) end or with its frames.
    Retarget { run: RunConfig },
    /// Finished with a later end asked for, but its end state was dropped.
    NotExtendable,
    /// Running to an earlier end now: the file is to be planned again when it is done.
    Running,
}

/// The run config a stored job is run to.
fn stored_run(id: &str, st: &crate::store::StoredRun) -> Result<RunConfig, ExecError> {
    serde_json::from_str(&st.config).map_err(|e| ExecError::StoredJob {
        job: id.to_string(),
        source: super::rows::StoredJobError::Config(e),
    })
}

/// Each job of the file with what planning does to it, given the stored jobs; and the frames
/// asked for before the end a job has already run to (job, time in t0).
pub fn decide(
    c: &Campaign,
    stored: &std::collections::HashMap<String, crate::store::StoredRun>,
) -> Result<(Vec<Action>, Vec<(String, f64)>), ExecError> {
    let config_id = c.run.id();
    let (mut actions, mut missed) = (vec![], vec![]);
    for j in &c.jobs {
        let id = j.id();
        let Some(st) = stored.get(&id) else {
            actions.push(Action::New);
            continue;
        };
        let target = stored_run(&id, st)?;
        let further = j.run.goes_beyond(&target);
        let new_frames: Vec<f64> = j
            .run
            .snapshots_t0
            .iter()
            .copied()
            .filter(|x| !target.snapshots_t0.contains(x))
            .collect();
        let t0 = j.t0_theory();
        // New frame times before where the job has run cannot be had by running it further;
        // the others are taken when it is.
        let before = |x: f64| st.reached.is_some_and(|r| x * t0 <= r);
        missed.extend(
            new_frames
                .iter()
                .filter(|&&x| before(x))
                .map(|&x| (id.clone(), x)),
        );
        let later_frames = new_frames.iter().any(|&x| !before(x));
        let done = st.state == JobState::Done;
        let action = if !further && !later_frames {
            if done && !st.fitted.contains(&config_id) {
                Action::Refit
            } else {
                Action::Leave
            }
        } else {
            let run = j.run.furthest(&target);
            match st.state {
                JobState::Running => Action::Running,
                JobState::Done if further && !st.end_state => Action::NotExtendable,
                JobState::Done if further => Action::Extend {
                    run,
                    from_t0: st.reached.unwrap_or(0.0) / t0,
                },
                _ => Action::Retarget { run },
            }
        };
        actions.push(action);
    }
    Ok((actions, missed))
}

/// What planning did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Planned {
    pub counts: PlanCounts,
    /// Finished jobs queued again to continue from their end states to a later end.
    pub extended: usize,
    /// Unfinished jobs whose run was moved to a later end (or more frames).
    pub retargeted: usize,
    /// Finished jobs whose end state was dropped: they cannot be extended, only run again.
    pub not_extendable: Vec<String>,
    /// Jobs running now: a later end reaches them when the file is planned again after they
    /// finish.
    pub running: usize,
    /// (job, time in t0) of frames asked for before the end a job has already run to: they
    /// cannot be had without running the job again.
    pub frames_missed: Vec<(String, f64)>,
    /// Finished jobs fitted with the campaign's own run config (a new fit window or an earlier
    /// end); nothing is simulated for them.
    pub refitted: usize,
    /// Jobs run again from t = 0 on request (`Options::rerun_*`).
    pub rerun: usize,
}

/// Choices for what cannot be had otherwise.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// Run again from t = 0 the finished jobs that the file runs further but whose end states
    /// were dropped.
    pub rerun_from_start: bool,
    /// Run again from t = 0 the jobs that have run past a frame time the file newly asks for.
    pub rerun_for_snapshots: bool,
}

/// Stores the campaign's jobs with the default [`Options`]: see [`plan_with`].
pub async fn plan(store: &Store, c: &Campaign) -> Result<Planned, ExecError> {
    plan_with(store, c, Options::default()).await
}

/// Stores the campaign's jobs: new ones are added, stored ones that the file runs further are
/// extended (from their end states) or moved to the later end, and finished ones are fitted with
/// the file's windows and end where their fits of it are missing.
pub async fn plan_with(store: &Store, c: &Campaign, opts: Options) -> Result<Planned, ExecError> {
    let config_id = c.run.id();
    let stored = crate::store::stored_runs(store).await?;
    let (actions, missed) = decide(c, &stored)?;
    let mut configs = vec![(config_id.clone(), c.run.canonical())];
    let (mut retarget, mut reset) = (vec![], vec![]);
    let mut out = Planned::default();
    let rerun_snapshots: std::collections::HashSet<String> = if opts.rerun_for_snapshots {
        missed.iter().map(|(j, _)| j.clone()).collect()
    } else {
        Default::default()
    };
    for (j, action) in c.jobs.iter().zip(&actions) {
        let id = j.id();
        let target = |run: &RunConfig, extend: bool, keep: usize, park_frame: bool| Retarget {
            job_id: id.clone().into(),
            config_id: run.id().into(),
            t_end_t0: run.t_end_t0,
            extend,
            keep: keep as i64,
            park_frame,
        };
        if rerun_snapshots.contains(&id)
            || (opts.rerun_from_start && *action == Action::NotExtendable)
        {
            let run = match action {
                Action::Extend { run, .. } | Action::Retarget { run } => run.clone(),
                _ => j.run.furthest(&stored_run(&id, &stored[&id])?),
            };
            reset.push(target(&run, false, 0, false));
            configs.push((run.id(), run.canonical()));
            out.rerun += 1;
            continue;
        }
        match action {
            Action::New | Action::Leave | Action::Refit => {}
            Action::Running => out.running += 1,
            Action::NotExtendable => out.not_extendable.push(id.clone()),
            Action::Retarget { run } => {
                retarget.push(target(run, false, 0, false));
                configs.push((run.id(), run.canonical()));
                out.retargeted += (stored[&id].state != JobState::Done) as usize;
            }
            Action::Extend { run, .. } => {
                let longer = JobSpec {
                    params: j.params.clone(),
                    run: run.clone(),
                };
                let times = longer.sample_times();
                let stored_times = crate::store::sample_times(store, &id).await?;
                let keep = stored_times
                    .iter()
                    .zip(&times)
                    .take_while(|(a, b)| same_time(**a, **b))
                    .count();
                // The shorter run's end frame, at a sample both runs have, is no frame of the
                // longer run unless it asks for one there.
                let park_frame = keep == stored_times.len()
                    && keep > 0
                    && !longer.snapshot_indices().contains(&(keep - 1));
                retarget.push(target(run, true, keep, park_frame));
                configs.push((run.id(), run.canonical()));
                out.extended += 1;
            }
        }
    }
    out.frames_missed = missed
        .into_iter()
        .filter(|(j, _)| !rerun_snapshots.contains(j))
        .collect();
    configs.sort();
    configs.dedup();
    let campaign_run = CampaignRun {
        config_id: config_id.clone().into(),
        t_end_t0: c.run.t_end_t0,
        stop_temperature: c.run.stop_temperature,
        threads: c.threads as i64,
    };
    let rows: Vec<_> = c.jobs.iter().map(|j| job_row(j, &config_id)).collect();
    out.counts = store
        .plan(
            &c.name,
            c.description.as_deref(),
            &configs,
            &rows,
            &campaign_run,
            &retarget,
            &provenance(c.source.clone(), c.text.clone()),
        )
        .await?;
    if !reset.is_empty() {
        store.reset_jobs(&reset).await?;
    }
    out.refitted = super::refit::fill(store, &c.name).await?;
    Ok(out)
}

/// The cost model fitted to a store's finished jobs (the default without any).
pub async fn cost_model(store: &Store) -> Result<CostModel, ExecError> {
    let done: Vec<Done> = crate::store::done_work(store)
        .await?
        .into_iter()
        .map(|p| Done {
            film: p.film,
            phi: p.phi,
            n: p.n,
            jobs: p.jobs,
            cpu_seconds: p.cpu_seconds,
            work: p.work,
        })
        .collect();
    let threaded: Vec<DoneThreaded> = crate::store::threaded_work(store)
        .await?
        .into_iter()
        .map(|p| DoneThreaded {
            film: p.film,
            phi: p.phi,
            n: p.n,
            threads: p.threads as usize,
            jobs: p.jobs,
            wall_seconds: p.wall_seconds,
            work: p.work,
        })
        .collect();
    Ok(CostModel::fit(&done).with_threaded(&threaded))
}

/// New jobs of one (film, phi, n) that planning would add, and their estimated CPU seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct DryPoint {
    pub film: String,
    pub phi: f64,
    pub n: u32,
    pub jobs: usize,
    pub seconds: f64,
    pub source: Source,
}

/// What planning a sweep file would do, without writing anything.
#[derive(Clone, Debug, PartialEq)]
pub struct DryRun {
    /// New jobs by (film, phi, n), in plan order.
    pub new: Vec<DryPoint>,
    /// Finished jobs to be extended, by (film, phi, n): the CPU of the later part only.
    pub extend: Vec<DryPoint>,
    /// Finished jobs to be fitted again (new windows or an earlier end): no CPU to speak of.
    pub refit: usize,
    /// Unfinished jobs to be run to the file's later end (their CPU is in `status`).
    pub retarget: usize,
    /// Finished jobs the file runs further whose end states were dropped.
    pub not_extendable: usize,
    /// Jobs running now to an earlier end.
    pub running: usize,
    /// Frames asked for before the end a job has already run to.
    pub frames_missed: usize,
    /// Jobs of the file already in the store as far as it needs: planning leaves them alone.
    pub existing: usize,
    pub model: CostModel,
}

impl DryRun {
    pub fn new_jobs(&self) -> usize {
        self.new.iter().map(|p| p.jobs).sum()
    }
    pub fn extended_jobs(&self) -> usize {
        self.extend.iter().map(|p| p.jobs).sum()
    }
    /// The CPU seconds of the new jobs and of the extensions.
    pub fn seconds(&self) -> f64 {
        self.new.iter().chain(&self.extend).map(|p| p.seconds).sum()
    }
}

fn add(points: &mut Vec<DryPoint>, film: &str, phi: f64, n: u32, seconds: f64, source: Source) {
    match points
        .iter_mut()
        .find(|d| d.film == film && d.phi == phi && d.n == n)
    {
        Some(d) => {
            d.jobs += 1;
            d.seconds += seconds;
        }
        None => points.push(DryPoint {
            film: film.to_string(),
            phi,
            n,
            jobs: 1,
            seconds,
            source,
        }),
    }
}

/// What `plan` would do to `store` (None: a store that does not exist yet), with the CPU the new
/// jobs and the extensions would take by the store's cost model.
pub async fn dry_run(store: Option<&Store>, c: &Campaign) -> Result<DryRun, ExecError> {
    let (stored, model) = match store {
        Some(s) => (crate::store::stored_runs(s).await?, cost_model(s).await?),
        None => (Default::default(), CostModel::default()),
    };
    let (actions, missed) = decide(c, &stored)?;
    let mut d = DryRun {
        new: vec![],
        extend: vec![],
        refit: 0,
        retarget: 0,
        not_extendable: 0,
        running: 0,
        frames_missed: missed.len(),
        existing: 0,
        model,
    };
    for (j, action) in c.jobs.iter().zip(&actions) {
        let p = &j.params;
        let film = p.film.as_str();
        let (per, source) = d.model.per_particle_t0(film, p.phi, p.n as f64);
        match action {
            Action::New => add(
                &mut d.new,
                film,
                p.phi,
                p.n,
                per * p.n as f64 * j.run.t_end_t0,
                source,
            ),
            Action::Extend { run, from_t0 } => add(
                &mut d.extend,
                film,
                p.phi,
                p.n,
                per * p.n as f64 * (run.t_end_t0 - from_t0).max(0.0),
                source,
            ),
            Action::Refit => d.refit += 1,
            Action::Retarget { .. } => d.retarget += 1,
            Action::NotExtendable => d.not_extendable += 1,
            Action::Running => d.running += 1,
            Action::Leave => d.existing += 1,
        }
    }
    Ok(d)
}

//! Planning: a sweep file read and validated, then its jobs added to a store.

use super::{ExecError, clock::host, rows::job_row};
use crate::analysis::schedule::same_time;
use crate::campaign::cost::{CostModel, Done, Source};
use crate::campaign::{Campaign, parse};
use crate::campaign::{JobSpec, RunConfig};
use crate::store::{CampaignRun, PlanCounts, Provenance, Retarget, Store};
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
}

/// Stores the campaign's jobs: new ones are added, stored ones that the file runs further are
/// extended (from their end states) or moved to the later end, and finished ones are fitted with
/// the file's windows and end where their fits of it are missing.
pub async fn plan(store: &Store, path: &Path, c: &Campaign) -> Result<Planned, ExecError> {
    let config_id = c.run.id();
    let stored = crate::store::stored_runs(store).await?;
    let mut configs = vec![(config_id.clone(), c.run.canonical())];
    let (mut rows, mut retarget) = (vec![], vec![]);
    let mut out = Planned::default();
    for j in &c.jobs {
        let id = j.id();
        let Some(st) = stored.get(&id) else {
            rows.push(job_row(j, &config_id));
            continue;
        };
        // The link of a stored job to this campaign (and the campaign's own run of it).
        rows.push(job_row(j, &config_id));
        let target: RunConfig =
            serde_json::from_str(&st.config).map_err(|e| ExecError::StoredJob {
                job: id.clone(),
                source: super::rows::StoredJobError::Config(e),
            })?;
        let further = j.run.goes_beyond(&target);
        let new_frames = j
            .run
            .snapshots_t0
            .iter()
            .any(|x| !target.snapshots_t0.contains(x));
        if !further && !new_frames {
            continue;
        }
        let t0 = j.t0_theory();
        if let Some(reached) = st.reached {
            for &x in &j.run.snapshots_t0 {
                if !target.snapshots_t0.contains(&x) && x * t0 <= reached {
                    out.frames_missed.push((id.clone(), x));
                }
            }
        }
        let run = j.run.furthest(&target);
        let longer = JobSpec {
            params: j.params.clone(),
            run: run.clone(),
        };
        match st.state.as_str() {
            "running" => {
                out.running += 1;
                continue;
            }
            "done" if further && !st.end_state => {
                out.not_extendable.push(id.clone());
                continue;
            }
            "done" if further => {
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
                retarget.push(Retarget {
                    job_id: id.clone(),
                    config_id: run.id(),
                    t_end_t0: run.t_end_t0,
                    extend: true,
                    keep: keep as i64,
                    park_frame,
                });
                out.extended += 1;
            }
            _ => {
                retarget.push(Retarget {
                    job_id: id.clone(),
                    config_id: run.id(),
                    t_end_t0: run.t_end_t0,
                    extend: false,
                    keep: 0,
                    park_frame: false,
                });
                if st.state != "done" {
                    out.retargeted += 1;
                }
            }
        }
        configs.push((run.id(), run.canonical()));
    }
    configs.sort();
    configs.dedup();
    let campaign_run = CampaignRun {
        config_id: config_id.clone(),
        t_end_t0: c.run.t_end_t0,
        stop_temperature: c.run.stop_temperature,
    };
    out.counts = store
        .plan(
            &c.name,
            c.description.as_deref(),
            &configs,
            &rows,
            &campaign_run,
            &retarget,
            &provenance(path.display().to_string(), c.text.clone()),
        )
        .await?;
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
    Ok(CostModel::fit(&done))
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
    /// Jobs of the file already in the store: planning leaves them alone.
    pub existing: usize,
    pub model: CostModel,
}

impl DryRun {
    pub fn new_jobs(&self) -> usize {
        self.new.iter().map(|p| p.jobs).sum()
    }
    pub fn seconds(&self) -> f64 {
        self.new.iter().map(|p| p.seconds).sum()
    }
}

/// What `plan` would add to `store` (None: a store that does not exist yet), with the CPU the
/// new jobs would take by the store's cost model.
pub async fn dry_run(store: Option<&Store>, c: &Campaign) -> Result<DryRun, ExecError> {
    let (known, model) = match store {
        Some(s) => (crate::store::job_ids(s).await?, cost_model(s).await?),
        None => (Default::default(), CostModel::default()),
    };
    let mut new: Vec<DryPoint> = vec![];
    let mut existing = 0;
    for j in &c.jobs {
        if known.contains(&j.id()) {
            existing += 1;
            continue;
        }
        let p = &j.params;
        let film = p.film.as_str();
        let (per, source) = model.per_particle_t0(film, p.phi, p.n as f64);
        let seconds = per * p.n as f64 * j.run.t_end_t0;
        match new
            .iter_mut()
            .find(|d| d.film == film && d.phi == p.phi && d.n == p.n)
        {
            Some(d) => {
                d.jobs += 1;
                d.seconds += seconds;
            }
            None => new.push(DryPoint {
                film: film.to_string(),
                phi: p.phi,
                n: p.n,
                jobs: 1,
                seconds,
                source,
            }),
        }
    }
    Ok(DryRun {
        new,
        existing,
        model,
    })
}

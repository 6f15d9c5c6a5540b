//! Planning: a sweep file read and validated, then its jobs added to a store.

use super::{ExecError, clock::host, rows::job_row};
use crate::campaign::cost::{CostModel, Done, Source};
use crate::campaign::{Campaign, parse};
use crate::store::{PlanCounts, Provenance, Store};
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

/// Stores the campaign's jobs (only new ones are added) and says how many were new.
pub async fn plan(store: &Store, path: &Path, c: &Campaign) -> Result<PlanCounts, ExecError> {
    let config_id = c.run.id();
    let rows: Vec<_> = c.jobs.iter().map(|j| job_row(j, &config_id)).collect();
    Ok(store
        .plan(
            &c.name,
            c.description.as_deref(),
            &[(config_id.clone(), c.run.canonical())],
            &rows,
            &provenance(path.display().to_string(), c.text.clone()),
        )
        .await?)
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

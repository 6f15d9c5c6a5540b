//! Planning: a sweep file read and validated, then its jobs added to a store.

use super::{ExecError, clock::host, rows::job_row};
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

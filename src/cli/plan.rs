//! `sweep plan FILE`: expands a sweep file into jobs in the store.

use super::rows::job_row;
use crate::campaign::{Campaign, parse};
use crate::store::{PlanCounts, Provenance, Store};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Example:\n  sweep plan sweeps/quick.toml\n  sweep --db runs.sqlite plan sweeps/paper-small.toml"
)]
pub struct Args {
    /// The sweep file (TOML; see sweeps/README.md).
    pub file: PathBuf,
    /// Parse and expand only: print the job count, write nothing.
    #[arg(long)]
    pub dry_run: bool,
}

/// Reads and validates a sweep file; nothing is written anywhere.
pub fn load(path: &Path) -> Result<Campaign> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the sweep file {}", path.display()))?;
    Ok(parse(&path.display().to_string(), &text)?)
}

pub fn host() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: gethostname writes at most buf.len() bytes into the buffer we own.
    let rc = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) };
    if rc != 0 {
        return "unknown".into();
    }
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    String::from_utf8_lossy(&buf[..end]).into_owned()
}

pub fn provenance(path: &Path, c: &Campaign) -> Provenance {
    Provenance {
        file: path.display().to_string(),
        file_text: c.text.clone(),
        sweep_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit: option_env!("SWEEP_GIT_COMMIT").map(str::to_string),
        host: host(),
    }
}

/// Stores the campaign's jobs and says what was new.
pub async fn plan(store: &Store, path: &Path, c: &Campaign) -> Result<PlanCounts> {
    let config_id = c.run.id();
    let rows: Vec<_> = c.jobs.iter().map(|j| job_row(j, &config_id)).collect();
    let counts = store
        .plan(
            &c.name,
            c.description.as_deref(),
            &[(config_id.clone(), c.run.canonical())],
            &rows,
            &provenance(path, c),
        )
        .await?;
    let shared = if counts.shared > 0 {
        format!(
            " ({} of them already stored by another campaign)",
            counts.shared
        )
    } else {
        String::new()
    };
    eprintln!(
        "campaign {}: {} jobs in {}: {} new{shared}, {} already planned",
        c.name,
        counts.total,
        path.display(),
        counts.new,
        counts.total - counts.new
    );
    Ok(counts)
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    let c = load(&a.file)?;
    if a.dry_run {
        eprintln!(
            "campaign {}: {} jobs in {} (dry run: nothing written)",
            c.name,
            c.jobs.len(),
            a.file.display()
        );
        return Ok(());
    }
    super::runtime()?.block_on(async {
        let store = crate::store::open(db, true).await?;
        plan(&store, &a.file, &c).await?;
        anyhow::Ok(())
    })
}

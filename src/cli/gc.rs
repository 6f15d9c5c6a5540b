//! `sweep gc --end-states [--campaign C]`: drops what only extending needs.

use anyhow::{Result, bail};
use std::path::Path;
use sweep::Project;

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  sweep gc --end-states\n  sweep gc --end-states --campaign quick"
)]
pub struct Args {
    /// Drop the end states of finished jobs: they can then no longer be extended to a later
    /// end, only run again from the start.
    #[arg(long)]
    pub end_states: bool,
    /// Only the jobs of this campaign (a job shared with another campaign loses its end state
    /// for both).
    #[arg(long)]
    pub campaign: Option<String>,
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    if !a.end_states {
        bail!("nothing to collect: say what, e.g. `sweep gc --end-states`");
    }
    let project = Project::open(db)?;
    let d = project.drop_end_states(a.campaign.as_deref())?;
    let mib = |b: u64| b as f64 / (1024.0 * 1024.0);
    eprintln!(
        "dropped {} end states ({:.2} MiB); {} went from {:.2} MiB to {:.2} MiB; \
         those jobs can no longer be extended, only run again from the start",
        d.end_states,
        mib(d.bytes),
        db.display(),
        mib(d.file_before),
        mib(d.file_after)
    );
    project.close();
    Ok(())
}

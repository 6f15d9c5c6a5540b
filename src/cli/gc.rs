//! `sweep gc --end-states [--campaign C]`: drops what only extending needs.

use crate::exec::open_store as open;
use anyhow::{Result, bail};
use std::path::Path;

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
    super::runtime()?.block_on(async {
        let store = open(db, false).await?;
        if let Some(c) = &a.campaign {
            store.require_campaign(c).await?;
        }
        let d = crate::store::drop_end_states(&store, a.campaign.as_deref()).await?;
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
        store.close().await;
        Ok(())
    })
}

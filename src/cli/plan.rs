//! `sweep plan FILE`: expands a sweep file into jobs in the store.

use crate::exec::plan::{load, plan};
use anyhow::Result;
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
        let counts = plan(&store, &a.file, &c).await?;
        eprintln!("{}", super::show::planned_line(&c.name, &a.file, &counts));
        store.close().await;
        anyhow::Ok(())
    })
}

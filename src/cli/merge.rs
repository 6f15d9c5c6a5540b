//! `sweep merge [SHARD...]`: folds shard databases (one per Slurm array task) into this one.

use anyhow::Result;
use std::path::{Path, PathBuf};
use sweep::Project;

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  sweep merge                      (every shard of every submission recorded here)\n  sweep merge sweep.sqlite.shards/s1/task-3.sqlite"
)]
pub struct Args {
    /// Shard files (default: the shards of every recorded submission that exist).
    pub shards: Vec<PathBuf>,
    /// Only the submissions of this campaign (when no shard is named).
    #[arg(long)]
    pub campaign: Option<String>,
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    let project = Project::open(db)?;
    let shards = if a.shards.is_empty() {
        project.recorded_shards(a.campaign.as_deref())?
    } else {
        a.shards.clone()
    };
    if shards.is_empty() {
        eprintln!("no shards to merge");
        return Ok(());
    }
    let merged = project.merge(&shards)?;
    eprint!("{}", super::show::merged_lines(&merged));
    let done: u64 = merged.iter().map(|(_, c)| c.jobs_done).sum();
    let samples: u64 = merged.iter().map(|(_, c)| c.samples).sum();
    eprintln!(
        "merged {} shards: {done} jobs done, {samples} samples new here",
        shards.len()
    );
    project.close();
    Ok(())
}

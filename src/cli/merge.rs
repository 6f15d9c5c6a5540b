//! `sweep merge [SHARD...]`: folds shard databases (one per Slurm array task) into this one.

use crate::exec::merge::{merge_all, recorded_shards};
use crate::exec::open_store as open;
use anyhow::Result;
use std::path::{Path, PathBuf};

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
    super::runtime()?.block_on(async {
        let store = open(db, false).await?;
        let shards = if a.shards.is_empty() {
            recorded_shards(&store, a.campaign.as_deref()).await?
        } else {
            a.shards.clone()
        };
        if shards.is_empty() {
            eprintln!("no shards to merge");
            return Ok(());
        }
        let merged = merge_all(&store, &shards).await?;
        eprint!("{}", super::show::merged_lines(&merged));
        let done: u64 = merged.iter().map(|(_, c)| c.jobs_done).sum();
        let samples: u64 = merged.iter().map(|(_, c)| c.samples).sum();
        eprintln!(
            "merged {} shards: {done} jobs done, {samples} samples new here",
            shards.len()
        );
        store.close().await;
        Ok(())
    })
}

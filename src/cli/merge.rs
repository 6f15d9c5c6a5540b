//! `sweep merge [SHARD...]`: folds shard databases (one per Slurm array task) into this one.

use crate::store::open;
use anyhow::{Context, Result};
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

pub async fn merge_all(store: &crate::store::Store, shards: &[PathBuf]) -> Result<(u64, u64)> {
    let (mut done, mut samples) = (0u64, 0u64);
    for s in shards {
        let c = store
            .merge(s)
            .await
            .with_context(|| format!("cannot merge {}", s.display()))?;
        eprintln!(
            "{}: {} jobs done, {} failed, {} samples, {} checkpoints new here",
            s.display(),
            c.jobs_done,
            c.jobs_failed,
            c.samples,
            c.checkpoints
        );
        done += c.jobs_done;
        samples += c.samples;
    }
    Ok((done, samples))
}

/// The shard files of a campaign's submissions (or of all) that exist.
pub async fn recorded_shards(
    store: &crate::store::Store,
    campaign: Option<&str>,
) -> Result<Vec<PathBuf>> {
    let names = match campaign {
        Some(c) => vec![c.to_string()],
        None => store.campaigns().await?,
    };
    let mut out = vec![];
    for c in names {
        for s in store.shards(&c).await? {
            let p = PathBuf::from(s);
            if p.exists() {
                out.push(p);
            }
        }
    }
    Ok(out)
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
        let (done, samples) = merge_all(&store, &shards).await?;
        eprintln!(
            "merged {} shards: {done} jobs done, {samples} samples new here",
            shards.len()
        );
        Ok(())
    })
}

//! `sweep report`: the campaign's figures, CSVs and `index.html`.

use crate::report::{load, write};
use crate::store::{Store, open};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Example:\n  sweep report --campaign quick --out report/\n  (then open report/index.html)"
)]
pub struct Args {
    /// The campaign (default: the most recently created one).
    #[arg(long)]
    pub campaign: Option<String>,
    /// Output folder (created if missing).
    #[arg(long, default_value = "report")]
    pub out: PathBuf,
}

/// Writes the report of `campaign` from an open store and says where it is.
pub async fn report(store: &Store, campaign: &str, out: &Path) -> Result<()> {
    let t = Instant::now();
    let input = load(store, campaign).await?;
    let loaded = t.elapsed().as_secs_f64();
    let done = input.jobs.iter().filter(|j| j.state == "done").count();
    let out2 = out.to_path_buf();
    let w = tokio::task::spawn_blocking(move || write(&input, &out2))
        .await?
        .map_err(anyhow::Error::msg)
        .context("cannot write the report")?;
    let index = out.join("index.html");
    eprintln!(
        "report of campaign {campaign} ({done} jobs done): {} figures in {} (read {loaded:.2} s, total {:.2} s); open {}",
        w.figures,
        out.display(),
        t.elapsed().as_secs_f64(),
        index.display()
    );
    if !w.empty.is_empty() {
        eprintln!("figures without data yet: {}", w.empty.join(", "));
    }
    Ok(())
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    super::runtime()?.block_on(async {
        // Opened for writing only to migrate a database of an older schema (nothing else is written).
        let store = open(db, false).await?;
        let campaign = super::campaign_or_newest(&store, a.campaign, "reporting").await?;
        report(&store, &campaign, &a.out).await
    })
}

//! `sweep report`: the campaign's figures, CSVs and `index.html`.

use crate::store::{Store, open};
use anyhow::Result;
use std::path::{Path, PathBuf};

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
    let b = crate::report::build(store, campaign, out).await?;
    eprintln!(
        "report of campaign {campaign} ({} jobs done): {} figures in {} (read {:.2} s, total {:.2} s); open {}",
        b.done,
        b.written.figures,
        out.display(),
        b.read_seconds,
        b.total_seconds,
        b.index.display()
    );
    if !b.written.empty.is_empty() {
        eprintln!("figures without data yet: {}", b.written.empty.join(", "));
    }
    Ok(())
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    super::runtime()?.block_on(async {
        // Opened for writing only to migrate a database of an older schema (nothing else is written).
        let store = open(db, false).await?;
        let campaign = super::pick(&store, a.campaign.as_deref(), "reporting").await?;
        report(&store, &campaign, &a.out).await
    })
}

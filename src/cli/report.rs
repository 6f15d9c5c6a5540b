//! `sweep report`: the campaign's figures, CSVs and `index.html`.

use crate::exec::open_store as open;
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

pub fn run(a: Args, db: &Path) -> Result<()> {
    super::runtime()?.block_on(async {
        // Opened for writing only to migrate a database of an older schema (nothing else is written).
        let store = open(db, false).await?;
        let campaign = super::pick(&store, a.campaign.as_deref(), "reporting").await?;
        super::show::report(&store, &campaign, &a.out).await
    })
}

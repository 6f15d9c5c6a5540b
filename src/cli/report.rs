//! `sweep report`: the campaign's figures, CSVs and `index.html`.

use anyhow::Result;
use std::path::{Path, PathBuf};
use sweep::Project;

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
    // Opened for writing only to migrate a database of an older schema (nothing else is written).
    let project = Project::open(db)?;
    let campaign = super::pick(&project, a.campaign.as_deref(), "reporting")?;
    super::show::report(&project, &campaign, &a.out)
}

//! `sweep export`: a campaign's tidy tables as Parquet (or CSV) files, one per table.

use anyhow::{Result, bail};
use std::path::{Path, PathBuf};
use sweep::Project;
use sweep::project::{ExportFormat, ExportOptions, ExportTable};

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  sweep export --campaign quick --out export/\n  sweep export --campaign quick --out export/ --csv --tables jobs,points\n\nThen, in Python: pandas.read_parquet(\"export/jobs.parquet\")"
)]
pub struct Args {
    /// The campaign (default: the most recently created one).
    #[arg(long)]
    pub campaign: Option<String>,
    /// Output folder (created if missing); each table is TABLE.parquet (or TABLE.csv) in it.
    #[arg(long)]
    pub out: PathBuf,
    /// CSV (RFC 4180, with a header) instead of Parquet.
    #[arg(long)]
    pub csv: bool,
    /// The tables, comma-separated: jobs, points, samples, distributions (default: all).
    #[arg(long, value_delimiter = ',')]
    pub tables: Vec<String>,
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    let mut tables = vec![];
    for name in &a.tables {
        match ExportTable::parse(name) {
            Some(t) => tables.push(t),
            None => bail!(
                "--tables: no table {name:?} (the tables are jobs, points, samples, distributions)"
            ),
        }
    }
    let options = ExportOptions {
        format: if a.csv {
            ExportFormat::Csv
        } else {
            ExportFormat::Parquet
        },
        tables: if tables.is_empty() {
            ExportTable::ALL.to_vec()
        } else {
            tables
        },
    };
    let project = Project::open_read_only(db)?;
    project.require_current("exporting")?;
    let campaign = super::pick(&project, a.campaign.as_deref(), "exporting")?;
    let files = project.export(&campaign, &a.out, &options)?;
    for f in &files {
        println!(
            "{:<14} {:>10} rows {:>12} bytes  {}",
            f.table.name(),
            f.rows,
            f.bytes,
            f.path.display()
        );
    }
    Ok(())
}

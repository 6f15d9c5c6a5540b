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
    /// Write nothing: print what planning would add and leave alone, and the CPU time the new
    /// jobs would take by the store's cost model.
    #[arg(long)]
    pub dry_run: bool,
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    let c = load(&a.file)?;
    if a.dry_run {
        let d = super::runtime()?.block_on(async {
            let store = if db.exists() {
                Some(crate::store::open_read_only(db).await?)
            } else {
                None
            };
            anyhow::Ok(crate::exec::plan::dry_run(store.as_ref(), &c).await?)
        })?;
        print!("{}", render_dry_run(&c.name, &a.file, &d));
        return Ok(());
    }
    super::runtime()?.block_on(async {
        let store = crate::exec::open_store(db, true).await?;
        let counts = plan(&store, &a.file, &c).await?;
        eprintln!("{}", super::show::planned_line(&c.name, &a.file, &counts));
        store.close().await;
        anyhow::Ok(())
    })
}

/// The dry run's report: the totals, then the new jobs by (film, phi, n) with their cost.
pub fn render_dry_run(name: &str, file: &Path, d: &crate::exec::plan::DryRun) -> String {
    use crate::campaign::cost::Source;
    let mut out = format!(
        "campaign {name}: {} jobs in {} (dry run: nothing written): {} new, {} already planned (left alone)\n",
        d.new_jobs() + d.existing,
        file.display(),
        d.new_jobs(),
        d.existing,
    );
    if d.new.is_empty() {
        out += "nothing to add\n";
        return out;
    }
    out += &format!(
        "estimated CPU time of the new jobs: {} (by {})\n",
        super::status::hours(d.seconds()),
        d.model.describe()
    );
    out += "  film   phi       N         jobs  CPU (estimate)  cost from\n";
    for p in &d.new {
        out += &format!(
            "  {:<6} {:<9} {:<9} {:>5}  {:>14}  {}\n",
            p.film,
            crate::campaign::format_percent(p.phi),
            p.n,
            p.jobs,
            super::status::hours(p.seconds),
            match p.source {
                Source::Film(k) => format!("{k} done jobs of this film"),
                Source::OtherFilm(k) => format!("{k} done jobs of the other film"),
                Source::Default => "the default".to_string(),
            }
        );
    }
    out
}

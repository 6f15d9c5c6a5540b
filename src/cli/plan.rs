//! `sweep plan FILE`: expands a sweep file into jobs in the store.

use anyhow::Result;
use std::path::{Path, PathBuf};
use sweep::project::{DryRun, PlanOptions};
use sweep::{Project, load_sweep_file};

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Example:\n  sweep plan sweeps/quick.toml\n  sweep --db runs.sqlite plan sweeps/paper-small.toml"
)]
pub struct Args {
    /// The sweep file (TOML; see sweeps/README.md).
    pub file: PathBuf,
    /// Write nothing: print what planning would add, extend, refit and leave alone, and the CPU
    /// time the new jobs and the extensions would take by the store's cost model.
    #[arg(long)]
    pub dry_run: bool,
    /// Run again from t = 0 the finished jobs that the file runs further but that cannot be
    /// extended (their end states were dropped by `sweep gc --end-states`).
    #[arg(long)]
    pub rerun_from_start: bool,
    /// Run again from t = 0 the jobs that have already run past a frame time that the file
    /// newly asks for (otherwise that frame is not had, and planning says so).
    #[arg(long)]
    pub rerun_for_snapshots: bool,
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    let c = load_sweep_file(&a.file)?;
    if a.dry_run {
        let d = Project::dry_run_at(db, &c)?;
        print!("{}", render_dry_run(&c.name, &a.file, &d));
        return Ok(());
    }
    let project = Project::create(db)?;
    let opts = PlanOptions {
        rerun_from_start: a.rerun_from_start,
        rerun_for_snapshots: a.rerun_for_snapshots,
    };
    let counts = project.plan_with(&c, opts)?;
    eprintln!("{}", super::show::planned_line(&c.name, &a.file, &counts));
    project.close();
    Ok(())
}

/// The dry run's report: the totals, then the new and the extended jobs by (film, phi, n)
/// with their cost.
pub fn render_dry_run(name: &str, file: &Path, d: &DryRun) -> String {
    use sweep::campaign::cost::Source;
    let total = d.new_jobs()
        + d.extended_jobs()
        + d.refit
        + d.retarget
        + d.not_extendable
        + d.running
        + d.existing;
    let mut out = format!(
        "campaign {name}: {total} jobs in {} (dry run: nothing written): {} new, {} to extend, \
         {} to refit, {} already planned (left alone)\n",
        file.display(),
        d.new_jobs(),
        d.extended_jobs(),
        d.refit,
        d.existing,
    );
    if d.retarget > 0 {
        out += &format!(
            "{} unfinished jobs would run to this file's end\n",
            d.retarget
        );
    }
    if d.not_extendable > 0 {
        out += &format!(
            "{} finished jobs cannot be extended (their end states were dropped): --rerun-from-start runs them again\n",
            d.not_extendable
        );
    }
    if d.running > 0 {
        out += &format!("{} jobs are running to an earlier end\n", d.running);
    }
    if d.frames_missed > 0 {
        out += &format!(
            "{} frames are asked for before where jobs have run to: --rerun-for-snapshots runs those jobs again\n",
            d.frames_missed
        );
    }
    if d.new.is_empty() && d.extend.is_empty() {
        out += "nothing to simulate\n";
        return out;
    }
    out += &format!(
        "estimated CPU time: {} (by {})\n",
        super::status::hours(d.seconds()),
        d.model.describe()
    );
    out += "  what     film   phi       N         jobs  CPU (estimate)  cost from\n";
    for (what, points) in [("new", &d.new), ("extend", &d.extend)] {
        for p in points {
            out += &format!(
                "  {:<8} {:<6} {:<9} {:<9} {:>5}  {:>14}  {}\n",
                what,
                p.film,
                sweep::campaign::format_percent(p.phi),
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
    }
    out
}

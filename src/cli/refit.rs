//! `sweep refit`: the fits of a campaign's finished jobs computed again from their stored
//! samples (see `sweep::Project::refit`), printing every value that changes.

use anyhow::Result;
use std::path::Path;
use sweep::Project;
use sweep::project::FitRow;
use sweep::project::RefitMode as Mode;

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  sweep refit --campaign quick --dry-run\n  sweep refit --campaign validation --partial   (a running job's fits so far)"
)]
pub struct Args {
    /// The campaign (default: the most recently created one).
    #[arg(long)]
    pub campaign: Option<String>,
    /// Show what would change, write nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Also fit the samples stored so far of jobs that are not done, and print every fit of
    /// every job (nothing is written: a partial run's fits are not its results).
    #[arg(long)]
    pub partial: bool,
}

fn fit_line(r: &FitRow) -> String {
    match (r.value, r.stderr, &r.reason) {
        (Some(v), Some(e), _) => format!(
            "{v:.6} +- {e:.6} ({} points, rms {:.3e})",
            r.points.unwrap_or(0),
            r.rms.unwrap_or(f64::NAN)
        ),
        (Some(v), None, _) => format!("{v:.6}"),
        (None, _, Some(why)) => format!("none: {why}"),
        (None, _, None) => "none".into(),
    }
}

fn shown(v: Option<f64>) -> String {
    v.map_or("null".into(), |x| format!("{x:.6}"))
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    let mode = match (a.partial, a.dry_run) {
        (true, _) => Mode::Partial,
        (false, true) => Mode::DryRun,
        (false, false) => Mode::Write,
    };
    // A dry run (and --partial, which is one) writes nothing, so it never migrates the file.
    let project = match mode {
        Mode::Write | Mode::Fill => Project::open(db)?,
        Mode::DryRun | Mode::Partial => {
            let p = Project::open_read_only(db)?;
            p.require_current(if mode == Mode::Partial {
                "refit --partial"
            } else {
                "refit --dry-run"
            })?;
            p
        }
    };
    let campaign = super::pick(&project, a.campaign.as_deref(), "refitting")?;
    let r = project.refit(&campaign, mode)?;
    if mode == Mode::Partial {
        for p in &r.partial {
            let c = &p.job;
            println!(
                "{} {} phi {} n {} d_c {} seed {}: {} samples, to {:.3} t0 of {}",
                c.job_id, c.film, c.phi, c.n, c.d_c, c.seed, p.samples, p.reached_t0, p.t_end_t0
            );
            for f in &p.fits {
                println!("  {:>24}: {}", f.name, fit_line(f));
            }
        }
        eprintln!("campaign {campaign}: fits of the samples stored so far (nothing written)");
        return Ok(());
    }
    for c in &r.changes {
        println!(
            "{} {} seed {} {:>24}: {} -> {}",
            c.job_id,
            c.film,
            c.seed,
            c.name,
            shown(c.before),
            shown(c.after)
        );
    }
    eprintln!(
        "campaign {campaign}: {} finished jobs refitted, {} fitted values changed{}",
        r.jobs,
        r.changes.len(),
        if mode == Mode::DryRun {
            " (dry run: nothing written)"
        } else {
            ""
        }
    );
    Ok(())
}

//! `sweep doctor [--repair]`: SQLite's integrity check, every stored checksum and the store's
//! invariants, each problem named with the rows it concerns; exits 1 while a problem is left.

use anyhow::{Result, bail};
use std::path::Path;
use std::time::Duration;
use sweep::Project;
use sweep::project::Problem;

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  sweep doctor                 (examine; exit 1 on any problem)\n  sweep doctor --repair        (requeue damaged jobs, release dead claims; no good result is deleted)"
)]
pub struct Args {
    /// Mend what can be mended: a damaged row is recorded in table `damage` and deleted (its job
    /// runs again and writes it anew), an incomplete done job is queued again, a checkpoint of a
    /// done job is deleted, a dead claim is released.
    #[arg(long)]
    pub repair: bool,
    /// A running job's claim is dead when its heartbeat is older than this (seconds), or when
    /// its process is gone from this host.
    #[arg(long, default_value_t = 120)]
    pub stale_after: u64,
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    let project = if a.repair {
        Project::open(db)?
    } else {
        let p = Project::open_read_only(db)?;
        p.require_current("`sweep doctor` without --repair")?;
        p
    };
    let d = project.doctor(Duration::from_secs(a.stale_after), a.repair)?;
    project.close();
    let e = d.examined;
    eprintln!(
        "{}: {} jobs, {} running claims, {} checksummed rows checked ({} written before checksums, unchecked)",
        db.display(),
        e.jobs,
        d.claims,
        e.checked,
        e.unchecked
    );
    for p in &d.problems {
        let state = if d.mended.contains(p) {
            "repaired"
        } else if a.repair || !p.repairable() {
            "left"
        } else {
            "repairable"
        };
        println!("{state}: {p}");
    }
    let left = d.left();
    if d.problems.is_empty() {
        eprintln!("no problems found");
    } else if !left.is_empty() {
        let hint = if !a.repair {
            " (`sweep doctor --repair` mends the repairable ones)"
        } else if left.iter().any(|p| matches!(p, Problem::Damaged(_))) {
            " (a damaged frame or distribution of a running or failed job is left until the job is done or pending again)"
        } else {
            ""
        };
        bail!(
            "{} problems found, {} left{hint}",
            d.problems.len(),
            left.len()
        );
    } else {
        eprintln!(
            "{} problems found, all repaired; `sweep run` runs the requeued jobs",
            d.problems.len()
        );
    }
    Ok(())
}

//! `sweep snapshot JOB_ID`: a stored frame of the gas as extended XYZ (OVITO, ASE, ParaView).

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use sweep::Project;

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  sweep snapshot 3f2a --out gas.xyz            (the last frame; a unique prefix of the id will do)\n  sweep snapshot 3f2a --t0 4 --wrap --out gas_4t0.xyz\n  sweep snapshot 3f2a --list"
)]
pub struct Args {
    /// The job (its id, or a unique prefix of it).
    pub job: String,
    /// The frame nearest to this time in t0 (default: the last, at the end of the job).
    #[arg(long)]
    pub t0: Option<f64>,
    /// Write here (extended XYZ); `-` for stdout.
    #[arg(long, required_unless_present = "list")]
    pub out: Option<PathBuf>,
    /// Positions wrapped into the box; by default each cluster is unwrapped through its bonds.
    #[arg(long)]
    pub wrap: bool,
    /// List the job's frames instead.
    #[arg(long)]
    pub list: bool,
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    let project = Project::open_read_only(db)?;
    project.require_current("snapshot")?;
    let job = project.find_job(&a.job)?;
    if a.list {
        let (frames, t0) = project.frames(&job)?;
        if frames.is_empty() {
            bail!(
                "job {job} has no stored frames (frames are stored when a job finishes, and at `snapshots_t0`)"
            );
        }
        println!("idx\tt\tt_over_t0\tparticles");
        for f in &frames {
            println!("{}\t{}\t{:.4}\t{}", f.idx, f.t, f.t / t0, f.particles);
        }
        return Ok(());
    }
    let at = project.frame(&job, a.t0)?;
    let frame = &at.frame;
    let t_t0 = at.t / at.t0;
    let xyz = frame.to_xyz(
        a.wrap,
        &format!("job_id={job} t_over_t0={t_t0:.6} wrapped={}", a.wrap),
    );
    match a.out.as_deref() {
        Some(p) if p == Path::new("-") => print!("{xyz}"),
        Some(p) => {
            std::fs::write(p, xyz).with_context(|| format!("cannot write {}", p.display()))?;
            eprintln!(
                "job {job}: frame at t = {t_t0:.4} t0 ({} particles, largest cluster {}) written to {}",
                frame.len(),
                frame
                    .largest()
                    .map_or(0, |c| frame.cluster.iter().filter(|&&x| x == c).count()),
                p.display()
            );
        }
        None => unreachable!("clap requires --out without --list"),
    }
    Ok(())
}

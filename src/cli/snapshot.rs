//! `sweep snapshot JOB_ID`: a stored frame of the gas as extended XYZ (OVITO, ASE, ParaView).

use crate::analysis::frame::Frame;
use crate::store::open_read_only;
use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};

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
    super::runtime()?.block_on(async {
        let store = open_read_only(db).await?;
        let ids = store.jobs_with_prefix(&a.job).await?;
        let job = match ids.as_slice() {
            [] => bail!("no job id starts with {:?} (see `sweep query \"select job_id, film, phi, n, seed from jobs\"`)", a.job),
            [one] => one.clone(),
            many => bail!("{:?} is the start of several job ids ({}...): give more of it", a.job, many.join(", ")),
        };
        let frames = store.frames_of(&job).await?;
        let t0 = store.job_t0_theory(&job).await?.context("the job has no t0_theory")?;
        if frames.is_empty() {
            bail!("job {job} has no stored frames (frames are stored when a job finishes, and at `snapshots_t0`)");
        }
        if a.list {
            println!("idx\tt\tt_over_t0\tparticles");
            for (_, idx, t, n) in &frames {
                println!("{idx}\t{t}\t{:.4}\t{n}", t / t0);
            }
            return Ok(());
        }
        let pick = match a.t0 {
            None => frames.last().unwrap(),
            Some(x) => frames
                .iter()
                .min_by(|p, q| (p.2 / t0 - x).abs().total_cmp(&(q.2 / t0 - x).abs()))
                .unwrap(),
        };
        let bytes = store.frame(&job, pick.1).await?.context("the frame vanished")?;
        let frame = Frame::decode(&bytes)?;
        let xyz = frame.to_xyz(a.wrap, &format!("job_id={job} t_over_t0={:.6} wrapped={}", pick.2 / t0, a.wrap));
        match a.out.as_deref() {
            Some(p) if p == Path::new("-") => print!("{xyz}"),
            Some(p) => {
                std::fs::write(p, xyz).with_context(|| format!("cannot write {}", p.display()))?;
                eprintln!(
                    "job {job}: frame at t = {:.4} t0 ({} particles, largest cluster {}) written to {}",
                    pick.2 / t0,
                    frame.len(),
                    frame.largest().map_or(0, |c| frame.cluster.iter().filter(|&&x| x == c).count()),
                    p.display()
                );
            }
            None => unreachable!("clap requires --out without --list"),
        }
        anyhow::Ok(())
    })
}

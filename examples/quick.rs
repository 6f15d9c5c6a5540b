//! The README's main job from Rust: `sweeps/quick.toml` planned, run on every core, reported,
//! and its exponents read back, through `sweep::Project` alone.
//!
//!     cargo run --release --example quick -- [DB [REPORT_DIR]]
//!
//! (defaults: `quick-example.sqlite` and `quick-example-report/` in the current folder).

use sweep::project::Progress;
use sweep::{Project, RunOptions, StopToken};

fn main() -> Result<(), sweep::Error> {
    let mut args = std::env::args().skip(1);
    let db = args.next().unwrap_or_else(|| "quick-example.sqlite".into());
    let out = args.next().unwrap_or_else(|| "quick-example-report".into());
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/quick.toml");

    let campaign = sweep::load_sweep_file(file)?;
    let project = Project::create(&db)?;
    let planned = project.plan(&campaign)?;
    println!(
        "campaign {}: {} jobs, {} new",
        campaign.name, planned.counts.total, planned.counts.new
    );

    let opts = RunOptions::new(Some(campaign.name.clone()));
    let summary = project.run(&opts, &StopToken::new(), |p| {
        if let Progress::JobEnded { job_id, ended } = p {
            println!("  job {job_id}: {ended:?}");
        }
    })?;
    println!("{} jobs done, {} failed", summary.done, summary.failed);

    let built = project.report(&campaign.name, &out)?;
    println!(
        "report: {} figures, open {}",
        built.written.figures,
        built.index.display()
    );

    // The fitted exponents as typed rows: t0 against the closed form, per job.
    for e in project.exponents(&campaign.name)? {
        let ratio = e.t0.map(|t0| t0 / e.t0_theory);
        println!(
            "{:<5} phi {:<6} seed {}: t0 / t0_theory {:?}, D_f {:?}",
            e.film, e.phi, e.seed, ratio, e.d_f
        );
    }
    project.close();
    Ok(())
}

//! `sweep check`: one simulation observed at every sample and all its fits, against the paper's
//! values (long at the paper's sizes: its results are in VALIDATION.md, not in the test suite).
//! Exits with status 1 when a check it was asked for fails.

use anyhow::{Context, Result};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;
use sweep::campaign::check::{Check, check_on};
use sweep::{Boundary, Film, Params};

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Example:\n  sweep check --film thick --phi 1.95% --n 32768 --t-end-t0 20 --samples samples.csv"
)]
pub struct Args {
    #[arg(long, default_value = "thick")]
    film: Film,
    #[arg(long, default_value = "0.0195", value_parser = sweep::campaign::parse_fraction)]
    phi: f64,
    #[arg(long, default_value_t = 32768)]
    n: u32,
    #[arg(long = "d-c", default_value_t = 1.07)]
    d_c: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(long, default_value = "walls")]
    boundary: Boundary,
    /// End time in multiples of t0_theory.
    #[arg(long, default_value_t = 20.0)]
    t_end_t0: f64,
    /// Write one CSV row per sample here.
    #[arg(long)]
    samples: Option<PathBuf>,
    /// The checks that decide the exit status (all are printed): t0, d_f, xi, t_c, late.
    #[arg(long, value_delimiter = ',', default_value = "t0,d_f,xi,t_c,late", value_parser = clap::value_parser!(Check))]
    checks: Vec<Check>,
    /// Threads of the simulation, 1 to 256: the same run to the last bit, in another wall time.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=256))]
    threads: u16,
}

pub fn run(a: Args) -> Result<()> {
    let p = Params {
        film: a.film,
        phi: a.phi,
        n: a.n,
        d_c: a.d_c,
        seed: a.seed,
        boundary: a.boundary,
        ..Params::default()
    };
    // Refused before the samples file is created: bad parameters write nothing.
    p.validate().context("cannot set up the simulation")?;
    let wall = Instant::now();
    let mut csv = match &a.samples {
        Some(path) => {
            let f = std::fs::File::create(path)
                .with_context(|| format!("cannot create {}", path.display()))?;
            let mut w = std::io::BufWriter::new(f);
            writeln!(
                w,
                "t,temperature,t_trans,t_rot,t_int,n_clusters,mean_mass,largest_fraction,coordination,spanning"
            )?;
            Some(w)
        }
        None => None,
    };
    let t0 = p.t0_theory();
    let run = check_on(&p, a.t_end_t0, a.threads as usize, |o| {
        if let Some(w) = csv.as_mut() {
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{}",
                o.t,
                o.temperature,
                o.partition.t_trans,
                o.partition.t_rot,
                o.partition.t_int,
                o.clusters.n_clusters,
                o.clusters.mean_mass,
                o.clusters.largest_fraction,
                o.clusters.coordination,
                o.clusters.spanning as u8
            )
            .and_then(|()| w.flush())?;
        }
        tracing::info!(
            t_over_t0 = o.t / t0,
            temperature = o.temperature,
            clusters = o.clusters.n_clusters,
            "sample"
        );
        Ok::<(), std::io::Error>(())
    })?;
    let report = serde_json::json!({
        "params": run.params,
        "wall_seconds": wall.elapsed().as_secs_f64(),
        "events": run.events,
        "samples": run.samples,
        "temperature_final": run.temperature_final,
        "exponents": run.exponents,
        "late_t_vs_inverse_log_t_correlation": run.late_correlation,
        "final_box_counts": run.final_box_counts,
    });
    println!("{report}");
    let mut failed = vec![];
    for v in run.verdicts() {
        let counted = a.checks.contains(&v.check);
        let verdict = match (v.passed, counted) {
            (true, _) => "PASS",
            (false, true) => "FAIL",
            (false, false) => "fail (not counted)",
        };
        eprintln!("{verdict} {}: {}", v.check.claim(), v.got);
        if !v.passed && counted {
            failed.push(v.check.claim());
        }
    }
    if !failed.is_empty() {
        anyhow::bail!(
            "{} of {} checks failed: {}",
            failed.len(),
            a.checks.len(),
            failed.join("; ")
        );
    }
    Ok(())
}

//! `sweep check`: one simulation observed at every sample and all its fits, against the paper's
//! values (long at the paper's sizes: its results are in VALIDATION.md, not in the test suite).
//! Exits with status 1 when a check it was asked for fails.

use crate::analysis::observe::{
    Exponents, Fitted, Windows, exponents, largest_cluster_box_counts, observe,
};
use crate::analysis::schedule::Schedule;
use crate::sim::{Boundary, Film, Params, Sim};
use anyhow::{Context, Result};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Example:\n  sweep check --film thick --phi 1.95% --n 32768 --t-end-t0 20 --samples samples.csv"
)]
pub struct Args {
    #[arg(long, default_value = "thick")]
    film: Film,
    #[arg(long, default_value = "0.0195", value_parser = crate::campaign::parse_fraction)]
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
    #[arg(long, value_delimiter = ',', default_value = "t0,d_f,xi,t_c,late")]
    checks: Vec<Check>,
}

/// The paper's claims that `sweep check` tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Check {
    /// t0 / t0_theory within 5 %.
    T0,
    /// D_f by gyration in [1.8, 2.2].
    #[value(name = "d_f")]
    DF,
    /// xi in [1.6, 2.4].
    Xi,
    /// A percolating cluster found.
    #[value(name = "t_c")]
    TC,
    /// Late T linear in 1 / ln t.
    Late,
}

fn value(f: &Fitted) -> Option<f64> {
    match f {
        Fitted::Value(v) => Some(v.value),
        Fitted::Missing { .. } => None,
    }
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
    let t0 = p.t0_theory();
    let mut sim = Sim::new(&p).context("cannot set up the simulation")?;
    let wall = Instant::now();
    let mut obs = vec![];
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
    for ts in Schedule::default().times(t0, a.t_end_t0 * t0) {
        sim.advance_to(ts);
        let o = observe(&sim.snapshot());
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
            )?;
            w.flush()?;
        }
        tracing::info!(
            t_over_t0 = ts / t0,
            temperature = o.temperature,
            clusters = o.clusters.n_clusters,
            "sample"
        );
        obs.push(o);
    }
    let boxes = largest_cluster_box_counts(&sim.snapshot());
    let e: Exponents = exponents(&obs, &boxes, t0, p.temperature0, &Windows::default());
    // T ~ 1 / ln t at late times: the correlation of T with 1 / ln t over the gamma window.
    let late: Vec<(f64, f64)> = obs
        .iter()
        .filter(|o| o.temperature < 0.5)
        .map(|o| (1.0 / o.t.ln(), o.temperature))
        .collect();
    let corr = correlation(&late);
    let report = serde_json::json!({
        "params": p,
        "wall_seconds": wall.elapsed().as_secs_f64(),
        "events": sim.counts().total(),
        "samples": obs.len(),
        "temperature_final": sim.temperature(),
        "exponents": e,
        "late_t_vs_inverse_log_t_correlation": corr,
        "final_box_counts": boxes,
    });
    println!("{report}");
    let ratio = value(&e.t0).map(|v| v / t0);
    let checks = [
        (
            Check::T0,
            "t0 / t0_theory within 5 %",
            ratio.is_some_and(|r| (r - 1.0).abs() < 0.05),
            format!("{ratio:?}"),
        ),
        (
            Check::DF,
            "D_f (gyration) in [1.8, 2.2]",
            value(&e.d_f).is_some_and(|d| (1.8..=2.2).contains(&d)),
            format!("{:?}", value(&e.d_f)),
        ),
        (
            Check::Xi,
            "xi in [1.6, 2.4]",
            value(&e.xi).is_some_and(|x| (1.6..=2.4).contains(&x)),
            format!("{:?}", value(&e.xi)),
        ),
        (
            Check::TC,
            "percolating cluster found",
            e.t_c.is_some(),
            format!("t_c = {:?}", e.t_c.map(|t| t / t0)),
        ),
        (
            Check::Late,
            "late T linear in 1 / ln t (corr > 0.95)",
            corr.is_some_and(|c| c > 0.95),
            format!("{corr:?}"),
        ),
    ];
    let mut failed = vec![];
    for (check, what, ok, got) in checks {
        let counted = a.checks.contains(&check);
        let verdict = match (ok, counted) {
            (true, _) => "PASS",
            (false, true) => "FAIL",
            (false, false) => "fail (not counted)",
        };
        eprintln!("{verdict} {what}: {got}");
        if !ok && counted {
            failed.push(what);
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

fn correlation(p: &[(f64, f64)]) -> Option<f64> {
    if p.len() < 3 {
        return None;
    }
    let n = p.len() as f64;
    let (mx, my) = (
        p.iter().map(|q| q.0).sum::<f64>() / n,
        p.iter().map(|q| q.1).sum::<f64>() / n,
    );
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    let syy: f64 = p.iter().map(|q| (q.1 - my).powi(2)).sum();
    Some(sxy / (sxx * syy).sqrt())
}

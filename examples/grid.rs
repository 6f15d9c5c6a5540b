//! A campaign built in code, without a sweep file: both films at phi = 1.95 %, N = 200, three
//! seeds each, to 1 t0. Planned, run, and its fitted t0 read back as typed rows and averaged
//! over seeds.
//!
//!     cargo run --release --example grid -- [DB]
//!
//! (default: `grid-example.sqlite` in the current folder).

use sweep::{Campaign, Film, Params, Project, RunConfig, RunOptions, StopToken};

fn main() -> Result<(), sweep::Error> {
    let db = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "grid-example.sqlite".into());
    let points = [Film::Thin, Film::Thick].into_iter().flat_map(|film| {
        (1..=3).map(move |seed| Params {
            film,
            phi: 0.0195,
            n: 200,
            seed,
            ..Params::default()
        })
    });
    let campaign = Campaign::from_jobs(
        "grid",
        "examples/grid.rs",
        RunConfig::ending_at(1.0),
        points,
    )?;

    let project = Project::create(&db)?;
    project.plan(&campaign)?;
    let opts = RunOptions::new(Some(campaign.name.clone()));
    let summary = project.run(&opts, &StopToken::new(), |_| {})?;
    println!("{} jobs done, {} failed", summary.done, summary.failed);

    let rows = project.exponents(&campaign.name)?;
    for film in ["thin", "thick"] {
        let ratios: Vec<f64> = rows
            .iter()
            .filter(|e| e.film == film)
            .filter_map(|e| Some(e.t0? / e.t0_theory))
            .collect();
        let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
        println!(
            "{film}: t0 / t0_theory = {mean:.4} over {} seeds ({:?})",
            ratios.len(),
            ratios
        );
    }
    project.close();
    Ok(())
}

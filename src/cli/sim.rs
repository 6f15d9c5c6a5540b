//! `sweep sim`: one simulation, no store.

use anyhow::{Context, Result};
use std::io::Write;
use std::path::PathBuf;
use sweep::project::{ExecError, Queue, SimOptions, Tuning, simulate};
use sweep::sim::Sim;
use sweep::{Boundary, Film, Params};

#[derive(clap::Args, Debug)]
#[command(
    group(clap::ArgGroup::new("end").required(true).args(["t_end", "t_end_t0", "max_events"])),
    after_help = "Examples:\n  sweep sim --film thick --phi 1.95% --n 4096 --t-end-t0 3 --series cooling.csv\n  \
                  sweep sim --n 32768 --max-events 10000000 --json"
)]
pub struct Args {
    /// Film model: thin (bond forms at contact) or thick (bond forms at d_c).
    #[arg(long, default_value = "thin")]
    film: Film,
    /// Volume fraction, as a fraction (0.0195) or a percentage (1.95%).
    #[arg(long, default_value = "0.0195", value_parser = sweep::campaign::parse_fraction)]
    phi: f64,
    /// Number of particles.
    #[arg(long, default_value_t = 4096)]
    n: u32,
    /// Bond-breaking distance as a ratio to the diameter d.
    #[arg(long = "d-c", default_value_t = 1.07)]
    d_c: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Initial granular temperature T0 (in units of dE).
    #[arg(long, default_value_t = 45.0)]
    temperature0: f64,
    /// walls: periodic in x and y, hard walls in z; periodic: periodic in all three.
    #[arg(long, default_value = "walls")]
    boundary: Boundary,
    /// Coefficient of normal restitution of hard-core collisions.
    #[arg(long, default_value_t = 1.0)]
    restitution: f64,
    /// End time, in time units.
    #[arg(long)]
    t_end: Option<f64>,
    /// End time, in multiples of MODEL.md's closed-form t0.
    #[arg(long)]
    t_end_t0: Option<f64>,
    /// Stop after this many events (pair events, wall hits, cell crossings and list exits).
    #[arg(long)]
    max_events: Option<u64>,
    /// Run untimed to this many t0 first; the end and the rates count from there.
    #[arg(long, default_value_t = 0.0)]
    warmup_t0: f64,
    /// Threads to run the simulation on; the trajectory is the same to the last bit for every
    /// value, only the wall time changes.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Print one JSON object on stdout.
    #[arg(long)]
    json: bool,
    /// Write a CSV time series here (log-spaced samples plus a dense band around t0).
    #[arg(long)]
    series: Option<PathBuf>,
    /// Check every invariant (no overlap, bonds within d_c, ...) at every sample; slow.
    #[arg(long)]
    validate: bool,
    /// Cell side in mean interparticle distances (never below d_c); changes speed, not physics.
    #[arg(long, hide = true)]
    cell_factor: Option<f64>,
    /// Events per particle between re-sorts of the records by cell (0: never); changes speed,
    /// not physics.
    #[arg(long, hide = true)]
    resort_every: Option<f64>,
    /// Skin of the clustered state's neighbour lists (length units, d = 4); changes speed, not
    /// physics.
    #[arg(long, hide = true)]
    list_skin: Option<f64>,
    /// Keep the events in the 4-ary heap (heap) or the calendar queue (calendar) whatever N;
    /// changes speed, not a bit of the trajectory.
    #[arg(long, hide = true)]
    queue: Option<Queue>,
}

const SERIES_HEADER: &str = "t,temperature,t_over_t0,e_kin,bonds,core_collisions,bond_formations,ruptures,dc_reflections,wall_hits,cell_crossings,list_exits";

/// One line of the series file.
fn series_row(sim: &Sim, t0: f64) -> String {
    let c = sim.counts();
    format!(
        "{},{},{},{},{},{},{},{},{},{},{},{}",
        sim.now(),
        sim.temperature(),
        sim.now() / t0,
        sim.kinetic_energy(),
        sim.bond_count(),
        c.core_collisions,
        c.bond_formations,
        c.ruptures,
        c.dc_reflections,
        c.wall_hits,
        c.cell_crossings,
        c.list_exits
    )
}

pub fn run(a: Args) -> Result<()> {
    let params = Params {
        film: a.film,
        phi: a.phi,
        n: a.n,
        d_c: a.d_c,
        seed: a.seed,
        temperature0: a.temperature0,
        boundary: a.boundary,
        restitution: a.restitution,
    };
    let t0 = params.t0_theory();
    let opts = SimOptions {
        t_end: a.t_end,
        t_end_t0: a.t_end_t0,
        max_events: a.max_events,
        warmup_t0: a.warmup_t0,
        sampled: a.series.is_some(),
        validate: a.validate,
        threads: a.threads,
        tuning: Tuning {
            cell_factor: a.cell_factor,
            resort_every: a.resort_every,
            list_skin: a.list_skin,
            queue: a.queue,
        },
        ..SimOptions::new(params.clone())
    };
    // Refused before the series file is created: bad options write nothing.
    opts.check()?;
    let mut series = match &a.series {
        Some(path) => {
            let f = std::fs::File::create(path)
                .with_context(|| format!("cannot create the series file {}", path.display()))?;
            let mut w = std::io::BufWriter::new(f);
            writeln!(w, "{SERIES_HEADER}")?;
            Some((w, path.clone()))
        }
        None => None,
    };
    let write_error = |path: &PathBuf, source| ExecError::Write {
        what: "the series file",
        path: path.clone(),
        source,
    };
    let run = simulate(&opts, &mut |sim| {
        if let Some((w, path)) = series.as_mut() {
            writeln!(w, "{}", series_row(sim, t0)).map_err(|e| write_error(path, e))?;
        }
        Ok(())
    })?;
    if let Some((mut w, path)) = series {
        w.flush().map_err(|e| write_error(&path, e))?;
    }

    let stdout = std::io::stdout();
    let mut o = stdout.lock();
    if a.json {
        // Through a JSON value, whose keys are sorted.
        writeln!(o, "{}", serde_json::to_value(&run)?)?;
    } else {
        writeln!(
            o,
            "{} film, phi = {}, n = {}, d_c = {} d, seed {}: t = {:.4} ({:.3} t0, t0 = {:.3})",
            params.film,
            params.phi,
            params.n,
            params.d_c,
            params.seed,
            run.t_end,
            run.t_end / t0,
            t0
        )?;
        writeln!(
            o,
            "T = {:.6} (T0 = {}), {} ruptures, {} bonds",
            run.temperature_final, params.temperature0, run.ruptures, run.bonds
        )?;
        writeln!(
            o,
            "{} events ({} pair events) in {:.3} s: {:.3e} pair events per CPU-second, {:.0} bytes per particle",
            run.events,
            run.pair_events,
            run.wall_seconds,
            run.pair_events_per_cpu_second,
            run.bytes_per_particle
        )?;
        if let Some(path) = &a.series {
            writeln!(o, "series written to {}", path.display())?;
        }
    }
    Ok(())
}

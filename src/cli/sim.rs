//! `sweep sim`: one simulation, no store.

use crate::analysis::schedule::Schedule;
use crate::sim::{Boundary, Film, Params, Sim};
use anyhow::{Context, Result, bail};
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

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
    #[arg(long, default_value = "0.0195", value_parser = crate::campaign::parse_fraction)]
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
    queue: Option<String>,
}

const SERIES_HEADER: &str = "t,temperature,t_over_t0,e_kin,bonds,core_collisions,bond_formations,ruptures,dc_reflections,wall_hits,cell_crossings,list_exits";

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
    for (name, v) in [("--t-end", a.t_end), ("--t-end-t0", a.t_end_t0)] {
        if let Some(v) = v
            && !(v.is_finite() && v > 0.0)
        {
            bail!("invalid {name} {v}: the end time must be positive");
        }
    }
    if !(a.warmup_t0.is_finite() && a.warmup_t0 >= 0.0) {
        bail!(
            "invalid --warmup-t0 {}: must be zero or positive",
            a.warmup_t0
        );
    }
    let setup = Instant::now();
    let mut sim = match a.cell_factor {
        Some(f) => Sim::with_cell_factor(&params, f),
        None => Sim::new(&params),
    }
    .context("cannot set up the simulation")?;
    if let Some(r) = a.resort_every {
        if !(r.is_finite() && r >= 0.0) {
            bail!("invalid --resort-every {r}: must be zero or positive");
        }
        sim.set_resort_interval(r);
    }
    match a.queue.as_deref() {
        None => {}
        Some("heap") => sim.use_queue(false),
        Some("calendar") => sim.use_queue(true),
        Some(other) => bail!("invalid --queue {other}: heap or calendar"),
    }
    if let Some(s) = a.list_skin {
        if !(s.is_finite() && s > 0.0) {
            bail!("invalid --list-skin {s}: must be positive");
        }
        sim.set_list_skin(s);
    }
    tracing::info!(
        seconds = setup.elapsed().as_secs_f64(),
        n = params.n,
        "initial state placed"
    );
    let e_kin_initial = sim.kinetic_energy();

    let warm = Instant::now();
    if a.warmup_t0 > 0.0 {
        sim.advance_to(a.warmup_t0 * t0);
    }
    let warmup_seconds = warm.elapsed().as_secs_f64();
    let start_t = sim.now();
    let start_counts = sim.counts();
    let e_kin_start = sim.kinetic_energy();

    let t_end = a
        .t_end
        .map(|t| start_t + t)
        .or(a.t_end_t0.map(|x| start_t + x * t0));
    let mut budget = a.max_events.unwrap_or(u64::MAX);
    // With only an event budget, sample over a long horizon until the budget runs out.
    let horizon = t_end.unwrap_or(start_t + 1e4 * t0);
    let samples: Vec<f64> = if a.series.is_some() || a.validate {
        Schedule::default()
            .times(t0, horizon)
            .into_iter()
            .filter(|&t| t > start_t)
            .collect()
    } else {
        vec![horizon]
    };
    let mut series = match &a.series {
        Some(path) => {
            let f = std::fs::File::create(path)
                .with_context(|| format!("cannot create the series file {}", path.display()))?;
            let mut w = std::io::BufWriter::new(f);
            writeln!(w, "{SERIES_HEADER}")?;
            Some((w, path))
        }
        None => None,
    };

    let cpu0 = crate::exec::clock::cpu_seconds();
    let wall = Instant::now();
    for &ts in &samples {
        budget -= sim.advance(ts, budget);
        if a.validate {
            sim.validate()
                .map_err(|e| anyhow::anyhow!("invariant broken at t = {}: {e}", sim.now()))?;
        }
        if let Some((w, path)) = series.as_mut() {
            let c = sim.counts();
            writeln!(
                w,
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
            .with_context(|| format!("cannot write the series file {}", path.display()))?;
        }
        if budget == 0 || sim.next_event_time().is_none() {
            break;
        }
    }
    let wall_seconds = wall.elapsed().as_secs_f64();
    let cpu_seconds = crate::exec::clock::cpu_seconds() - cpu0;
    if let Some((mut w, path)) = series {
        w.flush()
            .with_context(|| format!("cannot write the series file {}", path.display()))?;
    }

    let c = sim.counts();
    let events = c.total() - start_counts.total();
    let pair_events = c.pair_events() - start_counts.pair_events();
    let sim_time = sim.now() - start_t;
    let (cells, side) = sim.grid_shape();
    let out = json!({
        "params": params,
        "events": events,
        "pair_events": pair_events,
        "events_by_kind": c,
        "wall_seconds": wall_seconds,
        "cpu_seconds": cpu_seconds,
        "warmup_seconds": warmup_seconds,
        "events_per_second": events as f64 / wall_seconds,
        "pair_events_per_cpu_second": pair_events as f64 / cpu_seconds,
        "sim_time_per_cpu_second": sim_time / cpu_seconds,
        "ruptures": c.ruptures,
        "e_kin_initial": e_kin_initial,
        "e_kin_start": e_kin_start,
        "e_kin_final": sim.kinetic_energy(),
        "restitution_loss": sim.restitution_loss(),
        "t_start": start_t,
        "t_end": sim.now(),
        "t0_theory": t0,
        "temperature_final": sim.temperature(),
        "bonds": sim.bond_count(),
        "bytes_per_particle": sim.memory_bytes() as f64 / params.n as f64,
        "memory_bytes": sim.memory(),
        "box_side": sim.box_side(),
        "cells_per_axis": cells[0],
        "cell_side": side,
    });
    let stdout = std::io::stdout();
    let mut o = stdout.lock();
    if a.json {
        writeln!(o, "{out}")?;
    } else {
        writeln!(
            o,
            "{} film, phi = {}, n = {}, d_c = {} d, seed {}: t = {:.4} ({:.3} t0, t0 = {:.3})",
            params.film,
            params.phi,
            params.n,
            params.d_c,
            params.seed,
            sim.now(),
            sim.now() / t0,
            t0
        )?;
        writeln!(
            o,
            "T = {:.6} (T0 = {}), {} ruptures, {} bonds",
            sim.temperature(),
            params.temperature0,
            c.ruptures,
            sim.bond_count()
        )?;
        writeln!(
            o,
            "{events} events ({pair_events} pair events) in {wall_seconds:.3} s: {:.3e} pair events per CPU-second, {:.0} bytes per particle",
            pair_events as f64 / cpu_seconds,
            sim.memory_bytes() as f64 / params.n as f64
        )?;
        if let Some(path) = &a.series {
            writeln!(o, "series written to {}", path.display())?;
        }
    }
    Ok(())
}

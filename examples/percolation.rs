//! The percolation time by several spanning rules, on the trajectories a campaign's jobs run
//! (a rerun is the stored run, bit for bit). For each job of a sweep file, at each of its
//! sample times:
//!
//! - `wrap`: a cluster wraps around a periodic axis (x or y with walls): the `t_c` of the store;
//! - `walls`: a cluster reaches from wall to wall in z, its surface within `d_c - d` of each
//!   wall (the bridge's reach), and `walls_d`, within one diameter d;
//! - `long`: a cluster, unwrapped, is as long as the box along x or y (it meets its own image,
//!   bonded to it or not);
//! - `either`: `wrap` or `walls_d`;
//! - `half`: the largest cluster holds at least half the particles.
//!
//! For `wrap`, `walls_d` and `long` the interval before the first sample that has one is
//! scanned again at 32 times as many samples (on a copy of the simulation; the job's own
//! samples are untouched), which places the rule's first time to 1/32 of the schedule's
//! spacing. Prints one CSV row per job (times in units of t0_theory, blank where the rule never held by the end).
//!
//!     cargo run --release --example percolation -- sweeps/finite-size.toml \
//!         [film=thick] [n=8192] [seeds=1-3] [jobs=2]

use rayon::prelude::*;
use sweep::JobSpec;
use sweep::analysis::clusters::{box_long, clusters, neighbour_pairs, wall_to_wall};
use sweep::sim::{D, Sim, Snapshot};

/// Each rule's verdict on one snapshot, and the largest cluster's fraction.
struct Verdict {
    wrap: bool,
    walls: bool,
    walls_d: bool,
    long: bool,
    fraction: f64,
}

fn judge(s: &Snapshot, d_c: f64) -> Verdict {
    let c = clusters(s, &neighbour_pairs(s));
    let stats = c.stats(s);
    let any = |v: Vec<bool>| v.into_iter().any(|b| b);
    Verdict {
        wrap: stats.spanning,
        walls: any(wall_to_wall(s, &c, (d_c - 1.0) * D)),
        walls_d: any(wall_to_wall(s, &c, D)),
        long: any(box_long(s, &c)),
        fraction: stats.largest_fraction,
    }
}

const FINER: usize = 32;

/// The first of `FINER` evenly spaced times in (from, to] at which `rule` holds, run on a copy
/// of `sim` (at `from`); `to` if none before it.
fn finer(sim: &Sim, from: f64, to: f64, d_c: f64, rule: impl Fn(&Verdict) -> bool) -> f64 {
    let mut copy = sim.clone();
    for k in 1..=FINER {
        let t = from + (to - from) * k as f64 / FINER as f64;
        copy.advance_to(t);
        if rule(&judge(&copy.snapshot(), d_c)) {
            return t;
        }
    }
    to
}

/// Where a scanned rule first held: the sample, the time found at 32 times the density in
/// the interval before it, and the largest cluster's fraction at the sample.
#[derive(Clone, Copy)]
struct First {
    t: f64,
    fine: f64,
    fraction: f64,
}

#[derive(Default)]
struct Firsts {
    wrap: Option<First>,
    walls: Option<f64>,
    walls_d: Option<First>,
    long: Option<First>,
    either: Option<f64>,
    half: Option<f64>,
}

fn run(spec: &JobSpec) -> Firsts {
    let d_c = spec.params.d_c;
    let mut sim = Sim::new(&spec.params).expect("the sweep file's job starts");
    let mut f = Firsts::default();
    let mut before = (sim.clone(), 0.0);
    for t in spec.sample_times() {
        sim.advance_to(t);
        let v = judge(&sim.snapshot(), d_c);
        // The first sample at which `rule` holds, scanned again in the interval before it.
        let scan = |slot: &mut Option<First>, rule: fn(&Verdict) -> bool| {
            if rule(&v) && slot.is_none() {
                let fine = finer(&before.0, before.1, t, d_c, rule);
                *slot = Some(First {
                    t,
                    fine,
                    fraction: v.fraction,
                });
            }
        };
        scan(&mut f.wrap, |v| v.wrap);
        scan(&mut f.walls_d, |v| v.walls_d);
        scan(&mut f.long, |v| v.long);
        let first = |slot: &mut Option<f64>, holds: bool| {
            if holds && slot.is_none() {
                *slot = Some(t);
            }
        };
        first(&mut f.walls, v.walls);
        first(&mut f.either, v.wrap || v.walls_d);
        first(&mut f.half, v.fraction >= 0.5);
        if f.wrap.is_some() && f.walls.is_some() && f.long.is_some() && f.half.is_some() {
            break;
        }
        before = (sim.clone(), t);
    }
    f
}

fn range(text: &str) -> (u64, u64) {
    match text.split_once('-') {
        Some((a, b)) => (a.parse().expect("seeds=A-B"), b.parse().expect("seeds=A-B")),
        None => {
            let s = text.parse().expect("seeds=A or seeds=A-B");
            (s, s)
        }
    }
}

fn main() -> Result<(), sweep::Error> {
    let mut args = std::env::args().skip(1);
    let file = args
        .next()
        .expect("usage: percolation SWEEP_FILE [film=F] [n=N] [seeds=A-B] [jobs=K]");
    let (mut film, mut n, mut seeds, mut jobs) = (None, None, None, 1);
    for a in args {
        match a.split_once('=') {
            Some(("film", v)) => film = Some(v.to_string()),
            Some(("n", v)) => n = Some(v.parse::<u32>().expect("n=N")),
            Some(("seeds", v)) => seeds = Some(range(v)),
            Some(("jobs", v)) => jobs = v.parse().expect("jobs=K"),
            _ => panic!("unknown argument {a:?}: film=F, n=N, seeds=A-B, jobs=K"),
        }
    }
    let campaign = sweep::load_sweep_file(&file)?;
    let picked: Vec<&JobSpec> = campaign
        .jobs
        .iter()
        .filter(|j| {
            film.as_deref()
                .is_none_or(|f| j.params.film.to_string() == f)
        })
        .filter(|j| n.is_none_or(|n| j.params.n == n))
        .filter(|j| seeds.is_none_or(|(a, b)| (a..=b).contains(&j.params.seed)))
        .collect();
    eprintln!("{} jobs of {file}", picked.len());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .expect("a thread pool");
    let cell = |x: Option<f64>, t0: f64| x.map_or(String::new(), |x| format!("{:.4}", x / t0));
    // A scanned rule's three columns: its sample, its finer time and the largest fraction.
    let scanned = |x: Option<First>, t0: f64| {
        x.map_or(",,".to_string(), |x| {
            format!("{:.4},{:.4},{:.3}", x.t / t0, x.fine / t0, x.fraction)
        })
    };
    println!(
        "film,n,seed,wrap,wrap_fine,wrap_fraction,walls,walls_d,walls_d_fine,walls_d_fraction,\
         long,long_fine,long_fraction,either,half"
    );
    pool.install(|| {
        picked.par_iter().for_each(|spec| {
            let f = run(spec);
            let t0 = spec.t0_theory();
            let p = &spec.params;
            println!(
                "{},{},{},{},{},{},{},{},{}",
                p.film,
                p.n,
                p.seed,
                scanned(f.wrap, t0),
                cell(f.walls, t0),
                scanned(f.walls_d, t0),
                scanned(f.long, t0),
                cell(f.either, t0),
                cell(f.half, t0),
            );
        })
    });
    Ok(())
}

//! `cargo bench --bench sim`: simulator throughput, printed as the Markdown tables of
//! BENCHMARKS.md. Pair events (core collisions, captures, ruptures, reflections at d_c) per
//! CPU-second on one core, cell crossings counted apart, simulated time per CPU-second, and
//! memory per particle; hot (from T0 = 45) at N = 4000, 32768 and 262144, and clustered (after a
//! warm-up to 3 t0) at N = 32768.
//!
//! Environment: SWEEP_BENCH_EVENTS (events per measurement, default 5e6), SWEEP_BENCH_REPEATS
//! (default 3; medians are quoted), SWEEP_BENCH_LARGE=1 adds N = 1048576 hot (its clustered
//! state needs hours of warm-up here: SWEEP_BENCH_LARGE_CLUSTERED=1), SWEEP_BENCH_WARMUP_T0
//! (default 3), SWEEP_BENCH_RESORT="0,1,4,16" adds the re-sorting table (SWEEP_BENCH_ONLY=resort:
//! only that table). The warmed-up states are cached as checkpoints in target/bench-cache/ (the
//! warm-up of N = 32768 to 3 t0 takes about 10 minutes per film model here). The clustered state
//! is measured twice in alternation, on cells of 0.4 spacings (the index before neighbour lists)
//! and on neighbour lists (the default); SWEEP_BENCH_SKIN="0.5,1,2" adds a table of list skins.
//! SWEEP_BENCH_ONLY=hot measures only the hot rows; SWEEP_BENCH_ONLY=clustered only the
//! clustered state at N = 32768 (both for alternated runs of two builds); SWEEP_BENCH_ONLY=lists
//! only its rows on lists (for profiles).
//! SWEEP_BENCH_ONLY=tiled measures the clustered state at N = 1048576 as 64 copies of the
//! N = 16384 warm-up (see `tiled_table`), alternated with that warm-up itself untiled, each with
//! its event mix. SWEEP_BENCH_FILM=thin or thick limits the main and tiled tables to one film
//! (for profiles). SWEEP_BENCH_ONLY=integrity prints what a checkpoint
//! costs at N = 32768, hot and (when cached) clustered: its bytes, taking it, its CRC-32C, and
//! restoring it with the checks of a restored state.
mod common;
use common::median;

use sweep::sim::{Film, Params, Sim};

fn cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec into memory we own.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn env<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

struct Rate {
    pair_per_s: f64,
    /// Cell crossings and list exits: the events that only maintain the spatial index.
    crossings_per_s: f64,
    sim_time_per_s: f64,
}

/// Runs `events` events from the current state and measures the rates; asserts the invariants
/// after the measured loop so the work cannot be skipped.
fn measure(sim: &mut Sim, events: u64) -> Rate {
    let c0 = sim.counts();
    let t0 = sim.now();
    let e0 = sim.kinetic_energy();
    let s = cpu_seconds();
    let done = sim.advance_events(events);
    let dt = cpu_seconds() - s;
    assert_eq!(done, events);
    let c = sim.counts();
    let lost = e0 - sim.kinetic_energy();
    let rupt = (c.ruptures - c0.ruptures) as f64;
    assert!(
        (lost - rupt).abs() <= 1e-9 * sim.initial_energy(),
        "energy bookkeeping broke"
    );
    Rate {
        pair_per_s: (c.pair_events() - c0.pair_events()) as f64 / dt,
        crossings_per_s: (c.cell_crossings + c.list_exits - c0.cell_crossings - c0.list_exits)
            as f64
            / dt,
        sim_time_per_s: (sim.now() - t0) / dt,
    }
}

/// What each pair event costs beyond itself on lists: stale pops, the rescans among them, list
/// exits and wall hits, per pair event, over `events` events from `sim`.
fn mix(film: Film, sim: &Sim, events: u64) {
    let mut s = sim.clone();
    let c0 = s.counts();
    s.advance_events(events);
    let c = s.counts();
    let pair = (c.pair_events() - c0.pair_events()) as f64;
    println!(
        "|  | {film} | per pair event: {:.3} stale pops ({:.3} rescans), {:.3} list exits, {:.3} wall hits |  |  |  |  |",
        (c.stale - c0.stale) as f64 / pair,
        (c.rescans - c0.rescans) as f64 / pair,
        (c.list_exits - c0.list_exits) as f64 / pair,
        (c.wall_hits - c0.wall_hits) as f64 / pair,
    );
}

/// Bytes per particle by part, for each state measured.
fn memory_table(rows: &[(u32, Film, &str, sweep::sim::Memory)]) {
    println!();
    println!("Memory by part (bytes per particle):");
    println!();
    println!("| N | film | state | records | bonds | cells | queue | lists | total |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for (n, film, state, m) in rows {
        let per = |b: usize| b as f64 / *n as f64;
        println!(
            "| {n} | {film} | {state} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
            per(m.records),
            per(m.bonds),
            per(m.cells),
            per(m.queue),
            per(m.lists),
            per(m.total())
        );
    }
}

/// The gas of `p` at `warm` t0: from the cache in target/bench-cache/ when it holds this gas,
/// else `start` advanced (and cached). Returns it with the CPU seconds this took.
fn warmed_up(p: &Params, warm: f64, start: Sim) -> (Sim, f64) {
    let cache =
        std::path::PathBuf::from(format!("target/bench-cache/{}-{}-{warm}t0.ck", p.film, p.n));
    let s = cpu_seconds();
    let sim = match std::fs::read(&cache)
        .ok()
        .and_then(|b| Sim::restore(&b).ok())
    {
        Some(cached) if cached.params() == p => cached,
        _ => {
            let mut sim = start;
            sim.advance_to(warm * p.t0_theory());
            std::fs::create_dir_all("target/bench-cache").ok();
            std::fs::write(&cache, sim.checkpoint()).ok();
            sim
        }
    };
    (sim, cpu_seconds() - s)
}

fn main() {
    let events: u64 = env("SWEEP_BENCH_EVENTS", 5_000_000);
    let repeats: usize = env("SWEEP_BENCH_REPEATS", 3);
    let warm: f64 = env("SWEEP_BENCH_WARMUP_T0", 3.0);
    if std::env::var("SWEEP_BENCH_ONLY").is_ok_and(|v| v == "resort") {
        let list = std::env::var("SWEEP_BENCH_RESORT").unwrap_or("0,1,4,16".into());
        resort_table(&list, events, repeats, warm);
        return;
    }
    if std::env::var("SWEEP_BENCH_ONLY").is_ok_and(|v| v == "integrity") {
        integrity_table(repeats, warm);
        return;
    }
    if std::env::var("SWEEP_BENCH_ONLY").is_ok_and(|v| v == "tiled") {
        tiled_table(events, repeats, warm);
        return;
    }
    if std::env::var("SWEEP_BENCH_ONLY").is_ok_and(|v| v == "parallelism") {
        parallelism_table(env("SWEEP_BENCH_PAR_EVENTS", 1_000_000), warm);
        return;
    }
    let mut skins = vec![];
    let mut memory = vec![];
    // N = 4000 and 262144 hot: how the rate falls with N (the paper's largest common size is
    // 262144); the clustered state at 32768.
    let only = std::env::var("SWEEP_BENCH_ONLY").unwrap_or_default();
    // "lists": the clustered state on lists alone (for profiles of the default path).
    let lists_only = only == "lists";
    let clustered_only = only == "clustered" || lists_only;
    // "hot": the hot rows alone (N = 4000, 32768, 262144), for alternated runs of the cell scans.
    let hot_only = only == "hot";
    let mut sizes = if clustered_only {
        vec![32768]
    } else {
        vec![4000u32, 32768, 262_144]
    };
    if std::env::var("SWEEP_BENCH_LARGE").is_ok_and(|v| v == "1") {
        sizes.push(1_048_576);
    }

    header();
    for &n in &sizes {
        for film in films() {
            let p = Params {
                film,
                n,
                phi: 0.0195,
                ..Params::default()
            };
            let mut sim = Sim::new(&p).unwrap();
            if !clustered_only {
                let hot: Vec<Rate> = (0..repeats)
                    .map(|_| measure(&mut sim.clone(), events))
                    .collect();
                let bytes = sim.memory_bytes() as f64 / n as f64;
                row(n, film, "hot (t = 0, T0 = 45)", &hot, bytes);
                memory.push((n, film, "hot", sim.memory()));
            }
            if hot_only
                || n != 32768
                    && !std::env::var("SWEEP_BENCH_LARGE_CLUSTERED").is_ok_and(|v| v == "1")
            {
                continue;
            }
            let (warmed, warm_s) = warmed_up(&p, warm, sim);
            sim = warmed;
            let mut cells = sim.clone();
            cells.fix_grid(sweep::sim::CELL_FACTOR_CLUSTERED);
            let mut listed = sim.clone();
            assert!(listed.use_neighbour_lists());
            let (mut on_cells, mut on_lists) = (vec![], vec![]);
            for _ in 0..repeats {
                if !lists_only {
                    on_cells.push(measure(&mut cells.clone(), events));
                }
                on_lists.push(measure(&mut listed.clone(), events));
            }
            let state = format!(
                "clustered (t = {warm} t0, T = {:.3}, warm-up {warm_s:.0} s)",
                sim.temperature()
            );
            let per = |s: &Sim| s.memory_bytes() as f64 / n as f64;
            if !lists_only {
                row(n, film, &format!("{state}, cells"), &on_cells, per(&cells));
                memory.push((n, film, "clustered, cells", cells.memory()));
            }
            row(n, film, &format!("{state}, lists"), &on_lists, per(&listed));
            if lists_only {
                mix(film, &listed, events);
            }
            memory.push((n, film, "clustered, lists", listed.memory()));
            if let Ok(list) = std::env::var("SWEEP_BENCH_SKIN") {
                skins.push((film, listed, list));
            }
        }
    }

    memory_table(&memory);
    if clustered_only || hot_only {
        return;
    }

    if let Ok(list) = std::env::var("SWEEP_BENCH_RESORT") {
        resort_table(&list, events, repeats, warm);
    }
    for (film, sim, list) in skins.into_iter().take(2) {
        skin_table(film, &sim, &list, events, repeats);
    }

    println!();
    println!("Cell side (N = 32768, thin film, hot; the default is marked):");
    println!();
    println!("| cell factor | cell side | pair events / CPU-s | ratio to default |");
    println!("|---|---|---|---|");
    let p = Params {
        n: 32768,
        ..Params::default()
    };
    let factors = [0.36, 0.5, 0.7, 1.0, 1.4];
    let mut rows = vec![];
    for &f in &factors {
        let sim = Sim::with_cell_factor(&p, f).unwrap();
        let r = median(
            (0..repeats)
                .map(|_| measure(&mut sim.clone(), events / 2).pair_per_s)
                .collect(),
        );
        rows.push((f, sim.grid_shape().1, r));
    }
    let def = rows
        .iter()
        .find(|r| r.0 == sweep::sim::CELL_FACTOR)
        .map(|r| r.2)
        .unwrap_or(f64::NAN);
    for (f, side, r) in rows {
        let mark = if f == sweep::sim::CELL_FACTOR {
            " (default)"
        } else {
            ""
        };
        println!("| {f}{mark} | {side:.2} | {r:.3e} | {:.2} |", r / def);
    }
}

/// SWEEP_BENCH_RESORT="0,1,4,16": pair events per CPU-second of the clustered film
/// (SWEEP_BENCH_FILM, default thin) at
/// N = 32768 (from the cached warm-up, whose records are restored in external-id order, that is
/// scattered in space after 3 t0 of motion) against the re-sorting interval in events per particle.
fn resort_table(list: &str, events: u64, repeats: usize, warm: f64) {
    let film = std::env::var("SWEEP_BENCH_FILM").unwrap_or("thin".into());
    let cache = std::path::PathBuf::from(format!("target/bench-cache/{film}-32768-{warm}t0.ck"));
    let Some(sim) = std::fs::read(&cache)
        .ok()
        .and_then(|b| Sim::restore(&b).ok())
    else {
        println!(
            "(no cached warm-up in {}: run the bench once)",
            cache.display()
        );
        return;
    };
    println!();
    println!(
        "Re-sorting (N = 32768, thin film, clustered at {warm} t0; events per particle between re-sorts, 0 = never):"
    );
    println!();
    println!("| interval | pair events / CPU-s | ratio to never |");
    println!("|---|---|---|");
    let intervals: Vec<f64> = list
        .split(',')
        .filter_map(|x| x.trim().parse().ok())
        .collect();
    let mut rates = vec![vec![]; intervals.len()];
    let factor: f64 = env("SWEEP_BENCH_REGRID", 0.0);
    let mut sim = sim;
    if factor > 0.0 {
        sim.fix_grid(factor);
        println!(
            "(cells regridded to factor {factor}: {:?}, side {:.2})",
            sim.grid_shape().0,
            sim.grid_shape().1
        );
    }
    // Alternate the intervals within each repeat, so that machine noise hits them alike.
    for _ in 0..repeats {
        for (k, &r) in intervals.iter().enumerate() {
            let mut s = sim.clone();
            s.set_resort_interval(r);
            rates[k].push(measure(&mut s, events).pair_per_s);
        }
    }
    let never = intervals
        .iter()
        .position(|&r| r == 0.0)
        .map(|k| median(rates[k].clone()));
    for (k, &r) in intervals.iter().enumerate() {
        let m = median(rates[k].clone());
        let ratio = never.map_or(String::from("-"), |v| format!("{:.2}", m / v));
        println!("| {r} | {m:.3e} | {ratio} |");
    }
}

/// SWEEP_BENCH_SKIN="0.5,1,2": pair events per CPU-second of the clustered state (N = 32768)
/// against the skin of the neighbour lists, in alternation.
fn skin_table(film: Film, sim: &Sim, list: &str, events: u64, repeats: usize) {
    let skins: Vec<f64> = list
        .split(',')
        .filter_map(|x| x.trim().parse().ok())
        .collect();
    println!();
    println!(
        "List skin (N = 32768, {film} film, clustered; the default {} is marked):",
        sweep::sim::LIST_SKIN
    );
    println!();
    println!("| skin | pair events / CPU-s | list exits per pair event | bytes / particle |");
    println!("|---|---|---|---|");
    let mut rates = vec![vec![]; skins.len()];
    let mut exits = vec![0.0; skins.len()];
    let mut bytes = vec![0.0; skins.len()];
    for _ in 0..repeats {
        for (k, &skin) in skins.iter().enumerate() {
            let mut s = sim.clone();
            s.set_list_skin(skin);
            bytes[k] = s.memory_bytes() as f64 / s.len() as f64;
            let c0 = s.counts();
            rates[k].push(measure(&mut s, events).pair_per_s);
            let c = s.counts();
            exits[k] =
                (c.list_exits - c0.list_exits) as f64 / (c.pair_events() - c0.pair_events()) as f64;
        }
    }
    for (k, &skin) in skins.iter().enumerate() {
        let mark = if skin == sweep::sim::LIST_SKIN {
            " (default)"
        } else {
            ""
        };
        println!(
            "| {skin}{mark} | {:.3e} | {:.3} | {:.0} |",
            median(rates[k].clone()),
            exits[k],
            bytes[k]
        );
    }
}

/// SWEEP_BENCH_ONLY=tiled: the clustered state at N = 1048576, built as 4 x 4 x 4 copies of the
/// N = 16384 gas after its warm-up (cached like the others). The copies join through the periodic
/// faces in x and y (a bond across a face of the small box goes to the neighbouring copy) and
/// are stacked in z, where the small box had walls, so the seams hold no bond and no overlap. The
/// density, the clusters and the event mix are the small gas's; the memory and the cache are
/// those of N = 1048576. A stand-in for the real warm-up, about 6 CPU-hours per film here.
fn tiled_table(events: u64, repeats: usize, warm: f64) {
    header();
    let mut memory = vec![];
    for film in films() {
        let small = Params {
            film,
            n: 16384,
            phi: 0.0195,
            ..Params::default()
        };
        let (sim, warm_s) = warmed_up(&small, warm, Sim::new(&small).unwrap());
        let n = sim.len();
        let (mut tiled, big) = tiled(&small, &sim);
        assert!(tiled.use_neighbour_lists());
        // The gas it is tiled from, on lists, alternated with it: the same event mix in a
        // memory that fits the cache, so that tiled / small is the cost of the size alone.
        let mut listed = sim.clone();
        assert!(listed.use_neighbour_lists());
        // Both in cell order, as a run keeps them (re-sorted every 16 events per particle): the
        // measured events are too few for the tiled gas to reach its first re-sort, and a state
        // built or restored is in external-id order.
        if std::env::var("SWEEP_BENCH_TILED_ORDER").as_deref() != Ok("ext") {
            tiled.resort();
            listed.resort();
        }
        // The memory is taken before and after the measured events (the queue's heaps grow).
        let mut after = None;
        let (mut small_rates, mut rates) = (vec![], vec![]);
        for _ in 0..repeats {
            small_rates.push(measure(&mut listed.clone(), events));
            let mut run = tiled.clone();
            rates.push(measure(&mut run, events));
            after = Some(run.memory());
        }
        let from = format!(
            "{warm} t0 (T = {:.3}, warm-up {warm_s:.0} s)",
            sim.temperature()
        );
        let small_bytes = listed.memory_bytes() as f64 / n as f64;
        row(
            n as u32,
            film,
            &format!("clustered, {from}, lists, untiled"),
            &small_rates,
            small_bytes,
        );
        mix(film, &listed, events);
        let state = format!("clustered, tiled 4 x 4 x 4 from N = {n} at {from}, lists");
        let bytes = tiled.memory_bytes() as f64 / big.n as f64;
        row(big.n, film, &state, &rates, bytes);
        mix(film, &tiled, events);
        let per_run: Vec<f64> = (rates.iter().zip(&small_rates))
            .map(|(t, s)| t.pair_per_s / s.pair_per_s)
            .collect();
        println!("|  | {film} | tiled / untiled, per run: {per_run:.2?} |  |  |  |  |");
        memory.push((big.n, film, "clustered (tiled), lists", tiled.memory()));
        if let Some(m) = after {
            memory.push((big.n, film, "the same after the measured events", m));
        }
    }
    memory_table(&memory);
}

/// The gas `sim` (of parameters `small`) as 4 x 4 x 4 copies: joined through the periodic faces
/// in x and y (a bond across a face of the small box goes to the neighbouring copy) and stacked
/// in z, where the small box had walls, so the seams hold no bond and no overlap. Returns the
/// tiled gas and its parameters.
fn tiled(small: &Params, sim: &Sim) -> (Sim, Params) {
    const K: usize = 4;
    let snap = sim.snapshot();
    let (l, n) = (snap.l, snap.r.len());
    let big = Params {
        n: (n * K * K * K) as u32,
        ..small.clone()
    };
    let big_l = big.geometry().l;
    let tile = |a: usize, b: usize, c: usize| (a + K * (b + K * c)) * n;
    let (mut r, mut v, mut bonds) = (vec![], vec![], vec![]);
    for c in 0..K {
        for b in 0..K {
            for a in 0..K {
                for (p, u) in snap.r.iter().zip(&snap.v) {
                    let x = (p[0] + (a as f64) * l).min(big_l.next_down());
                    let y = (p[1] + (b as f64) * l).min(big_l.next_down());
                    let z = (p[2] + (c as f64) * l).clamp(2.0, big_l - 2.0);
                    r.push([x, y, z]);
                    v.push(*u);
                }
                for &(i, j) in &snap.bonds {
                    // The partner's copy: the neighbouring one where the bond crosses a face.
                    let shift = |k: usize, at: usize| {
                        let d = snap.r[j as usize][k] - snap.r[i as usize][k];
                        if d > l / 2.0 {
                            (at + K - 1) % K
                        } else if d < -l / 2.0 {
                            (at + 1) % K
                        } else {
                            at
                        }
                    };
                    let (ja, jb) = (shift(0, a), shift(1, b));
                    bonds.push((
                        (tile(a, b, c) + i as usize) as u32,
                        (tile(ja, jb, c) + j as usize) as u32,
                    ));
                }
            }
        }
    }
    let sim = Sim::from_state(&big, r, v, &bonds).expect("the tiled state is valid");
    (sim, big)
}

/// One step of the serial sequence as the parallelism table sees it: the particles it writes
/// (slot indices; a pair event's partner second, `u32::MAX` for none) and the cells they are
/// filed in before and after it (the cells whose neighbourhood a prediction reads).
struct Touch {
    slots: [u32; 2],
    cells: [[u16; 3]; 4],
    /// Cells per axis when it ran (the grid adapts now and then).
    dims: [u32; 3],
    /// Whether this step's particle was the queue's runner-up before the step before it ran:
    /// the next step was known while the last one ran.
    foreseen: bool,
}

/// Records the next `events` steps of `sim` (executed events and discarded stale ones, each a
/// write of its particles and their pending events).
fn record(sim: &mut Sim, events: u64) -> Vec<Touch> {
    let mut out = Vec::with_capacity(events as usize);
    let none = [u16::MAX; 3];
    let mut runner_up = None;
    while (out.len() as u64) < events {
        let Some((_, i, partner, stale)) = sim.peek_event() else {
            break;
        };
        let foreseen = runner_up == Some(i);
        runner_up = sim.peek_runner_up();
        // A stale pair event re-predicts its particle alone.
        let j = if stale { None } else { partner };
        let before = [sim.cell_of(i), j.map_or(none, |j| sim.cell_of(j))];
        if matches!(sim.step(), sweep::sim::Step::Idle) {
            break;
        }
        out.push(Touch {
            slots: [i, j.unwrap_or(u32::MAX)],
            cells: [
                before[0],
                before[1],
                sim.cell_of(i),
                j.map_or(none, |j| sim.cell_of(j)),
            ],
            dims: sim.grid_shape().0,
            foreseen,
        });
    }
    out
}

/// Whether the later step `b` depends on the earlier `a`: they share a particle, or one of
/// a's cells lies within one cell of one of b's (b's predictions read a's particles), on the
/// grid of both (a grid that changed between them counts as a dependence).
fn depends(a: &Touch, b: &Touch, periodic: [bool; 3]) -> bool {
    if a.dims != b.dims {
        return true;
    }
    let shared = a
        .slots
        .iter()
        .any(|&x| x != u32::MAX && b.slots.contains(&x));
    shared
        || a.cells.iter().filter(|c| c[0] != u16::MAX).any(|ca| {
            b.cells.iter().filter(|c| c[0] != u16::MAX).any(|cb| {
                (0..3).all(|k| {
                    let n = a.dims[k] as i32;
                    let d = (ca[k] as i32 - cb[k] as i32).abs();
                    let d = if periodic[k] { d.min(n - d) } else { d };
                    d <= 1
                })
            })
        })
}

/// Over consecutive windows of `w` steps: the mean length of the leading run of steps each
/// independent of every step before it in the window (what running the next steps at once
/// gains without speculation), and the mean share of the window's steps independent of every
/// earlier one (what in-order speculation with commit can run at once).
fn independence(steps: &[Touch], w: usize, periodic: [bool; 3]) -> (f64, f64) {
    let (mut prefix, mut free, mut windows) = (0usize, 0usize, 0usize);
    for block in steps.chunks_exact(w) {
        let ok: Vec<bool> = (0..w)
            .map(|k| (0..k).all(|e| !depends(&block[e], &block[k], periodic)))
            .collect();
        prefix += ok.iter().take_while(|&&x| x).count();
        free += ok.iter().filter(|&&x| x).count();
        windows += 1;
    }
    let m = windows.max(1) as f64;
    (prefix as f64 / m, free as f64 / m / w as f64)
}

/// The blocks of cells one thread each owns when a region-decomposed engine runs on `k` threads:
/// the grid cut in kx x ky x kz boxes, as near cubes as the powers of two allow.
fn blocks(k: usize) -> [u32; 3] {
    let mut b = [1u32; 3];
    let mut axis = 0;
    let mut left = k;
    while left > 1 {
        assert!(left % 2 == 0, "K = {k}: a power of two");
        b[axis] *= 2;
        axis = (axis + 1) % 3;
        left /= 2;
    }
    b
}

/// What a region-decomposed engine on `k` threads could reach on the recorded steps: each
/// thread runs its block's steps in their serial order (a step belongs to the block of its
/// particle's cell before it), one unit of time each.
struct RegionBound {
    /// The share of steps within reach of another block: their cells lie within two cells of
    /// it (a step reads one cell around its particles' cells, and a neighbour's step may move a
    /// particle one cell across the face into them).
    face: f64,
    /// The steps per unit time when each face step waits for every block within its reach to
    /// have run all its steps before it in the serial order (a conservative, time-ordered
    /// engine: no rollback), and `handover` units more for the look at those blocks' clocks.
    conservative: [f64; 2],
    /// The same when a step waits only for the earlier steps it truly depends on (shared
    /// particle, or a cell within one cell, before or after either step): what speculation
    /// with in-order commit and free rollback could reach; `handover` units more when it
    /// waited for another block.
    dependency: [f64; 2],
    /// The largest block's share of the steps over the even share (load balance).
    imbalance: f64,
}

fn region_bound(steps: &[Touch], k: usize, periodic: [bool; 3], handover: f64) -> RegionBound {
    let b = blocks(k);
    let none = u16::MAX;
    let mut dims = [0u32; 3];
    let mut block_of: Vec<[u32; 3]> = vec![];
    // Per cell: the finish time of the last step that wrote it and the latest finish of a step
    // that read it (the dependency bound), for each hand-over cost (0 and `handover`).
    let mut wrote: [Vec<f64>; 2] = [vec![], vec![]];
    let mut read: [Vec<f64>; 2] = [vec![], vec![]];
    let mut free_c = [vec![0.0f64; k], vec![0.0f64; k]];
    let mut free_d = [vec![0.0f64; k], vec![0.0f64; k]];
    let mut owned = vec![0u64; k];
    let mut face = 0u64;
    let h = [0.0, handover];
    let index = |c: [i64; 3], dims: [u32; 3]| -> Option<usize> {
        let mut idx = [0i64; 3];
        for a in 0..3 {
            let n = dims[a] as i64;
            let x = if periodic[a] {
                c[a].rem_euclid(n)
            } else {
                c[a]
            };
            if x < 0 || x >= n {
                return None;
            }
            idx[a] = x;
        }
        Some(((idx[2] * dims[1] as i64 + idx[1]) * dims[0] as i64 + idx[0]) as usize)
    };
    let mut reads: Vec<usize> = Vec::with_capacity(4 * 27);
    let mut near: Vec<usize> = Vec::with_capacity(8);
    for s in steps {
        if s.dims != dims {
            // The grid changed: every block meets (the engine rebuilds its grid between steps).
            dims = s.dims;
            let cells = (dims[0] * dims[1] * dims[2]) as usize;
            for m in 0..2 {
                let t = free_c[m].iter().cloned().fold(0.0, f64::max);
                free_c[m].iter_mut().for_each(|f| *f = t);
                let t = free_d[m].iter().cloned().fold(0.0, f64::max);
                free_d[m].iter_mut().for_each(|f| *f = t);
                wrote[m] = vec![t; cells];
                read[m] = vec![t; cells];
            }
            block_of = (0..cells)
                .map(|c| {
                    let c = c as u32;
                    let xyz = [c % dims[0], c / dims[0] % dims[1], c / dims[0] / dims[1]];
                    [0, 1, 2].map(|a| xyz[a] * b[a] / dims[a])
                })
                .collect();
        }
        let blk = |c: usize| -> usize {
            let x = block_of[c];
            ((x[2] * b[1] + x[1]) * b[0] + x[0]) as usize
        };
        let writes: Vec<usize> = s
            .cells
            .iter()
            .filter(|c| c[0] != none)
            .filter_map(|c| index(c.map(|x| x as i64), dims))
            .collect();
        let owner = blk(writes[0]);
        owned[owner] += 1;
        reads.clear();
        near.clear();
        for &w in &writes {
            let c = [
                w as u32 % dims[0],
                w as u32 / dims[0] % dims[1],
                w as u32 / dims[0] / dims[1],
            ];
            for dz in -2i64..=2 {
                for dy in -2i64..=2 {
                    for dx in -2i64..=2 {
                        let Some(n) =
                            index([c[0] as i64 + dx, c[1] as i64 + dy, c[2] as i64 + dz], dims)
                        else {
                            continue;
                        };
                        if dx.abs() <= 1 && dy.abs() <= 1 && dz.abs() <= 1 {
                            reads.push(n);
                        }
                        let o = blk(n);
                        if o != owner && !near.contains(&o) {
                            near.push(o);
                        }
                    }
                }
            }
        }
        reads.sort_unstable();
        reads.dedup();
        if !near.is_empty() {
            face += 1;
        }
        for m in 0..2 {
            // Conservative: a face step waits for the blocks within reach to catch up.
            let mut start = free_c[m][owner];
            if !near.is_empty() {
                for &o in &near {
                    start = start.max(free_c[m][o]);
                }
                start += h[m];
            }
            free_c[m][owner] = start + 1.0;
            // Dependency: the steps it truly depends on.
            let own = free_d[m][owner];
            let mut start = own;
            for &w in &writes {
                start = start.max(wrote[m][w]).max(read[m][w]);
            }
            for &r in &reads {
                start = start.max(wrote[m][r]);
            }
            if start > own {
                start += h[m];
            }
            let end = start + 1.0;
            free_d[m][owner] = end;
            for &w in &writes {
                wrote[m][w] = end;
            }
            for &r in &reads {
                read[m][r] = read[m][r].max(end);
            }
        }
    }
    let n = steps.len() as f64;
    let span = |f: &Vec<f64>| n / f.iter().cloned().fold(1e-300, f64::max);
    RegionBound {
        face: face as f64 / n,
        conservative: [span(&free_c[0]), span(&free_c[1])],
        dependency: [span(&free_d[0]), span(&free_d[1])],
        imbalance: *owned.iter().max().unwrap() as f64 / (n / k as f64),
    }
}

/// SWEEP_BENCH_ONLY=parallelism: how much of the serial event sequence could run at once. For
/// the hot gas at N = 32768, 262144 and 1048576, the clustered gas at N = 32768 (after the
/// warm-up) and the tiled N = 1048576, each film: SWEEP_BENCH_PAR_EVENTS steps recorded (after
/// N / 4 steps from the start of the hot gas), then for windows of W = 2 to 64 steps the mean
/// independent leading run and the share of independent steps (see [`independence`]). This
/// bounds what any scheme that keeps the serial order can run at once at K threads. A second
/// table gives, per state, how often the next step is known while the one before it runs: the
/// share of steps whose particle was the queue's runner-up before the step before them ran (the
/// queue's prefetch hint), and the share whose particle is not one of the step before's (then
/// it was the earliest entry of the queue other than that step's particles before that step
/// ran: only their keys change). A third table bounds a region-decomposed engine on the same
/// steps (see [`region_bound`]): K = 2 to 64 threads, each owning a block of the grid, with
/// SWEEP_BENCH_PAR_HANDOVER (default 0.1) steps of time for each wait on another block (about
/// 90 ns against a step of 0.9 us here). SWEEP_BENCH_PAR_STATES (default "hot,clustered,tiled")
/// picks the states (the clustered ones need the warm-ups).
fn parallelism_table(events: u64, warm: f64) {
    let pick: Vec<String> = std::env::var("SWEEP_BENCH_PAR_STATES")
        .unwrap_or_else(|_| "hot,clustered,tiled".into())
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let want = |s: &str| pick.iter().any(|p| p == s);
    let handover: f64 = env("SWEEP_BENCH_PAR_HANDOVER", 0.1);
    let mut ahead = vec![];
    let mut regions = vec![];
    println!(
        "| N | film | state | cells | W | independent leading run (steps) | independent share of the window |"
    );
    println!("|---|---|---|---|---|---|---|");
    let windows = [2usize, 4, 8, 16, 32, 64];
    for film in films() {
        let mut states: Vec<(String, Sim)> = vec![];
        for n in [32768u32, 262_144, 1_048_576]
            .into_iter()
            .filter(|_| want("hot"))
        {
            let p = Params {
                film,
                n,
                ..Params::default()
            };
            let mut sim = Sim::new(&p).unwrap();
            sim.advance_events(n as u64 / 4);
            states.push(("hot (T0 = 45)".into(), sim));
        }
        if want("clustered") {
            let p = Params {
                film,
                n: 32768,
                ..Params::default()
            };
            let (mut sim, _) = warmed_up(&p, warm, Sim::new(&p).unwrap());
            assert!(sim.use_neighbour_lists());
            states.push((format!("clustered ({warm} t0), lists"), sim));
        }
        if want("tiled") {
            let small = Params {
                film,
                n: 16384,
                ..Params::default()
            };
            let (sim, _) = warmed_up(&small, warm, Sim::new(&small).unwrap());
            let (mut big, _) = tiled(&small, &sim);
            assert!(big.use_neighbour_lists());
            states.push((
                format!("clustered ({warm} t0), tiled 4 x 4 x 4 from N = 16384, lists"),
                big,
            ));
        }
        for (state, mut sim) in states {
            let periodic = [0, 1, 2].map(|k| sim.params().boundary.periodic(k));
            let steps = record(&mut sim, events);
            let dims = sim.grid_shape().0;
            let pairs = steps.len().max(2) - 1;
            let hinted = (1..steps.len()).filter(|&k| steps[k].foreseen).count();
            let other = (1..steps.len())
                .filter(|&k| !steps[k - 1].slots.contains(&steps[k].slots[0]))
                .count();
            ahead.push(format!(
                "| {} | {film} | {state} | {:.3} | {:.4} |",
                sim.len(),
                hinted as f64 / pairs as f64,
                other as f64 / pairs as f64
            ));
            for k in [2usize, 4, 8, 16, 32, 64] {
                let r = region_bound(&steps, k, periodic, handover);
                let b = blocks(k);
                regions.push(format!(
                    "| {} | {film} | {state} | {k} | {}x{}x{} | {:.4} | {:.3} | {:.2} / {:.2} | {:.2} / {:.2} |",
                    sim.len(),
                    b[0],
                    b[1],
                    b[2],
                    r.face,
                    r.imbalance,
                    r.conservative[0],
                    r.conservative[1],
                    r.dependency[0],
                    r.dependency[1]
                ));
            }
            for &w in &windows {
                let (run, share) = independence(&steps, w, periodic);
                println!(
                    "| {} | {film} | {state} | {}x{}x{} | {w} | {run:.2} | {share:.3} |",
                    sim.len(),
                    dims[0],
                    dims[1],
                    dims[2]
                );
            }
        }
    }
    println!();
    println!(
        "| N | film | state | next step = the queue's runner-up hint one step before | next step = the earliest entry other than the step before's particles |"
    );
    println!("|---|---|---|---|---|");
    for line in ahead {
        println!("{line}");
    }
    println!();
    println!(
        "| N | film | state | K | blocks | face steps | largest block / even share | conservative speedup (hand-over 0 / {handover}) | dependency speedup (0 / {handover}) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for line in regions {
        println!("{line}");
    }
}

/// The films to measure: SWEEP_BENCH_FILM=thin or thick for one (profiles), both by default.
fn films() -> Vec<Film> {
    match std::env::var("SWEEP_BENCH_FILM").as_deref() {
        Ok("thin") => vec![Film::Thin],
        Ok("thick") => vec![Film::Thick],
        _ => vec![Film::Thin, Film::Thick],
    }
}

/// The head of the throughput tables, whose lines [`row`] prints.
fn header() {
    println!(
        "| N | film | state | pair events / CPU-s | cell crossings + list exits / CPU-s | sim time / CPU-s | bytes / particle |"
    );
    println!("|---|---|---|---|---|---|---|");
}

fn row(n: u32, film: Film, state: &str, rates: &[Rate], bytes: f64) {
    let m = |f: fn(&Rate) -> f64| median(rates.iter().map(f).collect());
    println!(
        "| {n} | {film} | {state} | {:.3e} | {:.3e} | {:.2} | {bytes:.0} |",
        m(|r| r.pair_per_s),
        m(|r| r.crossings_per_s),
        m(|r| r.sim_time_per_s)
    );
}

/// SWEEP_BENCH_ONLY=integrity: a checkpoint's size and the CPU time of taking it, of its CRC-32C
/// (what the store adds on every write and read) and of restoring it (decoding, and checking
/// the state before it is trusted: finite values, every invariant, the energy account), at
/// N = 32768; medians over the repeats. The clustered rows need the cached warm-up.
fn integrity_table(repeats: usize, warm: f64) {
    println!(
        "| N | film | state | checkpoint bytes per particle | take (ms) | CRC-32C (ms) | restore and check (ms) |"
    );
    println!("|---|---|---|---|---|---|---|");
    for film in [Film::Thin, Film::Thick] {
        let p = Params {
            film,
            n: 32768,
            phi: 0.0195,
            ..Params::default()
        };
        let hot = Sim::new(&p).unwrap();
        let cache =
            std::path::PathBuf::from(format!("target/bench-cache/{film}-32768-{warm}t0.ck"));
        let mut states = vec![("hot", hot)];
        if let Ok(bytes) = std::fs::read(&cache) {
            states.push(("clustered", Sim::restore(&bytes).unwrap()));
        }
        for (name, sim) in states {
            let time = |f: &mut dyn FnMut()| {
                let t: Vec<f64> = (0..repeats.max(3))
                    .map(|_| {
                        let c = cpu_seconds();
                        f();
                        cpu_seconds() - c
                    })
                    .collect();
                median(t) * 1e3
            };
            let bytes = sim.checkpoint();
            let take = time(&mut || {
                std::hint::black_box(sim.checkpoint());
            });
            let crc = time(&mut || {
                std::hint::black_box(crc32c::crc32c(&bytes));
            });
            let restore = time(&mut || {
                std::hint::black_box(Sim::restore(&bytes).unwrap());
            });
            println!(
                "| {} | {film} | {name} | {:.0} | {take:.2} | {crc:.3} | {restore:.1} |",
                p.n,
                bytes.len() as f64 / p.n as f64
            );
        }
    }
}

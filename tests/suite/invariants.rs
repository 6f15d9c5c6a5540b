//! Exact invariants over a million events, both film models: energy falls by dE per rupture and
//! by nothing else, x and y momentum are conserved, no overlap, bonds within d_c, bit-identical
//! reruns, and checkpoints that neither change the trajectory nor lose anything.

use sweep::sim::{Film, Params, Sim};

fn params(film: Film, seed: u64) -> Params {
    Params {
        film,
        n: 1500,
        seed,
        ..Params::default()
    }
}

/// The small gas of the clustered-regime tests: it clusters within about 1.5 t0.
fn small(film: Film, seed: u64) -> Params {
    Params {
        n: 600,
        ..params(film, seed)
    }
}

fn check_invariants(film: Film) {
    let p = params(film, 11);
    let mut sim = Sim::new(&p).unwrap();
    let e0 = sim.kinetic_energy();
    let p0 = sim.momentum();
    let scale: f64 = (p.n as f64 * 2.0 * e0).sqrt(); // sum |m v| is of this order
    assert!(
        (sim.temperature() / p.temperature0 - 1.0).abs() < 1e-12,
        "T starts at T0"
    );
    sim.validate().unwrap();
    let mut done = 0;
    while done < 1_000_000 {
        done += sim.advance_events(50_000);
        sim.validate()
            .unwrap_or_else(|e| panic!("{film} film after {done} events: {e}"));
        let c = sim.counts();
        let lost = e0 - sim.kinetic_energy();
        let expect = c.ruptures as f64 * sweep::sim::DE;
        assert!(
            (lost - expect).abs() <= 1e-9 * expect.max(1.0),
            "{film} film: energy lost {lost}, ruptures x dE {expect}"
        );
        let m = sim.momentum();
        for k in 0..2 {
            assert!(
                (m[k] - p0[k]).abs() < 1e-10 * scale,
                "{film} film: momentum {k} drifted: {m:?}"
            );
        }
    }
    let c = sim.counts();
    // Every rule was exercised many times (how many depends on the cell size, as crossings count).
    assert!(
        c.ruptures > 10_000 && c.core_collisions > 10_000 && c.dc_reflections > 2_000,
        "{c:?}"
    );
    assert!(c.wall_hits > 0 && c.cell_crossings > 0);
    match film {
        Film::Thin => assert_eq!(c.captures, 0),
        Film::Thick => assert_eq!(c.captures, c.bond_formations),
    }
    // Every bond formed is either still there or ruptured.
    assert_eq!(c.bond_formations, c.ruptures + sim.bond_count() as u64);
}

#[test]
fn invariants_thin_film() {
    check_invariants(Film::Thin);
}

#[test]
fn invariants_thick_film() {
    check_invariants(Film::Thick);
}

#[test]
fn restitution_loss_is_accounted_for() {
    let p = Params {
        restitution: 0.8,
        n: 800,
        ..params(Film::Thin, 5)
    };
    let mut sim = Sim::new(&p).unwrap();
    let e0 = sim.kinetic_energy();
    sim.advance_events(300_000);
    sim.validate().unwrap();
    let lost = e0 - sim.kinetic_energy();
    let expect = sim.counts().ruptures as f64 + sim.restitution_loss();
    assert!(sim.restitution_loss() > 1.0);
    assert!(
        (lost - expect).abs() <= 1e-9 * expect,
        "lost {lost}, accounted {expect}"
    );
}

#[test]
fn same_seed_same_bits_other_seed_other_run() {
    for film in [Film::Thin, Film::Thick] {
        let run = |seed| {
            let mut s = Sim::new(&params(film, seed)).unwrap();
            s.advance_events(200_000);
            s.checkpoint()
        };
        let a = run(3);
        assert_eq!(a, run(3), "{film}: two runs with one seed differ");
        assert_ne!(a, run(4), "{film}: the seed does not matter");
    }
}

#[test]
fn checkpoint_restore_continue_is_bit_identical() {
    for film in [Film::Thin, Film::Thick] {
        let p = params(film, 21);
        let mut straight = Sim::new(&p).unwrap();
        straight.advance_events(400_000);

        // Same run, but checkpoints and snapshots taken along the way (they must change nothing),
        // and restored from a checkpoint half way.
        let mut first = Sim::new(&p).unwrap();
        for _ in 0..10 {
            first.advance_events(20_000);
            let _ = first.checkpoint();
            let _ = first.snapshot();
        }
        let bytes = first.checkpoint();
        let mut restored = Sim::restore(&bytes).unwrap();
        assert_eq!(restored.checkpoint(), bytes, "{film}: restore loses state");
        restored.advance_events(200_000);
        assert_eq!(
            restored.checkpoint(),
            straight.checkpoint(),
            "{film}: restored run diverged"
        );
        assert_eq!(restored.counts(), straight.counts());
        restored.validate().unwrap();
    }
}

#[test]
fn advancing_to_sample_times_does_not_change_the_trajectory() {
    let p = params(Film::Thick, 8);
    let mut a = Sim::new(&p).unwrap();
    let mut b = Sim::new(&p).unwrap();
    let t_end = 0.3 * p.t0_theory();
    a.advance_to(t_end);
    for k in 1..=50 {
        b.advance_to(t_end * k as f64 / 50.0);
        let _ = b.snapshot();
    }
    assert_eq!(a.checkpoint(), b.checkpoint());
}

#[test]
fn corrupt_checkpoints_are_refused() {
    let sim = Sim::new(&Params {
        n: 100,
        ..Params::default()
    })
    .unwrap();
    let bytes = sim.checkpoint();
    assert!(matches!(
        Sim::restore(b"not a checkpoint"),
        Err(sweep::sim::CheckpointError::Magic)
    ));
    let e = Sim::restore(&bytes[..bytes.len() - 3]).unwrap_err();
    assert!(e.to_string().contains("truncated or corrupt"), "{e}");
    let mut newer = bytes.clone();
    newer[8] = 99;
    assert!(matches!(
        Sim::restore(&newer),
        Err(sweep::sim::CheckpointError::Version(99))
    ));
    // A sphere exit pending in a gas that is not on neighbour lists: the first particle's
    // single-event kind (after the header, the counters and its kinematics and pair event).
    let json = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let at = 16 + json + 4 + 3 * 8 + 11 * 8 + 7 * 8 + 4 + 4 + 8 + 8 + 4 + 4 + 1;
    let mut bad = bytes.clone();
    assert!(bad[at] < 8, "a crossing or wall kind: {}", bad[at]);
    bad[at] = 8;
    let e = Sim::restore(&bad).unwrap_err();
    assert!(e.to_string().contains("pending events of kinds"), "{e}");
}

#[test]
fn snapshot_is_consistent() {
    let p = params(Film::Thin, 2);
    let mut sim = Sim::new(&p).unwrap();
    sim.advance_to(0.5 * p.t0_theory());
    let s = sim.snapshot();
    assert_eq!(s.r.len(), p.n as usize);
    assert_eq!(s.bonds.len(), sim.bond_count());
    let l = s.l;
    for &(i, j) in &s.bonds {
        assert!(i < j);
        let mut d2 = 0.0;
        for k in 0..3 {
            let mut dx = s.r[j as usize][k] - s.r[i as usize][k];
            if k < 2 {
                dx -= l * (dx / l).round();
            }
            d2 += dx * dx;
        }
        assert!(
            d2.sqrt() <= 1.07 * 4.0 * (1.0 + 1e-9),
            "bond ({i}, {j}) at {}",
            d2.sqrt()
        );
    }
    for r in &s.r {
        assert!(r[0] >= 0.0 && r[0] < l && r[1] >= 0.0 && r[1] < l);
        assert!(r[2] >= 2.0 - 1e-9 && r[2] <= l - 2.0 + 1e-9);
    }
}

/// The million-event runs above stay in the hot gas; this one goes into the clustered regime
/// (bonded pairs rattling, many stale predictions), where a bookkeeping slip once let a bonded
/// pair stretch past d_c. Validated every 20 000 events; no inward reflection may need the
/// grazing regularisation (it would mean a pair was found outside its well).
#[test]
fn invariants_in_the_clustered_regime() {
    for film in [Film::Thin, Film::Thick] {
        let p = small(film, 17);
        let mut sim = Sim::new(&p).unwrap();
        let e0 = sim.kinetic_energy();
        let t_end = 2.5 * p.t0_theory();
        while sim.now() < t_end {
            sim.advance(t_end, 20_000);
            sim.validate()
                .unwrap_or_else(|e| panic!("{film} film at t = {}: {e}", sim.now()));
            let lost = e0 - sim.kinetic_energy();
            assert!(
                (lost - sim.counts().ruptures as f64).abs() <= 1e-9 * e0,
                "{film}: energy"
            );
        }
        let c = sim.counts();
        assert_eq!(c.grazing, 0, "{film}: {c:?}");
        // validate() also checked that every list holds exactly the centres within reach.
        assert!(
            sim.uses_lists() && c.list_exits > 1000,
            "{film}: the clustered gas is not on neighbour lists: {c:?}"
        );
        assert!(
            sim.temperature() < 1.0,
            "{film}: not clustered yet, T = {}",
            sim.temperature()
        );
        assert!(
            c.stale > c.rescans && c.rescans > 0,
            "{film}: the fallback was not exercised: {c:?}"
        );
    }
}

/// Where the particle records live (re-sorted by cell every few events per particle, or never)
/// changes nothing of the trajectory: ties go by external id, and checkpoints name particles by
/// it, so the checkpoints of the three runs are byte-identical, into the clustered regime.
#[test]
fn resorting_never_changes_the_trajectory() {
    for film in [Film::Thin, Film::Thick] {
        let p = small(film, 5);
        let t_end = 1.6 * p.t0_theory();
        let run = |interval: f64| {
            let mut sim = Sim::new(&p).unwrap();
            sim.set_resort_interval(interval);
            sim.advance_to(t_end);
            sim.validate().unwrap();
            (sim.checkpoint(), sim.snapshot(), sim.counts())
        };
        let never = run(0.0);
        for interval in [0.5, 3.0] {
            let other = run(interval);
            assert_eq!(
                other.2, never.2,
                "{film}: counts with re-sorting every {interval}"
            );
            assert!(
                other.1 == never.1,
                "{film}: snapshot with re-sorting every {interval}"
            );
            assert!(
                other.0 == never.0,
                "{film}: checkpoint with re-sorting every {interval}"
            );
        }
        assert!(
            never.2.stale > 0 && never.2.core_collisions > 10_000 && never.2.list_exits > 0,
            "re-sorted on lists too: {:?}",
            never.2
        );
    }
}

/// The cell grid follows the gas (larger cells while it is hot, smaller ones once most particles
/// are bonded). The switch is part of the trajectory, so it must fall on the same event in a run
/// and in its restored copies: checkpoints taken at event counts that are not multiples of the
/// look interval, restored and continued, end byte-identical to the straight run.
#[test]
fn the_grid_follows_the_gas_and_restores_bit_identically() {
    for film in [Film::Thin, Film::Thick] {
        let p = small(film, 9);
        let t_end = 1.6 * p.t0_theory();
        let mut straight = Sim::new(&p).unwrap();
        let hot_grid = straight.grid_shape();
        assert!(!straight.uses_lists());
        straight.advance_to(t_end);
        assert_ne!(
            straight.grid_shape(),
            hot_grid,
            "{film}: the grid did not turn to the clustered cell side"
        );
        assert!(
            straight.uses_lists(),
            "{film}: the clustered gas is not on neighbour lists"
        );
        let mut hopped = Sim::new(&p).unwrap();
        let mut hops = 0;
        while hopped.now() < t_end {
            hopped.advance(t_end, 77_777);
            hopped = Sim::restore(&hopped.checkpoint()).unwrap();
            hops += 1;
        }
        hopped.validate().unwrap();
        assert!(hops > 3, "{film}: only {hops} restores");
        assert_eq!(hopped.counts(), straight.counts(), "{film}");
        assert!(
            hopped.checkpoint() == straight.checkpoint(),
            "{film}: restored run diverged"
        );
    }
}

/// The skin of the neighbour lists changes the cost, not the physics: with a thin, the default
/// and a thick skin the clustered gas keeps every invariant (lists exact, no overlap, energy
/// down by dE per rupture), and switching the skin mid-run rebuilds the lists consistently.
#[test]
fn any_list_skin_keeps_the_invariants() {
    let p = Params {
        film: Film::Thick,
        n: 500,
        seed: 21,
        ..Params::default()
    };
    let t_end = 1.8 * p.t0_theory();
    for skin in [0.1, 1.0, 3.0] {
        let mut sim = Sim::new(&p).unwrap();
        sim.set_list_skin(skin);
        let e0 = sim.kinetic_energy();
        let mut hops = 0;
        while sim.now() < t_end {
            sim.advance(t_end, 15_000);
            sim.validate()
                .unwrap_or_else(|e| panic!("skin {skin} at t = {}: {e}", sim.now()));
            let lost = e0 - sim.kinetic_energy();
            assert!((lost - sim.counts().ruptures as f64).abs() <= 1e-9 * e0);
            hops += 1;
            if hops == 40 && sim.uses_lists() {
                sim.set_list_skin(2.0 * skin);
                sim.validate().unwrap();
                sim.set_list_skin(skin);
            }
        }
        let c = sim.counts();
        assert!(sim.uses_lists() && c.list_exits > 0, "skin {skin}: {c:?}");
    }
}

/// The calendar queue pops in exactly the heap's order (the keys are one total order), so a run
/// on either gives the same bits: hot, through the transition and into the clustered state,
/// with the width of its buckets following the event rate down by orders of magnitude.
#[test]
fn the_calendar_queue_and_the_heap_give_the_same_trajectory() {
    for film in [Film::Thin, Film::Thick] {
        let p = Params {
            film,
            n: 700,
            seed: 31,
            ..Params::default()
        };
        let t_end = 1.6 * p.t0_theory();
        let mut calendar = Sim::new(&p).unwrap();
        calendar.use_queue(true);
        let mut heap = Sim::new(&p).unwrap();
        heap.use_queue(false);
        calendar.advance_to(t_end);
        heap.advance_to(t_end);
        calendar.validate().unwrap();
        assert_eq!(calendar.counts(), heap.counts(), "{film}");
        assert!(
            calendar.checkpoint() == heap.checkpoint(),
            "{film}: the queues diverged"
        );
        assert!(calendar.counts().core_collisions > 20_000 && calendar.uses_lists());
    }
}

/// On neighbour lists the bonds are held once, by the flags of the list entries, and given back
/// to the bond lists when the gas leaves them: the bonded pairs are the same through both
/// switches, bonds still form and break on lists with every invariant kept, and the bond lists
/// hold no memory while the lists hold the bonds.
#[test]
fn the_lists_hold_the_bonds_and_give_them_back() {
    for film in [Film::Thin, Film::Thick] {
        let p = small(film, 9);
        let mut sim = Sim::new(&p).unwrap();
        sim.advance_to(1.1 * p.t0_theory());
        if sim.uses_lists() {
            sim.regrid(sweep::sim::CELL_FACTOR);
        }
        let on_cells = sim.snapshot();
        assert!(
            on_cells.bonds.len() > 20,
            "{film}: {} bonds",
            on_cells.bonds.len()
        );
        assert!(sim.memory().bonds > 0);
        assert!(sim.use_neighbour_lists());
        sim.validate().unwrap();
        assert_eq!(
            sim.snapshot().bonds,
            on_cells.bonds,
            "{film}: entering lists"
        );
        assert_eq!(sim.memory().bonds, 0, "{film}: the bonds are held twice");
        assert_eq!(sim.bond_count(), on_cells.bonds.len());
        let c0 = sim.counts();
        sim.advance_events(20_000);
        sim.validate().unwrap();
        let c = sim.counts();
        assert!(
            c.bond_formations > c0.bond_formations && c.ruptures > c0.ruptures,
            "{film}: no bond formed and broke on lists: {c:?}"
        );
        let on_lists = sim.snapshot();
        sim.regrid(sweep::sim::CELL_FACTOR);
        assert!(!sim.uses_lists());
        sim.validate().unwrap();
        assert_eq!(
            sim.snapshot().bonds,
            on_lists.bonds,
            "{film}: leaving lists"
        );
        assert!(sim.memory().bonds > 0);
        let e0 = sim.kinetic_energy();
        let r0 = sim.counts().ruptures;
        sim.advance_events(20_000);
        sim.validate().unwrap();
        let lost = e0 - sim.kinetic_energy();
        assert!((lost - (sim.counts().ruptures - r0) as f64).abs() <= 1e-9 * sim.initial_energy());
    }
}

/// A known defect, kept as a test to run by hand (`cargo test --release --test suite --
/// --ignored lists_forced`): a hot thick-film gas put on neighbour lists by hand at t = 0
/// (`use_neighbour_lists`, a measurement knob) goes back to cells at the first look, and about
/// 10^5 events later a pair meets with neither particle holding the event (the checkpoint's
/// prediction check finds it after event 118501, t = 9.06), so the pair overlaps. The lists
/// state reached by the gas itself (bonded fraction above one half) has not shown it.
#[test]
#[ignore = "known defect: a pair event is lost after lists forced on a hot gas"]
fn lists_forced_on_a_hot_gas_keep_every_event() {
    let p = Params {
        film: Film::Thick,
        boundary: sweep::sim::Boundary::Periodic,
        n: 2048,
        phi: 0.05,
        seed: 5,
        ..Params::default()
    };
    let mut sim = Sim::new(&p).unwrap();
    assert!(sim.use_neighbour_lists());
    let mut done = 0;
    while done < 130_000 {
        done += sim.advance_events(100);
        Sim::restore(&sim.checkpoint()).unwrap_or_else(|e| panic!("after {done} events: {e}"));
    }
}

//! One simulation on several threads gives the serial trajectory to the last bit: hot,
//! clustering and listed gases, both films, both boundaries, both queues, restitution below 1,
//! at K = 2 and 4 (oversubscribed on a small machine), and checkpoints that resume across K.

use sweep::sim::{Boundary, Film, Params, Sim};

fn gas(film: Film, boundary: Boundary, n: u32, phi: f64, restitution: f64) -> Params {
    Params {
        film,
        boundary,
        n,
        phi,
        restitution,
        seed: 5,
        ..Params::default()
    }
}

/// What a run leaves: its whole state (checkpoint bytes), its counts and its clock.
fn end(sim: &Sim) -> (Vec<u8>, sweep::sim::EventCounts, u64) {
    (sim.checkpoint(), sim.counts(), sim.now().to_bits())
}

/// Runs `how` on a fresh simulation of `p` at 1, 2 and 4 threads and asserts every bit equal.
/// Returns the steps run ahead and undone, summed over K > 1.
fn same_bits(label: &str, p: &Params, how: impl Fn(&mut Sim)) -> (u64, u64) {
    same_bits_checked(label, p, true, how)
}

/// As [`same_bits`]; with `validate`, the invariants are checked at the end of every run too.
fn same_bits_checked(
    label: &str,
    p: &Params,
    validate: bool,
    how: impl Fn(&mut Sim),
) -> (u64, u64) {
    let mut serial = Sim::new(p).unwrap();
    how(&mut serial);
    let want = end(&serial);
    let (mut ahead, mut undone) = (0, 0);
    for k in [2, 4] {
        let mut sim = Sim::new(p).unwrap();
        sim.set_threads(k);
        how(&mut sim);
        let got = end(&sim);
        assert_eq!(got.1, want.1, "{label}, {k} threads: the counts differ");
        assert_eq!(got.2, want.2, "{label}, {k} threads: the clock differs");
        assert!(got.0 == want.0, "{label}, {k} threads: the state differs");
        if validate {
            sim.validate()
                .unwrap_or_else(|e| panic!("{label}, {k} threads: {e}"));
        }
        let s = sim.parallel_stats();
        ahead += s.ahead;
        undone += s.undone;
    }
    (ahead, undone)
}

#[test]
fn hot_gases_give_the_serial_bits_on_any_number_of_threads() {
    let mut total = (0, 0);
    for film in [Film::Thin, Film::Thick] {
        for boundary in [Boundary::Walls, Boundary::Periodic] {
            let p = gas(film, boundary, 4096, 0.0195, 1.0);
            let label = format!("hot {film} {boundary:?}");
            // Sample times and event budgets both end calls of `advance` mid-run.
            let (a, u) = same_bits(&label, &p, |s| {
                let t0 = s.params().t0_theory();
                for k in 1..=4 {
                    s.advance(0.02 * k as f64 * t0, 60_000);
                }
                s.advance_events(50_000);
            });
            assert!(a > 100_000, "{label}: only {a} steps ran ahead");
            total = (total.0 + a, total.1 + u);
        }
    }
    // The undo path is part of what is checked.
    assert!(total.1 > 0, "no step was ever undone: {total:?}");
}

#[test]
fn the_calendar_queue_and_restitution_below_one_give_the_serial_bits() {
    for film in [Film::Thin, Film::Thick] {
        let p = gas(film, Boundary::Walls, 2048, 0.0195, 0.8);
        let label = format!("calendar {film}, e = 0.8");
        let (a, _) = same_bits(&label, &p, |s| {
            s.use_queue(true);
            s.advance_events(150_000);
        });
        assert!(a > 50_000, "{label}: only {a} steps ran ahead");
    }
}

#[test]
fn clustering_and_listed_gases_give_the_serial_bits() {
    for film in [Film::Thin, Film::Thick] {
        // Dense and small, so that it bonds, clusters and goes onto neighbour lists within the
        // run: the looks at the gas, the lists' sphere exits and bonds broken on lists all come
        // up between the steps run ahead.
        let p = gas(film, Boundary::Walls, 600, 0.1, 1.0);
        let label = format!("clustering {film}");
        same_bits(&label, &p, |s| {
            let t0 = s.params().t0_theory();
            s.advance_to(3.0 * t0);
            assert!(s.bond_count() > 0, "{label}: no bond formed");
        });
        let p = gas(film, Boundary::Periodic, 2048, 0.05, 1.0);
        let label = format!("listed {film}");
        // Not validated: a hot gas put on lists by hand and back on cells at the next look
        // misses a pair event later, on one thread as on several (see
        // `lists_forced_on_a_hot_gas_keep_every_event`, in invariants.rs).
        let (a, _) = same_bits_checked(&label, &p, false, |s| {
            assert!(s.use_neighbour_lists(), "{label}: the box holds no lists");
            s.advance_events(120_000);
            assert!(s.counts().list_exits > 0, "{label}: no sphere exit");
        });
        assert!(a > 10_000, "{label}: only {a} steps ran ahead");
    }
}

#[test]
fn checkpoints_resume_across_thread_counts() {
    let p = gas(Film::Thick, Boundary::Walls, 4096, 0.0195, 1.0);
    let mut straight = Sim::new(&p).unwrap();
    straight.advance_events(200_000);
    for (first, second) in [(4, 1), (1, 4), (2, 2)] {
        let mut a = Sim::new(&p).unwrap();
        a.set_threads(first);
        a.advance_events(100_000);
        let mut b = Sim::restore(&a.checkpoint()).unwrap();
        assert_eq!(b.threads(), 1, "a checkpoint does not keep the threads");
        b.set_threads(second);
        b.advance_events(100_000);
        assert!(
            b.checkpoint() == straight.checkpoint(),
            "{first} then {second} threads: the state differs from one serial run"
        );
    }
}

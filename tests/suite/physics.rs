//! Physics against the paper's closed forms. Early cooling: T0 (1 - t/t0)^2 with the t0 of
//! MODEL.md ("Closed forms"), N = 4096, phi = 1.95 %, walls, seed 1, t0 fitted on T > 5.
//!
//! The tolerances follow from the statistics of this run. Over seeds 1 to 6 (`sweep check
//! --film F --n 4096 --seed S --t-end-t0 0.8 --checks t0`) the ratio t0 / t0_theory is
//! 1.0007 +- 0.0022 (thin) and 1.0187 +- 0.0016 (thick), mean and standard deviation of one
//! seed; the fit's own standard error is 0.0004 to 0.001. Each test allows 4 standard
//! deviations around the expected value:
//! - thin film: the closed form itself, 1 +- 0.009;
//! - thick film: 1.019 +- 0.0065, the closed form plus the systematic excess of the thick film
//!   (a capture at d_c that is reflected and survives dissipates nothing: an independent code
//!   puts it at +2.5 to 4 % in a periodic cube, and walls lower it). A thick film that landed on
//!   the closed form would fail.
//!
//! So an error of t0 of 1 % fails, where a 5 % band let 4 % pass. Takes a few seconds in the
//! optimised test profile.

use sweep::analysis::fit::fit_t0;
use sweep::analysis::schedule::Schedule;
use sweep::sim::{Film, Params, Sim};

fn fitted_t0_ratio(film: Film) -> f64 {
    let p = Params {
        film,
        n: 4096,
        phi: 0.0195,
        seed: 1,
        ..Params::default()
    };
    let t0 = p.t0_theory();
    let mut sim = Sim::new(&p).unwrap();
    let (mut t, mut temp) = (vec![], vec![]);
    for ts in Schedule::default().times(t0, 0.8 * t0) {
        sim.advance_to(ts);
        t.push(ts);
        temp.push(sim.temperature());
    }
    let fit = fit_t0(&t, &temp, p.temperature0, 5.0).unwrap();
    eprintln!(
        "{film} film: t0 fitted {:.2} +- {:.2}, theory {t0:.2}, ratio {:.4}",
        fit.value,
        fit.stderr,
        fit.value / t0
    );
    fit.value / t0
}

#[test]
fn early_cooling_follows_the_closed_form_thin() {
    let r = fitted_t0_ratio(Film::Thin);
    assert!(
        (r - 1.0).abs() < 4.0 * 0.0022,
        "thin film t0 / t0_theory = {r}"
    );
}

#[test]
fn early_cooling_follows_the_closed_form_thick() {
    let r = fitted_t0_ratio(Film::Thick);
    assert!(
        (r - 1.019).abs() < 4.0 * 0.0016,
        "thick film t0 / t0_theory = {r}"
    );
}

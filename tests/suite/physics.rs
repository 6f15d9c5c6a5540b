//! Physics against the paper's closed forms. Early cooling: T0 (1 - t/t0)^2 with MODEL.md's t0.
//! N = 4096, phi = 1.95 %, both models; t0 fitted on T > 5 must lie within 5 % of the closed
//! form. (An independent code finds about +1 % for the thin film and +2.5 to 4 % for the thick
//! film: MODEL.md.) Takes a few seconds in the optimised test profile.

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
    assert!((r - 1.0).abs() < 0.05, "thin film t0 / t0_theory = {r}");
}

#[test]
fn early_cooling_follows_the_closed_form_thick() {
    let r = fitted_t0_ratio(Film::Thick);
    assert!((r - 1.0).abs() < 0.05, "thick film t0 / t0_theory = {r}");
}

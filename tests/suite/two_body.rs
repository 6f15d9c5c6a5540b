//! Hand-computed two-particle cases, one per rule of MODEL.md ("Dynamics").
//! Two particles in a box of side L = (2 pi d^3 / (6 phi))^(1/3); phi = 0.005 gives L = 23.74.

use sweep::sim::{Boundary, Film, Params, Sim};

const D: f64 = 4.0;
const DC: f64 = 1.07 * D;

fn params(film: Film) -> Params {
    Params {
        film,
        n: 2,
        phi: 0.005,
        boundary: Boundary::Periodic,
        ..Params::default()
    }
}

fn box_side(film: Film) -> f64 {
    params(film).geometry().l
}

/// Two particles on the x axis through the box centre, `gap` apart, closing at speed `u`, the
/// second offset by `offset` in y.
fn pair(film: Film, gap: f64, u: f64, offset: f64, bonded: bool) -> Sim {
    let c = box_side(film) / 2.0;
    let r = vec![[c - gap / 2.0, c, c], [c + gap / 2.0, c + offset, c]];
    let v = vec![[u / 2.0, 0.0, 0.0], [-u / 2.0, 0.0, 0.0]];
    let bonds: &[(u32, u32)] = if bonded { &[(0, 1)] } else { &[] };
    Sim::from_state(&params(film), r, v, bonds).unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

#[test]
fn head_on_rupture_with_the_exact_outgoing_speed() {
    // Closing at 2.5 from 10 apart: contact at t = 6 / 2.5 = 2.4 (thin film: the bond forms), then
    // apart at 2.5, at d_c after another 0.28 / 2.5: mu u^2 / 2 = 1.5625 > dE, so it ruptures and
    // leaves at sqrt(2.5^2 - 2 dE / mu) = sqrt(6.25 - 4) = 1.5.
    let mut s = pair(Film::Thin, 10.0, 2.5, 0.0, false);
    let e0 = s.kinetic_energy();
    s.advance_to(2.4 - 1e-9);
    assert_eq!(s.counts().core_collisions, 0);
    s.advance_to(2.4 + 1e-9);
    assert_eq!(
        (
            s.counts().core_collisions,
            s.counts().bond_formations,
            s.bond_count()
        ),
        (1, 1, 1)
    );
    let t_dc = 2.4 + (DC - D) / 2.5;
    s.advance_to(t_dc - 1e-9);
    assert_eq!(s.counts().ruptures, 0);
    s.advance_to(t_dc + 1e-9);
    assert_eq!((s.counts().ruptures, s.bond_count()), (1, 0));
    let v = s.snapshot().v;
    assert!(close(v[0][0], -0.75) && close(v[1][0], 0.75), "{v:?}");
    assert!(close(e0 - s.kinetic_energy(), 1.0));
    s.validate().unwrap();
}

#[test]
fn inward_reflection_when_the_energy_is_short() {
    // Bonded, 4.1 apart, separating at 1.5: mu u^2 / 2 = 0.5625 < dE, so at d_c the pair is
    // reflected, comes back and hits the core.
    let mut s = pair(Film::Thin, 4.1, -1.5, 0.0, true);
    let t_dc = (DC - 4.1) / 1.5;
    s.advance_to(t_dc + 1e-9);
    assert_eq!(
        (
            s.counts().dc_reflections,
            s.counts().ruptures,
            s.bond_count()
        ),
        (1, 0, 1)
    );
    let v = s.snapshot().v;
    assert!(close(v[0][0], 0.75) && close(v[1][0], -0.75), "{v:?}");
    let t_core = t_dc + (DC - D) / 1.5;
    s.advance_to(t_core + 1e-9);
    assert_eq!(s.counts().core_collisions, 1);
    assert_eq!(s.counts().bond_formations, 0, "already bonded");
    assert_eq!(s.kinetic_energy(), 2.0 * 0.5 * 0.75 * 0.75);
}

#[test]
fn thin_film_pass_within_d_c_forms_no_bond() {
    // Offset 4.1 sideways: the centres pass 4.1 apart, inside d_c but never touching.
    let mut s = pair(Film::Thin, 10.0, 2.0, 4.1, false);
    s.advance_to(10.0);
    let c = s.counts();
    assert_eq!(
        (c.pair_events(), c.bond_formations, s.bond_count()),
        (0, 0, 0),
        "{c:?}"
    );
    let v = s.snapshot().v;
    assert_eq!((v[0][0], v[1][0]), (1.0, -1.0));
}

#[test]
fn thick_film_capture_at_d_c() {
    // Same pass in the thick film model: the bond forms where the distance reaches d_c, at
    // x-gap sqrt(d_c^2 - 4.1^2), without a change of velocity.
    let mut s = pair(Film::Thick, 10.0, 2.0, 4.1, false);
    let t_capture = (10.0 - (DC * DC - 4.1 * 4.1).sqrt()) / 2.0;
    s.advance_to(t_capture - 1e-9);
    assert_eq!(s.counts().captures, 0);
    s.advance_to(t_capture + 1e-9);
    let c = s.counts();
    assert_eq!((c.captures, c.bond_formations, s.bond_count()), (1, 1, 1));
    let v = s.snapshot().v;
    assert_eq!((v[0][0], v[1][0]), (1.0, -1.0));
    // On the far side the normal speed 2 * 1.228 / 4.28 is short of 2: reflected, still bonded.
    s.advance_to(t_capture + 2.0 * (DC * DC - 4.1 * 4.1).sqrt() / 2.0 + 1e-9);
    assert_eq!(
        (
            s.counts().dc_reflections,
            s.counts().core_collisions,
            s.bond_count()
        ),
        (1, 0, 1)
    );
    s.validate().unwrap();
}

#[test]
fn wall_bounce() {
    let p = Params {
        boundary: Boundary::Walls,
        ..params(Film::Thin)
    };
    let l = p.geometry().l;
    let r = vec![[5.0, 5.0, l / 2.0], [15.0, 15.0, l / 2.0]];
    let v = vec![[0.0, 0.0, 3.0], [0.0, 0.0, 0.0]];
    let mut s = Sim::from_state(&p, r, v, &[]).unwrap();
    let t_wall = (l - D / 2.0 - l / 2.0) / 3.0;
    s.advance_to(t_wall - 1e-9);
    assert_eq!(s.counts().wall_hits, 0);
    s.advance_to(t_wall + 1.0);
    assert_eq!(s.counts().wall_hits, 1);
    let snap = s.snapshot();
    assert_eq!(snap.v[0], [0.0, 0.0, -3.0]);
    assert!(close(snap.r[0][2], l - D / 2.0 - 3.0));
    // Periodic in x and y, walls in z: the other wall is hit too.
    s.advance_to(t_wall + (l - D) / 3.0 + 1e-9);
    assert_eq!(s.counts().wall_hits, 2);
}

#[test]
fn pair_across_the_periodic_boundary() {
    // At x = 3 and x = L - 3, closing across the face x = 0 at relative speed 2: 6 apart through
    // the boundary, contact after (6 - 4) / 2 = 1.
    let p = params(Film::Thin);
    let l = p.geometry().l;
    let r = vec![[3.0, 10.0, 10.0], [l - 3.0, 10.0, 10.0]];
    let v = vec![[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
    let mut s = Sim::from_state(&p, r, v, &[]).unwrap();
    s.advance_to(1.0 - 1e-9);
    assert_eq!(s.counts().core_collisions, 0);
    s.advance_to(1.0 + 1e-9);
    assert_eq!((s.counts().core_collisions, s.bond_count()), (1, 1));
    let snap = s.snapshot();
    assert_eq!(snap.v[0][0], 1.0);
    assert!(
        close(snap.r[0][0], 2.0 + 1e-9) && close(snap.r[1][0], l - 2.0 - 1e-9),
        "{:?}",
        snap.r
    );
    // The bonded pair separates at 2 > 2 sqrt(dE / mu)... no: mu u^2 / 2 = 1 is not above dE, so it
    // is reflected at d_c, through the boundary again.
    s.advance_to(1.0 + (DC - D) / 2.0 + 1e-9);
    assert_eq!((s.counts().dc_reflections, s.counts().ruptures), (1, 0));
    s.validate().unwrap();
}

#[test]
fn explicit_states_are_checked() {
    let p = params(Film::Thin);
    let overlap = Sim::from_state(
        &p,
        vec![[5.0, 5.0, 5.0], [7.0, 5.0, 5.0]],
        vec![[0.0; 3]; 2],
        &[],
    );
    assert!(overlap.unwrap_err().to_string().contains("overlaps"));
    let far_bond = Sim::from_state(
        &p,
        vec![[5.0, 5.0, 5.0], [15.0, 5.0, 5.0]],
        vec![[0.0; 3]; 2],
        &[(0, 1)],
    );
    assert!(far_bond.unwrap_err().to_string().contains("d_c"));
    let outside = Sim::from_state(
        &p,
        vec![[-1.0, 5.0, 5.0], [15.0, 5.0, 5.0]],
        vec![[0.0; 3]; 2],
        &[],
    );
    assert!(outside.unwrap_err().to_string().contains("outside the box"));
}

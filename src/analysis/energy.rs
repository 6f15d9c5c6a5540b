//! The partition of the kinetic energy (paper, "Partitioning of the energy"): translation of the
//! cluster centres of mass, rotation of the clusters, and what is left (internal motion).
//!
//! Per cluster of mass m (particles of mass 1): E_trans = m V^2 / 2 with 3 degrees of freedom;
//! E_rot = 0 for m = 1, (v1 - v2)_perp^2 / 4 with 2 degrees of freedom for a dimer, and
//! L I^-1 L / 2 with 3 for larger clusters (2 for a collinear one, which cannot spin about its
//! axis); E_int = E - E_trans - E_rot over 3 m - 3 - f_rot degrees of freedom.
//! Temperatures are T = 2 E / f summed over clusters (so T_trans = sum m V^2 / (3 n_cl)).

use super::clusters::Clusters;
use crate::sim::{MASS, Snapshot};

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Partition {
    pub t_trans: f64,
    pub t_rot: f64,
    pub t_int: f64,
    /// Degrees of freedom of each part; they add up to 3 N.
    pub f_trans: u64,
    pub f_rot: u64,
    pub f_int: u64,
}

type M3 = [[f64; 3]; 3];

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// L . I^-1 L for a symmetric positive definite I, by solving I w = L (adjugate / determinant).
fn l_inv_l(i: &M3, l: [f64; 3]) -> Option<f64> {
    let c = |r: usize, s: usize| {
        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
        let (s1, s2) = ((s + 1) % 3, (s + 2) % 3);
        i[r1][s1] * i[r2][s2] - i[r1][s2] * i[r2][s1]
    };
    let det = i[0][0] * c(0, 0) + i[0][1] * c(0, 1) + i[0][2] * c(0, 2);
    let trace = i[0][0] + i[1][1] + i[2][2];
    if !(det > 1e-10 * trace.powi(3)) {
        return None;
    }
    let mut w = [0.0; 3];
    for (r, wr) in w.iter_mut().enumerate() {
        *wr = (0..3).map(|s| c(s, r) * l[s]).sum::<f64>() / det;
    }
    Some(dot(l, w))
}

/// The energy partition of a snapshot over its clusters (positions taken unwrapped).
pub fn partition(s: &Snapshot, c: &Clusters) -> Partition {
    let k = c.mass.len();
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); k];
    for (i, &lab) in c.label.iter().enumerate() {
        members[lab as usize].push(i as u32);
    }
    let (mut e_trans, mut e_rot, mut e_int) = (0.0, 0.0, 0.0);
    let (mut f_rot, mut f_int) = (0u64, 0u64);
    for m in &members {
        let mass = m.len() as f64 * MASS;
        let mut vc = [0.0; 3];
        let mut rc = [0.0; 3];
        let mut e = 0.0;
        for &i in m {
            let (r, v) = (c.unwrapped[i as usize], s.v[i as usize]);
            for a in 0..3 {
                vc[a] += MASS * v[a] / mass;
                rc[a] += MASS * r[a] / mass;
            }
            e += 0.5 * MASS * dot(v, v);
        }
        let et = 0.5 * mass * dot(vc, vc);
        let (er, fr) = match m.len() {
            1 => (0.0, 0),
            2 => {
                let (a, b) = (m[0] as usize, m[1] as usize);
                let d = [0, 1, 2].map(|q| c.unwrapped[b][q] - c.unwrapped[a][q]);
                let dv = [0, 1, 2].map(|q| s.v[b][q] - s.v[a][q]);
                let along = dot(dv, d) / dot(d, d);
                let perp = [0, 1, 2].map(|q| dv[q] - along * d[q]);
                (0.25 * MASS * dot(perp, perp), 2)
            }
            _ => {
                let mut l = [0.0; 3];
                let mut inertia = [[0.0; 3]; 3];
                for &i in m {
                    let r = [0, 1, 2].map(|q| c.unwrapped[i as usize][q] - rc[q]);
                    let v = [0, 1, 2].map(|q| s.v[i as usize][q] - vc[q]);
                    let li = cross(r, v);
                    let r2 = dot(r, r);
                    for a in 0..3 {
                        l[a] += MASS * li[a];
                        for b in 0..3 {
                            inertia[a][b] += MASS * (if a == b { r2 } else { 0.0 } - r[a] * r[b]);
                        }
                    }
                }
                match l_inv_l(&inertia, l) {
                    Some(x) => (0.5 * x, 3),
                    None => {
                        // Collinear: I = I_perp (1 - u u^T); only L perpendicular to u spins it.
                        let i_perp = 0.5 * (inertia[0][0] + inertia[1][1] + inertia[2][2]);
                        (
                            if i_perp > 0.0 {
                                0.5 * dot(l, l) / i_perp
                            } else {
                                0.0
                            },
                            2,
                        )
                    }
                }
            }
        };
        e_trans += et;
        e_rot += er;
        e_int += e - et - er;
        f_rot += fr;
        f_int += 3 * m.len() as u64 - 3 - fr;
    }
    let t = |e: f64, f: u64| if f > 0 { 2.0 * e / f as f64 } else { 0.0 };
    let f_trans = 3 * k as u64;
    Partition {
        t_trans: t(e_trans, f_trans),
        t_rot: t(e_rot, f_rot),
        t_int: t(e_int, f_int),
        f_trans,
        f_rot,
        f_int,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::clusters::clusters;
    use crate::sim::Boundary;

    fn check(r: Vec<[f64; 3]>, v: Vec<[f64; 3]>, bonds: Vec<(u32, u32)>) -> Partition {
        let s = Snapshot {
            t: 0.0,
            l: 100.0,
            boundary: Boundary::Walls,
            r,
            v,
            bonds: bonds.clone(),
        };
        let c = clusters(&s, &bonds);
        let p = partition(&s, &c);
        assert_eq!(p.f_trans + p.f_rot + p.f_int, 3 * s.r.len() as u64);
        p
    }

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() < 1e-12, "{a} != {b}");
    }

    #[test]
    fn dimer_by_hand() {
        // Along x, 4.1 apart. v1 = (1, 0, 0), v2 = (0.2, 0.6, 0): V = (0.6, 0.3, 0),
        // E_trans = 2 V^2 / 2 = 0.45 over 3; dv = (-0.8, 0.6, 0): perp part (0, 0.6, 0),
        // E_rot = 0.36 / 4 = 0.09 over 2; E = (1 + 0.4) / 2 = 0.7, E_int = 0.16 over 1.
        let p = check(
            vec![[10.0, 10.0, 10.0], [14.1, 10.0, 10.0]],
            vec![[1.0, 0.0, 0.0], [0.2, 0.6, 0.0]],
            vec![(0, 1)],
        );
        close(p.t_trans, 2.0 * 0.45 / 3.0);
        close(p.t_rot, 2.0 * 0.09 / 2.0);
        close(p.t_int, 2.0 * 0.16 / 1.0);
        assert_eq!((p.f_trans, p.f_rot, p.f_int), (3, 2, 1));
        // Both velocities across the bond. v1 = (1, 0.2, 0), v2 = (0.2, 0.6, -0.4): V = (0.6,
        // 0.4, -0.2), E_trans = 0.56 over 3; dv = (-0.8, 0.4, -0.4): perp part (0, 0.4, -0.4),
        // E_rot = 0.32 / 4 = 0.08 over 2; E = (1.04 + 0.56) / 2 = 0.8, E_int = 0.16 over 1
        // (the stretch, (-0.8)^2 / 4).
        let p = check(
            vec![[10.0, 10.0, 10.0], [14.1, 10.0, 10.0]],
            vec![[1.0, 0.2, 0.0], [0.2, 0.6, -0.4]],
            vec![(0, 1)],
        );
        close(p.t_trans, 2.0 * 0.56 / 3.0);
        close(p.t_rot, 2.0 * 0.08 / 2.0);
        close(p.t_int, 2.0 * 0.16 / 1.0);
    }

    #[test]
    fn rigid_trimer_has_no_internal_energy() {
        // An equilateral triangle in the xy plane spinning at omega about z through its centre,
        // drifting at u along z.
        let (omega, u, a) = (0.3, 0.5, 4.0);
        let rad = a / 3f64.sqrt();
        let c = [50.0, 50.0, 50.0];
        let mut r = vec![];
        let mut v = vec![];
        for k in 0..3 {
            let phi = std::f64::consts::TAU * k as f64 / 3.0;
            let (x, y) = (rad * phi.cos(), rad * phi.sin());
            r.push([c[0] + x, c[1] + y, c[2]]);
            v.push([-omega * y, omega * x, u]);
        }
        let p = check(r, v, vec![(0, 1), (1, 2), (0, 2)]);
        // E_trans = 3 u^2 / 2 over 3; E_rot = I_z omega^2 / 2 = 3 rad^2 omega^2 / 2 over 3.
        close(p.t_trans, 2.0 * 1.5 * u * u / 3.0);
        close(p.t_rot, 2.0 * 1.5 * rad * rad * omega * omega / 3.0);
        assert!(p.t_int.abs() < 1e-12, "{}", p.t_int);
        assert_eq!((p.f_trans, p.f_rot, p.f_int), (3, 3, 3));
    }

    /// A straight rigid chain of three (collinear: its inertia tensor is singular, so the
    /// rotation is taken about the axes perpendicular to the chain) spinning about z at omega and
    /// drifting at u along z. Along x at -4, 0, 4 from its centre: I_perp = 2 * 16 = 32,
    /// E_rot = I_perp omega^2 / 2 = 1 at omega = 1/4, over 2 degrees of freedom; E_trans =
    /// 3 u^2 / 2 over 3; no internal energy, over the other 4.
    #[test]
    fn a_straight_chain_spins_about_its_two_perpendicular_axes() {
        let (omega, u) = (0.25, 0.5);
        let r = vec![[46.0, 50.0, 50.0], [50.0, 50.0, 50.0], [54.0, 50.0, 50.0]];
        let v = [-4.0, 0.0, 4.0].map(|x| [0.0, omega * x, u]).to_vec();
        let p = check(r, v, vec![(0, 1), (1, 2)]);
        assert_eq!((p.f_trans, p.f_rot, p.f_int), (3, 2, 4));
        close(p.t_trans, 2.0 * 1.5 * u * u / 3.0);
        close(p.t_rot, 2.0 * 1.0 / 2.0);
        assert!(p.t_int.abs() < 1e-12, "{}", p.t_int);
    }

    /// The same straight chain along skew directions, in the x-z plane and out of it: its
    /// inertia tensor is singular only up to rounding, and the guard that parts it from a bent
    /// cluster (det > 1e-10 trace^3) must still see it as straight. Spinning at w, perpendicular
    /// to the chain, about its centre: E_rot = I_perp |w|^2 / 2 = 16 |w|^2 over 2 degrees of
    /// freedom, and nothing internal.
    #[test]
    fn a_straight_chain_along_any_direction_is_straight() {
        let c = [50.0, 50.0, 50.0];
        for k in 0..48 {
            let theta = 0.1 + std::f64::consts::PI * k as f64 / 48.0;
            // Half of them in the x-z plane, the others tilted out of it.
            let tilt: f64 = if k % 2 == 0 { 0.0 } else { 0.3 };
            let u = [
                theta.cos() * tilt.cos(),
                tilt.sin(),
                theta.sin() * tilt.cos(),
            ];
            // Two axes across the chain (u is never along y).
            let a = cross(u, [0.0, 1.0, 0.0]);
            let b = cross(u, a);
            let w = [0, 1, 2].map(|q| 0.03 * a[q] + 0.02 * b[q]);
            let w2 = dot(w, w);
            let r: Vec<[f64; 3]> = [-4.0, 0.0, 4.0]
                .iter()
                .map(|s| [0, 1, 2].map(|q| c[q] + s * u[q]))
                .collect();
            let v: Vec<[f64; 3]> = r
                .iter()
                .map(|p| cross(w, [0, 1, 2].map(|q| p[q] - c[q])))
                .collect();
            let p = check(r, v, vec![(0, 1), (1, 2)]);
            assert_eq!((p.f_rot, p.f_int), (2, 4), "direction {u:?}");
            let e_rot = 16.0 * w2;
            assert!(
                (p.t_rot - e_rot).abs() < 1e-9 * e_rot,
                "direction {u:?}: T_rot {} for {e_rot}",
                p.t_rot
            );
            assert!(p.t_int.abs() < 1e-9 * e_rot, "direction {u:?}: {}", p.t_int);
        }
    }

    /// A rigid bent chain (non-planar, so its inertia tensor has products of inertia) spinning
    /// about an axis along no coordinate axis: all its kinetic energy is rotation.
    #[test]
    fn a_rigid_body_spinning_about_a_skew_axis_is_all_rotation() {
        let w = [0.02, -0.03, 0.04];
        // Links of 4 = d: neighbours touch.
        let shape = [
            [0.0, 0.0, 0.0],
            [4.0, 0.0, 0.0],
            [4.0, 4.0, 0.0],
            [4.0, 4.0, 4.0],
        ];
        let cm = [3.0, 2.0, 1.0];
        let r: Vec<[f64; 3]> = shape
            .iter()
            .map(|p| [50.0 + p[0], 40.0 + p[1], 30.0 + p[2]])
            .collect();
        // v = w x (p - cm), written out.
        let v: Vec<[f64; 3]> = shape
            .iter()
            .map(|p| {
                let o = [p[0] - cm[0], p[1] - cm[1], p[2] - cm[2]];
                [
                    w[1] * o[2] - w[2] * o[1],
                    w[2] * o[0] - w[0] * o[2],
                    w[0] * o[1] - w[1] * o[0],
                ]
            })
            .collect();
        let e: f64 = v
            .iter()
            .map(|x| 0.5 * (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]))
            .sum();
        let p = check(r, v, vec![(0, 1), (1, 2), (2, 3)]);
        assert_eq!((p.f_trans, p.f_rot, p.f_int), (3, 3, 6));
        assert!(p.t_trans.abs() < 1e-12, "{}", p.t_trans);
        assert!(
            (p.t_rot - 2.0 * e / 3.0).abs() < 1e-9 * e,
            "{} against {}",
            p.t_rot,
            2.0 * e / 3.0
        );
        assert!(p.t_int.abs() < 1e-12, "{}", p.t_int);
    }

    #[test]
    fn singles_are_all_translation() {
        let p = check(
            vec![[10.0, 10.0, 10.0], [30.0, 10.0, 10.0]],
            vec![[1.0, 2.0, 2.0], [0.0, 0.0, 0.0]],
            vec![],
        );
        close(p.t_trans, 2.0 * 4.5 / 6.0);
        assert_eq!((p.f_rot, p.f_int, p.t_rot, p.t_int), (0, 0, 0.0, 0.0));
    }
}

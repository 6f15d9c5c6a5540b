//! Clusters of the neighbour graph (MODEL.md, "Observables at a sample").
//!
//! Neighbours are bonded pairs whose relative kinetic energy mu |v_j - v_i|^2 / 2 is below dE
//! (a passing pair that will break is not a neighbour). Clusters are the connected components
//! (union-find, O(N + bonds)); a single particle is a cluster of mass 1. Positions are unwrapped
//! through the neighbour bonds by breadth-first search; a cluster *spans* when two paths to one
//! particle disagree by a box vector on a periodic axis (it wraps around the box).

use crate::sim::{DE, MU, Snapshot};

/// The neighbour graph and its connected components at one sample time.
#[derive(Clone, Debug, PartialEq)]
pub struct Clusters {
    /// Cluster index of every particle; clusters are numbered by their lowest particle.
    pub label: Vec<u32>,
    /// Mass (particle count) of every cluster.
    pub mass: Vec<u32>,
    /// Neighbours of every particle (its coordination number is the length).
    pub coordination: Vec<u32>,
    /// Positions unwrapped through the bonds of each cluster (a spanning cluster is unwrapped along
    /// a spanning tree).
    pub unwrapped: Vec<[f64; 3]>,
    /// Whether each cluster wraps around a periodic axis.
    pub spans: Vec<bool>,
}

/// Neighbour pairs (i < j) of a snapshot.
pub fn neighbour_pairs(s: &Snapshot) -> Vec<(u32, u32)> {
    s.bonds
        .iter()
        .copied()
        .filter(|&(i, j)| {
            let (a, b) = (s.v[i as usize], s.v[j as usize]);
            let dv2: f64 = (0..3).map(|k| (b[k] - a[k]).powi(2)).sum();
            0.5 * MU * dv2 < DE
        })
        .collect()
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[x as usize];
        parent[x as usize] = parent[p as usize];
        x = parent[x as usize];
    }
    x
}

/// Clusters of the neighbour graph given by `pairs` over the particles of `s`.
pub fn clusters(s: &Snapshot, pairs: &[(u32, u32)]) -> Clusters {
    let n = s.r.len();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    for &(i, j) in pairs {
        let (a, b) = (find(&mut parent, i), find(&mut parent, j));
        if a != b {
            // The lower root wins, so labels do not depend on the order of the pairs.
            let (lo, hi) = (a.min(b), a.max(b));
            parent[hi as usize] = lo;
        }
    }
    // Adjacency in compressed form.
    let mut start = vec![0u32; n + 1];
    for &(i, j) in pairs {
        start[i as usize + 1] += 1;
        start[j as usize + 1] += 1;
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut adj = vec![0u32; 2 * pairs.len()];
    for &(i, j) in pairs {
        adj[fill[i as usize] as usize] = j;
        fill[i as usize] += 1;
        adj[fill[j as usize] as usize] = i;
        fill[j as usize] += 1;
    }
    let coordination: Vec<u32> = (0..n).map(|k| start[k + 1] - start[k]).collect();

    let mut label = vec![u32::MAX; n];
    let mut mass = Vec::new();
    let mut spans = Vec::new();
    let mut unwrapped = s.r.clone();
    let mut seen = vec![false; n];
    let mut queue = std::collections::VecDeque::new();
    let l = s.l;
    let periodic = [0, 1, 2].map(|k| s.boundary.periodic(k));
    for root in 0..n {
        if seen[root] {
            continue;
        }
        debug_assert_eq!(find(&mut parent, root as u32), root as u32);
        let id = mass.len() as u32;
        let (mut m, mut wraps) = (0u32, false);
        seen[root] = true;
        queue.push_back(root as u32);
        while let Some(i) = queue.pop_front() {
            label[i as usize] = id;
            m += 1;
            let ui = unwrapped[i as usize];
            for &j in &adj[start[i as usize] as usize..start[i as usize + 1] as usize] {
                // Where j sits next to i along this bond.
                let mut uj = [0.0; 3];
                for k in 0..3 {
                    let mut dx = s.r[j as usize][k] - s.r[i as usize][k];
                    if periodic[k] {
                        dx -= l * (dx / l).round();
                    }
                    uj[k] = ui[k] + dx;
                }
                if !seen[j as usize] {
                    seen[j as usize] = true;
                    unwrapped[j as usize] = uj;
                    queue.push_back(j);
                } else {
                    // A second path to j: it agrees, or it went around the box.
                    let known = unwrapped[j as usize];
                    if (0..3).any(|k| (uj[k] - known[k]).abs() > 0.5 * l) {
                        wraps = true;
                    }
                }
            }
        }
        mass.push(m);
        spans.push(wraps);
    }
    Clusters {
        label,
        mass,
        coordination,
        unwrapped,
        spans,
    }
}

/// Whether each cluster reaches from wall to wall along z: it holds a particle whose surface is
/// within `gap` of the wall at z = 0 and one within `gap` of the wall at z = L (centres range over
/// [d/2, L - d/2]). Every cluster is `false` in a periodic box, which has no walls. A second
/// spanning rule beside the wrap of [`Clusters::spans`], for comparing the two.
pub fn wall_to_wall(s: &Snapshot, c: &Clusters, gap: f64) -> Vec<bool> {
    let mut low = vec![false; c.mass.len()];
    let mut high = vec![false; c.mass.len()];
    if s.boundary.periodic(2) {
        return low;
    }
    let half = crate::sim::D / 2.0;
    for (i, r) in s.r.iter().enumerate() {
        let k = c.label[i] as usize;
        low[k] |= r[2] - half <= gap;
        high[k] |= s.l - half - r[2] <= gap;
    }
    low.iter().zip(&high).map(|(&a, &b)| a && b).collect()
}

/// Whether each cluster, unwrapped through its bonds, is at least as long as the box along a
/// periodic axis: the extent of its particles (centres' range plus one diameter) reaches L, so
/// that it meets its own periodic image, bonded to it or not. A cluster that wraps
/// ([`Clusters::spans`]) does; a fractal one may reach L long before one of its paths closes
/// around the box. A third spanning rule, for comparing the others.
pub fn box_long(s: &Snapshot, c: &Clusters) -> Vec<bool> {
    let k = c.mass.len();
    let mut lo = vec![[f64::INFINITY; 3]; k];
    let mut hi = vec![[f64::NEG_INFINITY; 3]; k];
    for (i, u) in c.unwrapped.iter().enumerate() {
        let m = c.label[i] as usize;
        for a in 0..3 {
            lo[m][a] = lo[m][a].min(u[a]);
            hi[m][a] = hi[m][a].max(u[a]);
        }
    }
    (0..k)
        .map(|m| {
            (0..3).any(|a| s.boundary.periodic(a) && hi[m][a] - lo[m][a] + crate::sim::D >= s.l)
        })
        .collect()
}

/// Summary numbers of a cluster decomposition.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ClusterStats {
    pub n_clusters: usize,
    /// m_bar = sum m^2 N_m / sum m N_m.
    pub mean_mass: f64,
    pub largest_mass: u32,
    pub largest_fraction: f64,
    /// Whether any cluster spans the box.
    pub spanning: bool,
    /// Whether any cluster wraps or is [`box_long`]: the second spanning rule, whose first
    /// sample is `t_c_long`. `None` in the observations of a checkpoint written before it was
    /// recorded.
    #[serde(default)]
    pub box_long: Option<bool>,
    /// Mean neighbours per particle, overall and in the largest cluster.
    pub coordination: f64,
    pub coordination_largest: f64,
    /// (m, N_m) for every mass present, ascending.
    pub mass_distribution: Vec<(u32, u32)>,
    /// Particles with 0, 1, 2, ... neighbours.
    pub coordination_histogram: Vec<u32>,
}

impl Clusters {
    /// The summary numbers of this decomposition of `s`.
    pub fn stats(&self, s: &Snapshot) -> ClusterStats {
        let n = self.label.len();
        let mut dist = std::collections::BTreeMap::new();
        for &m in &self.mass {
            *dist.entry(m).or_insert(0u32) += 1;
        }
        let (mut s1, mut s2) = (0.0, 0.0);
        for (&m, &c) in &dist {
            s1 += m as f64 * c as f64;
            s2 += (m as f64).powi(2) * c as f64;
        }
        // Ties go to the lowest-numbered cluster.
        let largest = (0..self.mass.len())
            .max_by_key(|&c| (self.mass[c], std::cmp::Reverse(c)))
            .unwrap_or(0);
        let largest_mass = self.mass.get(largest).copied().unwrap_or(0);
        let (mut z_all, mut z_big) = (0u64, 0u64);
        let mut hist = Vec::new();
        for (i, &z) in self.coordination.iter().enumerate() {
            z_all += z as u64;
            if self.label[i] == largest as u32 {
                z_big += z as u64;
            }
            if hist.len() <= z as usize {
                hist.resize(z as usize + 1, 0);
            }
            hist[z as usize] += 1;
        }
        let spanning = self.spans.iter().any(|&w| w);
        ClusterStats {
            n_clusters: self.mass.len(),
            mean_mass: if s1 > 0.0 { s2 / s1 } else { 0.0 },
            largest_mass,
            largest_fraction: largest_mass as f64 / n.max(1) as f64,
            spanning,
            box_long: Some(spanning || box_long(s, self).iter().any(|&b| b)),
            coordination: z_all as f64 / n.max(1) as f64,
            coordination_largest: z_big as f64 / largest_mass.max(1) as f64,
            mass_distribution: dist.into_iter().collect(),
            coordination_histogram: hist,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Boundary;

    /// A snapshot of particles at rest, with the given bonds.
    fn snap(l: f64, r: Vec<[f64; 3]>, bonds: Vec<(u32, u32)>) -> Snapshot {
        let n = r.len();
        Snapshot {
            t: 0.0,
            l,
            boundary: Boundary::Walls,
            r,
            v: vec![[0.0; 3]; n],
            bonds,
        }
    }

    fn chain(l: f64, count: u32, step: f64, x0: f64) -> Snapshot {
        let r = (0..count)
            .map(|k| [(x0 + k as f64 * step).rem_euclid(l), 10.0, 10.0])
            .collect();
        snap(l, r, (0..count - 1).map(|k| (k, k + 1)).collect())
    }

    #[test]
    fn a_chain_across_the_boundary_unwraps_and_does_not_span() {
        let s = chain(100.0, 10, 4.1, 80.0);
        let c = clusters(&s, &neighbour_pairs(&s));
        assert_eq!(c.mass, vec![10]);
        assert_eq!(c.spans, vec![false]);
        for k in 0..10 {
            assert!(
                (c.unwrapped[k][0] - (80.0 + k as f64 * 4.1)).abs() < 1e-9,
                "{:?}",
                c.unwrapped[k]
            );
        }
        let st = c.stats(&s);
        assert_eq!(
            (st.n_clusters, st.largest_mass, st.spanning),
            (1, 10, false)
        );
        assert!((st.coordination - 1.8).abs() < 1e-12);
        assert_eq!(st.coordination_histogram, vec![0, 2, 8]);
    }

    /// A column of 12 bonded particles 4 apart (d = 4) in a box of side 50 reaches from z = 2
    /// to z = 46: the low wall touched, the high one 2 away (surface at 48). A gap of 2 makes
    /// it wall to wall, a gap below 2 does not; a single far from both walls never is, and in
    /// a periodic box nothing is.
    #[test]
    fn a_column_from_wall_to_wall_is_found_by_its_gap() {
        let mut r: Vec<[f64; 3]> = (0..12)
            .map(|k| [10.0, 10.0, 2.0 + 4.0 * k as f64])
            .collect();
        r.push([30.0, 30.0, 25.0]);
        let bonds = (0..11).map(|k| (k, k + 1)).collect();
        let mut s = snap(50.0, r, bonds);
        let c = clusters(&s, &neighbour_pairs(&s));
        assert_eq!(c.mass, vec![12, 1]);
        assert_eq!(wall_to_wall(&s, &c, 2.0), vec![true, false]);
        assert_eq!(wall_to_wall(&s, &c, 1.999), vec![false, false]);
        assert_eq!(c.spans, vec![false, false]);
        s.boundary = crate::sim::Boundary::Periodic;
        assert_eq!(wall_to_wall(&s, &c, 2.0), vec![false, false]);
    }

    /// A chain along x of 25 links of 4 in a box of side 100 unwraps to 96 + d = 100 long: it
    /// is box-long without wrapping; one link fewer is not. Along z, between walls, length does
    /// not count.
    #[test]
    fn a_chain_as_long_as_the_box_is_box_long_without_wrapping() {
        let s = chain(100.0, 25, 4.0, 50.0);
        let c = clusters(&s, &neighbour_pairs(&s));
        assert_eq!(
            (c.spans.clone(), box_long(&s, &c)),
            (vec![false], vec![true])
        );
        let st = c.stats(&s);
        assert_eq!((st.spanning, st.box_long), (false, Some(true)));
        let s = chain(100.0, 24, 4.0, 50.0);
        let c = clusters(&s, &neighbour_pairs(&s));
        assert_eq!(box_long(&s, &c), vec![false]);
        assert_eq!(c.stats(&s).box_long, Some(false));
        let r = (0..25)
            .map(|k| [10.0, 10.0, 2.0 + 4.0 * k as f64])
            .collect();
        let s = snap(100.0, r, (0..24).map(|k| (k, k + 1)).collect());
        let c = clusters(&s, &neighbour_pairs(&s));
        assert_eq!(box_long(&s, &c), vec![false]);
    }

    /// Three particles bonded to a fourth of higher index: the centre is the second of each
    /// pair, so its neighbours fill its adjacency one after the other. One cluster of 4.
    #[test]
    fn a_star_bonded_to_its_highest_index_is_one_cluster() {
        let r = vec![
            [46.0, 50.0, 50.0],
            [54.0, 50.0, 50.0],
            [50.0, 54.0, 50.0],
            [50.0, 50.0, 50.0],
        ];
        let pairs = [(0, 3), (1, 3), (2, 3)];
        let c = clusters(&snap(100.0, r.clone(), pairs.to_vec()), &pairs);
        assert_eq!(c.mass, vec![4]);
        assert_eq!(c.label, vec![0; 4]);
        assert_eq!(c.coordination, vec![1, 1, 1, 3]);
        assert_eq!(c.unwrapped, r);
    }

    #[test]
    fn a_chain_that_wraps_around_spans() {
        // 25 links of 4 close a ring around a box of side 100.
        let mut s = chain(100.0, 25, 4.0, 0.0);
        s.bonds.push((0, 24));
        let c = clusters(&s, &neighbour_pairs(&s));
        assert_eq!(c.spans, vec![true]);
        let st = c.stats(&s);
        // A wrapping cluster counts as box-long, whatever its extent: t_c_long <= t_c.
        assert_eq!((st.spanning, st.box_long), (true, Some(true)));
    }

    #[test]
    fn masses_mean_mass_and_passing_pairs() {
        // A trimer, a dimer whose partners fly apart fast (not neighbours), and a single.
        let r = vec![
            [10.0, 10.0, 10.0],
            [14.0, 10.0, 10.0],
            [18.0, 10.0, 10.0],
            [40.0, 10.0, 10.0],
            [44.0, 10.0, 10.0],
            [70.0, 10.0, 10.0],
        ];
        let mut s = snap(100.0, r, vec![(0, 1), (1, 2), (3, 4)]);
        s.v[4] = [3.0, 0.0, 0.0]; // mu v^2 / 2 = 2.25 > dE
        let c = clusters(&s, &neighbour_pairs(&s));
        assert_eq!(c.mass, vec![3, 1, 1, 1]);
        let st = c.stats(&s);
        assert_eq!(st.mass_distribution, vec![(1, 3), (3, 1)]);
        assert!((st.mean_mass - 12.0 / 6.0).abs() < 1e-12);
        assert!((st.largest_fraction - 0.5).abs() < 1e-12);
        assert!((st.coordination_largest - 4.0 / 3.0).abs() < 1e-12);
    }

    /// A bonded pair is a neighbour pair while its relative kinetic energy mu |dv|^2 / 2 (mu =
    /// 1/2, so |dv|^2 / 4) is below dE = 1: |dv| = 1.9 gives 0.9025 (kept), 2 exactly 1 (not
    /// below: dropped), 2.1 gives 1.1025 (dropped). Only the relative velocity counts: a pair
    /// moving together at speed 5 is kept.
    #[test]
    fn a_bonded_pair_is_a_neighbour_pair_below_de_of_relative_kinetic_energy() {
        let r = (0..8)
            .map(|k| [10.0 + 4.0 * k as f64, 10.0, 10.0])
            .collect();
        let mut s = snap(100.0, r, vec![(0, 1), (2, 3), (4, 5), (6, 7)]);
        s.v[1] = [1.9, 0.0, 0.0];
        s.v[3] = [0.0, 2.0, 0.0];
        s.v[5] = [0.0, 0.0, -2.1];
        s.v[6] = [5.0, 0.0, 0.0];
        s.v[7] = [5.0, 0.0, 0.0];
        assert_eq!(neighbour_pairs(&s), vec![(0, 1), (6, 7)]);
    }
}

/// Radius of gyration sqrt(<|r - r_cm|^2>) of every cluster, from the unwrapped positions.
pub fn radii_of_gyration(c: &Clusters) -> Vec<f64> {
    let k = c.mass.len();
    let mut sum = vec![[0.0f64; 3]; k];
    let mut sum2 = vec![0.0f64; k];
    for (i, &lab) in c.label.iter().enumerate() {
        let r = c.unwrapped[i];
        for a in 0..3 {
            sum[lab as usize][a] += r[a];
        }
        sum2[lab as usize] += r.iter().map(|x| x * x).sum::<f64>();
    }
    (0..k)
        .map(|q| {
            let m = c.mass[q] as f64;
            let cm2: f64 = sum[q].iter().map(|s| (s / m).powi(2)).sum();
            (sum2[q] / m - cm2).max(0.0).sqrt()
        })
        .collect()
}

#[cfg(test)]
mod gyration_tests {
    use super::*;
    use crate::analysis::fit::fit_fractal_dimension;
    use crate::sim::Boundary;

    fn snap_at_rest(r: Vec<[f64; 3]>, bonds: Vec<(u32, u32)>) -> Snapshot {
        let n = r.len();
        Snapshot {
            t: 0.0,
            l: 1000.0,
            boundary: Boundary::Walls,
            r,
            v: vec![[0.0; 3]; n],
            bonds,
        }
    }

    /// Sub-clusters of growing size cut from one structure: (mass, r_g) pairs for the D_f fit.
    fn growing(points: &[[f64; 3]], order: &[usize], bond_len: f64) -> Vec<(u32, f64)> {
        let mut out = vec![];
        for m in [8usize, 16, 32, 64, 128, 256, 512] {
            if m > order.len() {
                break;
            }
            let r: Vec<[f64; 3]> = order[..m].iter().map(|&k| points[k]).collect();
            let mut bonds = vec![];
            for i in 0..m {
                for j in i + 1..m {
                    let d2: f64 = (0..3).map(|a| (r[i][a] - r[j][a]).powi(2)).sum();
                    if d2 <= (bond_len * 1.01).powi(2) {
                        bonds.push((i as u32, j as u32));
                    }
                }
            }
            let s = snap_at_rest(r, bonds.clone());
            let c = clusters(&s, &bonds);
            assert_eq!(c.mass.len(), 1, "a connected piece");
            out.push((m as u32, radii_of_gyration(&c)[0]));
        }
        out
    }

    fn by_distance(points: &[[f64; 3]], centre: [f64; 3]) -> Vec<usize> {
        let mut order: Vec<usize> = (0..points.len()).collect();
        let d = |k: usize| {
            (0..3)
                .map(|a| (points[k][a] - centre[a]).powi(2))
                .sum::<f64>()
        };
        order.sort_by(|&a, &b| d(a).total_cmp(&d(b)));
        order
    }

    /// r_g about the cluster's own centre, whatever its place in the box: a dimer of length 4
    /// has r_g = 2, a square of side 4 has 2 sqrt(2), a single particle 0.
    #[test]
    fn radii_of_gyration_by_hand() {
        let at = |x: f64, y: f64| [300.0 + x, 200.0 + y, 100.0];
        let r = vec![
            at(0.0, 0.0),
            at(4.0, 0.0),
            at(50.0, 50.0),
            at(54.0, 50.0),
            at(54.0, 54.0),
            at(50.0, 54.0),
            at(-80.0, 0.0),
        ];
        let bonds = vec![(0, 1), (2, 3), (3, 4), (4, 5), (2, 5)];
        let s = snap_at_rest(r, bonds.clone());
        let c = clusters(&s, &bonds);
        let mut got: Vec<(u32, f64)> = c.mass.iter().copied().zip(radii_of_gyration(&c)).collect();
        got.sort_by_key(|g| g.0);
        assert_eq!(got.len(), 3);
        assert_eq!(got[0], (1, 0.0));
        assert_eq!(got[1].0, 2);
        assert!((got[1].1 - 2.0).abs() < 1e-9, "{got:?}");
        assert_eq!(got[2].0, 4);
        assert!((got[2].1 - 2.0 * 2f64.sqrt()).abs() < 1e-9, "{got:?}");
    }

    /// An empty gas has no clusters and a mean mass of 0, not NaN.
    #[test]
    fn the_statistics_of_an_empty_gas() {
        let s = snap_at_rest(vec![], vec![]);
        let st = clusters(&s, &[]).stats(&s);
        assert_eq!((st.n_clusters, st.largest_mass), (0, 0));
        assert_eq!(st.mean_mass, 0.0);
        assert_eq!(st.coordination, 0.0);
    }

    #[test]
    fn chain_sheet_and_ball_have_dimensions_one_two_three() {
        let dd = 4.0;
        // A straight chain, grown from one end.
        let chain: Vec<[f64; 3]> = (0..512).map(|k| [k as f64 * dd, 0.0, 0.0]).collect();
        let f1 =
            fit_fractal_dimension(&growing(&chain, &(0..512).collect::<Vec<_>>(), dd), 2).unwrap();
        // A flat triangular sheet, grown as discs.
        let mut sheet = vec![];
        for a in -20i32..=20 {
            for b in -20i32..=20 {
                sheet.push([
                    dd * (a as f64 + 0.5 * b as f64),
                    dd * 3f64.sqrt() / 2.0 * b as f64,
                    0.0,
                ]);
            }
        }
        let f2 =
            fit_fractal_dimension(&growing(&sheet, &by_distance(&sheet, [0.0; 3]), dd), 2).unwrap();
        // A compact FCC ball, grown as balls.
        let mut fcc = vec![];
        let a0 = dd * 2f64.sqrt();
        for x in -6i32..=6 {
            for y in -6i32..=6 {
                for z in -6i32..=6 {
                    for o in [
                        [0.0, 0.0, 0.0],
                        [0.5, 0.5, 0.0],
                        [0.5, 0.0, 0.5],
                        [0.0, 0.5, 0.5],
                    ] {
                        fcc.push([
                            a0 * (x as f64 + o[0]),
                            a0 * (y as f64 + o[1]),
                            a0 * (z as f64 + o[2]),
                        ]);
                    }
                }
            }
        }
        let f3 =
            fit_fractal_dimension(&growing(&fcc, &by_distance(&fcc, [0.0; 3]), dd), 2).unwrap();
        assert!((f1.value - 1.0).abs() < 0.05, "chain {f1:?}");
        assert!((f2.value - 2.0).abs() < 0.1, "sheet {f2:?}");
        assert!((f3.value - 3.0).abs() < 0.15, "fcc {f3:?}");
    }
}

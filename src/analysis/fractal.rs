//! Fractal structure of the largest cluster: box counting on particle centres, and partial
//! clusters grown by breadth-first search (MODEL.md, "Observables at a sample").

use super::clusters::Clusters;
use super::fit::{Fit, FitError, line};
use rand::{RngExt, SeedableRng};

/// N_box(L_box): boxes of side L_box needed to cover the points, for geometric box sides from
/// `l_min` to `l_max` (`per_factor_two` sizes per doubling).
pub fn box_counts(
    points: &[[f64; 3]],
    l_min: f64,
    l_max: f64,
    per_factor_two: u32,
) -> Vec<(f64, u64)> {
    let mut out = vec![];
    if points.is_empty() || !(l_min > 0.0 && l_max >= l_min) {
        return out;
    }
    let lo = [0, 1, 2].map(|a| points.iter().map(|p| p[a]).fold(f64::INFINITY, f64::min));
    // Box coordinates packed 21 bits per axis into one integer. Sides come in `per_factor_two`
    // phases of doubling sizes; within a phase the boxes nest (floor(x / 2s) = floor(floor(x / s) / 2)
    // for x >= 0), so each coarser level is made from the deduplicated keys of the finer one.
    const FIELD: u64 = (1 << 21) - 1;
    let halve =
        |k: u64| ((k & FIELD) >> 1) | (((k >> 21) & FIELD) >> 1) << 21 | ((k >> 42) >> 1) << 42;
    for q in 0..per_factor_two {
        let mut side = l_min * 2f64.powf(q as f64 / per_factor_two as f64);
        if side > l_max * (1.0 + 1e-12) {
            break;
        }
        let mut keys: Vec<u64> = points
            .iter()
            .map(|p| {
                let c = [0, 1, 2].map(|a| (((p[a] - lo[a]) / side).floor() as u64).min(FIELD));
                c[0] | c[1] << 21 | c[2] << 42
            })
            .collect();
        loop {
            keys.sort_unstable();
            keys.dedup();
            out.push((side, keys.len() as u64));
            side *= 2.0;
            if side > l_max * (1.0 + 1e-12) {
                break;
            }
            for k in keys.iter_mut() {
                *k = halve(*k);
            }
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Fits log N_box against log L_box with two straight segments meeting at a crossover L_co
/// (the breakpoint with the least squared residual, each segment with at least 3 points).
/// Returns (D_f below the crossover, the slope magnitude above it, L_co).
pub fn fit_box_counting(counts: &[(f64, u64)]) -> Result<(Fit, Fit, f64), FitError> {
    let pts: Vec<(f64, f64)> = counts
        .iter()
        .filter(|c| c.1 > 1)
        .map(|&(l, n)| (l.ln(), (n as f64).ln()))
        .collect();
    if pts.len() < 6 {
        return Err(FitError::TooFewPoints {
            got: pts.len(),
            need: 6,
        });
    }
    let seg = |p: &[(f64, f64)]| {
        let (x, y): (Vec<f64>, Vec<f64>) = p.iter().copied().unzip();
        let l = line(&x, &y);
        (l.slope, l.slope_stderr, l.ss, l.rms)
    };
    let mut best: Option<(f64, usize)> = None;
    for k in 3..=pts.len() - 3 {
        let total = seg(&pts[..k]).2 + seg(&pts[k..]).2;
        if best.is_none_or(|b| total < b.0) {
            best = Some((total, k));
        }
    }
    let (_, k) = best.expect("at least one breakpoint");
    let (b1, se1, _, rms1) = seg(&pts[..k]);
    let (b2, se2, _, rms2) = seg(&pts[k..]);
    let l_co = (0.5 * (pts[k - 1].0 + pts[k].0)).exp();
    let below = Fit {
        value: -b1,
        stderr: se1,
        window: (pts[0].0.exp(), pts[k - 1].0.exp()),
        points: k,
        rms: rms1,
    };
    let above = Fit {
        value: -b2,
        stderr: se2,
        window: (pts[k].0.exp(), pts[pts.len() - 1].0.exp()),
        points: pts.len() - k,
        rms: rms2,
    };
    Ok((below, above, l_co))
}

/// Partial clusters of cluster `which`: from `starts` random members (seeded), grow by
/// breadth-first search through neighbours, and record after each layer the mass m(i) and
/// radius of gyration r_g(i) (unwrapped positions). Returns, per layer i, the averages over the
/// starts still growing at that layer: (layer, mean m, mean r_g, starts averaged).
pub fn partial_clusters(
    c: &Clusters,
    adjacency: &[Vec<u32>],
    which: u32,
    starts: usize,
    seed: u64,
) -> Vec<(u32, f64, f64, u32)> {
    let members: Vec<u32> = (0..c.label.len() as u32)
        .filter(|&i| c.label[i as usize] == which)
        .collect();
    if members.is_empty() {
        return vec![];
    }
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut sums: Vec<(f64, f64, u32)> = vec![];
    let mut mark = vec![u32::MAX; c.label.len()];
    for s in 0..starts as u32 {
        let start = members[rng.random_range(0..members.len())];
        let mut layer = vec![start];
        mark[start as usize] = s;
        let (mut m, mut sum, mut sum2) = (0.0f64, [0.0f64; 3], 0.0f64);
        let mut depth = 0usize;
        while !layer.is_empty() {
            for &i in &layer {
                let r = c.unwrapped[i as usize];
                m += 1.0;
                for a in 0..3 {
                    sum[a] += r[a];
                }
                sum2 += r.iter().map(|x| x * x).sum::<f64>();
            }
            let rg = (sum2 / m - sum.iter().map(|x| (x / m).powi(2)).sum::<f64>())
                .max(0.0)
                .sqrt();
            if sums.len() <= depth {
                sums.push((0.0, 0.0, 0));
            }
            sums[depth].0 += m;
            sums[depth].1 += rg;
            sums[depth].2 += 1;
            let mut next = vec![];
            for &i in &layer {
                for &j in &adjacency[i as usize] {
                    if mark[j as usize] != s {
                        mark[j as usize] = s;
                        next.push(j);
                    }
                }
            }
            layer = next;
            depth += 1;
        }
    }
    sums.iter()
        .enumerate()
        .map(|(k, &(m, rg, n))| (k as u32, m / n as f64, rg / n as f64, n))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_counting_of_a_sheet_and_a_ball() {
        let dd = 4.0;
        // A 200 x 200 square sheet of spacing 4: dimension 2 from the spacing up to its size,
        // then one box; a 40^3 cubic block: dimension 3.
        let sheet: Vec<[f64; 3]> = (0..200 * 200)
            .map(|k| [dd * (k % 200) as f64, dd * (k / 200) as f64, 0.0])
            .collect();
        let counts = box_counts(&sheet, dd, 200.0 * dd, 2);
        let (below, _, _) = fit_box_counting(&counts).unwrap();
        assert!((below.value - 2.0).abs() < 0.1, "{below:?}");
        let block: Vec<[f64; 3]> = (0..40 * 40 * 40)
            .map(|k| {
                [
                    dd * (k % 40) as f64,
                    dd * ((k / 40) % 40) as f64,
                    dd * (k / 1600) as f64,
                ]
            })
            .collect();
        let (below, _, _) = fit_box_counting(&box_counts(&block, dd, 40.0 * dd, 2)).unwrap();
        assert!((below.value - 3.0).abs() < 0.15, "{below:?}");
        // A line: dimension 1.
        let line: Vec<[f64; 3]> = (0..4000).map(|k| [dd * k as f64, 0.0, 0.0]).collect();
        let (below, _, _) = fit_box_counting(&box_counts(&line, dd, 4000.0 * dd, 2)).unwrap();
        assert!((below.value - 1.0).abs() < 0.05, "{below:?}");
    }

    /// Eight points on a line at x = 10, 11, ..., 17, box sides from 1 to 7.5 with two per
    /// doubling: 1, 2, 4 and sqrt 2, 2 sqrt 2, 4 sqrt 2 (8 and 8 sqrt 2 exceed 7.5). Counted by
    /// hand from x - 10 = 0..7: side 1 gives 8 boxes, sqrt 2 (floors 0 0 1 2 2 3 4 4) 5, 2 gives
    /// 4, 2 sqrt 2 (0 0 0 1 1 1 2 2) 3, 4 gives 2 and 4 sqrt 2 (0 0 0 0 0 0 1 1) 2.
    #[test]
    fn box_counts_by_hand() {
        let pts: Vec<[f64; 3]> = (10..18).map(|x| [x as f64, 3.0, -2.0]).collect();
        let r2 = 2f64.sqrt();
        let got = box_counts(&pts, 1.0, 7.5, 2);
        let want = [
            (1.0, 8),
            (r2, 5),
            (2.0, 4),
            (2.0 * r2, 3),
            (4.0, 2),
            (4.0 * r2, 2),
        ];
        assert_eq!(got.len(), want.len(), "{got:?}");
        for ((s, n), (ws, wn)) in got.iter().zip(want) {
            assert!((s - ws).abs() < 1e-12 && *n == wn, "{got:?}");
        }
        // A maximum side that is one of the sides is included; nothing for an empty set or
        // impossible sides.
        assert_eq!(box_counts(&pts, 1.0, 8.0, 1).last(), Some(&(8.0, 1)));
        assert_eq!(box_counts(&pts, 2.0, 2.0, 1), vec![(2.0, 4)]);
        // A phase whose first side is already past the maximum adds nothing.
        assert_eq!(box_counts(&pts, 1.0, 1.2, 2), vec![(1.0, 8)]);
        assert!(box_counts(&[], 1.0, 8.0, 2).is_empty());
        assert!(box_counts(&pts, 0.0, 8.0, 2).is_empty());
        assert!(box_counts(&pts, 4.0, 2.0, 2).is_empty());
    }

    /// Exact power laws: N = 2^20 / L^2 for L = 1 .. 8 and N = 2^17 / L for L = 16 .. 128, and
    /// a count of 1 at L = 256 (a single box is left out). The crossover is at the geometric
    /// mean of 8 and 16, each segment has 4 points and its own window, and the slopes are 2
    /// and 1 exactly.
    #[test]
    fn a_crossover_by_hand() {
        let mut counts: Vec<(f64, u64)> = (0..4)
            .map(|k| ((1u64 << k) as f64, 1u64 << (20 - 2 * k)))
            .collect();
        counts.extend((4..8).map(|k| ((1u64 << k) as f64, 1u64 << (17 - k))));
        counts.push((256.0, 1));
        let (below, above, l_co) = fit_box_counting(&counts).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
        assert!(
            close(below.value, 2.0) && close(above.value, 1.0),
            "{below:?} {above:?}"
        );
        assert!(close(l_co, 128f64.sqrt()), "{l_co}");
        assert_eq!((below.points, above.points), (4, 4));
        assert!(
            close(below.window.0, 1.0) && close(below.window.1, 8.0),
            "{below:?}"
        );
        assert!(
            close(above.window.0, 16.0) && close(above.window.1, 128.0),
            "{above:?}"
        );
        assert!(below.rms < 1e-9 && above.rms < 1e-9);
        // Six points are the fewest (three a segment), five are too few.
        assert!(fit_box_counting(&counts[1..7]).is_ok());
        assert!(matches!(
            fit_box_counting(&counts[2..7]),
            Err(FitError::TooFewPoints { got: 5, need: 6 })
        ));
    }

    #[test]
    fn nested_counting_equals_direct_counting() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
        let pts: Vec<[f64; 3]> = (0..5000)
            .map(|_| [0, 1, 2].map(|_| rng.random::<f64>() * 300.0))
            .collect();
        let lo = [0, 1, 2].map(|a| pts.iter().map(|p| p[a]).fold(f64::INFINITY, f64::min));
        for (side, n) in box_counts(&pts, 2.0, 300.0, 4) {
            let mut direct: Vec<[i64; 3]> = pts
                .iter()
                .map(|p| [0, 1, 2].map(|a| ((p[a] - lo[a]) / side).floor() as i64))
                .collect();
            direct.sort_unstable();
            direct.dedup();
            assert_eq!(n, direct.len() as u64, "side {side}");
        }
    }

    #[test]
    fn crossover_between_two_regimes() {
        // Synthetic counts: slope -2 up to L = 64, slope -3 beyond.
        let counts: Vec<(f64, u64)> = (0..14)
            .map(|k| {
                let l = 4.0 * 2f64.powf(k as f64 / 2.0);
                let n = if l <= 64.0 {
                    1e9 * l.powi(-2)
                } else {
                    1e9 * 64f64.powi(-2) * (l / 64.0).powi(-3)
                };
                (l, n.round() as u64)
            })
            .collect();
        let (below, above, l_co) = fit_box_counting(&counts).unwrap();
        assert!(
            (below.value - 2.0).abs() < 0.01 && (above.value - 3.0).abs() < 0.01,
            "{below:?} {above:?}"
        );
        assert!(l_co > 45.0 && l_co < 91.0, "{l_co}");
    }

    /// The partial clusters of `n` particles bonded in a chain (or, with `ring`, closed into a
    /// ring) of spacing 4, at rest: (layer, mean m, mean r_g, starts).
    fn chain_layers(n: u32, ring: bool) -> Vec<(u32, f64, f64, u32)> {
        use crate::analysis::clusters::clusters;
        use crate::sim::{Boundary, Snapshot};
        let radius = 4.0 / (2.0 * (std::f64::consts::PI / n as f64).sin());
        let r: Vec<[f64; 3]> = (0..n)
            .map(|k| {
                if ring {
                    let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                    [500.0 + radius * a.cos(), 500.0 + radius * a.sin(), 500.0]
                } else {
                    [4.0 * k as f64, 0.0, 0.0]
                }
            })
            .collect();
        let mut bonds: Vec<(u32, u32)> = (0..n - 1).map(|k| (k, k + 1)).collect();
        if ring {
            bonds.insert(0, (0, n - 1));
        }
        let s = Snapshot {
            t: 0.0,
            l: 1000.0,
            boundary: Boundary::Walls,
            r,
            v: vec![[0.0; 3]; n as usize],
            bonds: bonds.clone(),
        };
        let c = clusters(&s, &bonds);
        let mut adj = vec![vec![]; n as usize];
        for &(i, j) in &bonds {
            adj[i as usize].push(j);
            adj[j as usize].push(i);
        }
        partial_clusters(&c, &adj, 0, 100, 9)
    }

    /// On a ring every start sees the same: layer k is an arc of exactly 2k + 1 particles
    /// (linear growth, D_f = 1) whose r_g is that of 2k + 1 points on a circle.
    #[test]
    fn partial_clusters_of_a_ring_grow_linearly_with_the_arc_radius() {
        let n = 101u32;
        let layers = chain_layers(n, true);
        assert_eq!(layers.len(), 51, "layers 0 to 50 cover the ring");
        let theta = 2.0 * std::f64::consts::PI / n as f64;
        let radius = 4.0 / (2.0 * (theta / 2.0).sin());
        for &(k, m, rg, starts) in &layers {
            assert_eq!(starts, 100);
            let want_m = (2 * k + 1).min(n);
            assert_eq!(m, want_m as f64, "layer {k}");
            // |centroid| of the arc: R sin(m theta / 2) / (m sin(theta / 2)).
            let c = radius * (want_m as f64 * theta / 2.0).sin()
                / (want_m as f64 * (theta / 2.0).sin());
            let want_rg = (radius * radius - c * c).max(0.0).sqrt();
            assert!(
                (rg - want_rg).abs() < 1e-9 * radius,
                "layer {k}: {rg} against {want_rg}"
            );
        }
        // Short arcs are nearly straight: r_g of m points of spacing 4 is 4 sqrt((m^2 - 1) / 12).
        let (_, m, rg, _) = layers[5];
        assert!((rg / (4.0 * ((m * m - 1.0) / 12.0).sqrt()) - 1.0).abs() < 0.01);
    }

    /// On an open chain a layer adds 2 particles, or 1 once an end is reached: while every start
    /// still grows, m lies between k + 1 and 2k + 1, grows by 1 to 2 a layer, and is close to
    /// 2k + 1 while few starts have met an end. (Past that the mean is over the starts that
    /// still grow, and can fall.)
    #[test]
    fn partial_clusters_of_a_chain_grow_linearly() {
        let layers = chain_layers(101, false);
        assert_eq!(layers[0], (0, 1.0, 0.0, 100));
        let all: Vec<_> = layers.iter().filter(|l| l.3 == 100).collect();
        assert!(
            all.len() >= 40,
            "a start is at most 100 from its far end: {}",
            all.len()
        );
        for w in all.windows(2) {
            let grow = w[1].1 - w[0].1;
            assert!((1.0..=2.0).contains(&grow), "{w:?}");
        }
        for &&(k, m, _, _) in &all {
            assert!(
                m >= (k + 1) as f64 && m <= (2 * k + 1) as f64,
                "layer {k}: m = {m}"
            );
        }
        // Over the first 5 layers at most the starts within 5 of an end (10 of 101 particles)
        // grow by 1 instead of 2.
        let slope = (layers[5].1 - layers[0].1) / 5.0;
        assert!(slope > 1.7 && slope <= 2.0, "{slope}");
        assert_eq!(layers, chain_layers(101, false), "seeded, so reproducible");
    }
}

//! `cargo bench --bench analysis`: the cost of observing one sample (neighbour graph, clusters
//! with unwrapping, statistics, energy partition, radii of gyration) and of box counting the
//! largest cluster, and of making and encoding a stored frame, at N = 262144. The snapshot is synthetic: a cubic lattice of spacing 4.1
//! (inside d_c) with each lattice bond present with probability 0.3 (finite clusters; 0.45, near
//! bond percolation, gives one large one), velocities from a seeded generator. Medians of 5.
mod common;
use common::median;

use rand::{RngExt, SeedableRng};
use std::time::Instant;
use sweep::analysis::observe::{largest_cluster_box_counts, observe};
use sweep::sim::{Boundary, Snapshot};

fn snapshot(side: usize, p_bond: f64, seed: u64) -> Snapshot {
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let a = 4.1;
    let l = side as f64 * a;
    let idx = |x: usize, y: usize, z: usize| (x + side * (y + side * z)) as u32;
    let mut r = vec![];
    let mut v = vec![];
    let mut bonds = vec![];
    for z in 0..side {
        for y in 0..side {
            for x in 0..side {
                r.push([x as f64 * a + 1.0, y as f64 * a + 1.0, z as f64 * a + 2.0]);
                v.push([0, 1, 2].map(|_| 0.3 * (rng.random::<f64>() - 0.5)));
                let i = idx(x, y, z);
                for (dx, dy, dz) in [(1, 0, 0), (0, 1, 0), (0, 0, 1)] {
                    let (nx, ny, nz) = ((x + dx) % side, (y + dy) % side, z + dz);
                    if nz < side && rng.random_bool(p_bond) {
                        let j = idx(nx, ny, nz);
                        bonds.push((i.min(j), i.max(j)));
                    }
                }
            }
        }
    }
    bonds.sort_unstable();
    Snapshot {
        t: 0.0,
        l,
        boundary: Boundary::Walls,
        r,
        v,
        bonds,
    }
}

fn main() {
    println!(
        "| N | bonds | p_bond | clusters | largest | observe (s) | box counting (s) | frame (s) | frame bytes |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for p_bond in [0.3, 0.45] {
        let s = snapshot(64, p_bond, 5);
        let mut t_obs = vec![];
        let mut t_box = vec![];
        let mut last = None;
        let mut t_frame = vec![];
        let mut frame_bytes = 0;
        for _ in 0..5 {
            let t = Instant::now();
            let f = sweep::analysis::frame::Frame::of(&s).encode();
            t_frame.push(t.elapsed().as_secs_f64());
            frame_bytes = f.len();
            let t = Instant::now();
            let o = observe(&s);
            t_obs.push(t.elapsed().as_secs_f64());
            let t = Instant::now();
            let b = largest_cluster_box_counts(&s);
            t_box.push(t.elapsed().as_secs_f64());
            assert!(!b.is_empty() && o.clusters.n_clusters > 0);
            last = Some(o);
        }
        let o = last.unwrap();
        println!(
            "| {} | {} | {p_bond} | {} | {} | {:.3} | {:.3} | {:.3} | {frame_bytes} |",
            s.r.len(),
            s.bonds.len(),
            o.clusters.n_clusters,
            o.clusters.largest_mass,
            median(t_obs),
            median(t_box),
            median(t_frame)
        );
    }
}

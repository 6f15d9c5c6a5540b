//! The initial state (MODEL.md, "The initial state"): centres uniform at random with every pair
//! farther apart than d_c and every centre at least d/2 from a wall; Gaussian velocities with the
//! total momentum removed, rescaled so that T = T0.
//!
//! The generator is Xoshiro256++ seeded from the job's seed: a concrete, versioned algorithm, never
//! OS entropy, so a seed names one initial state.

use super::cells::{Grid, NONE};
use super::params::{D, Geometry, MASS, ParamError, Params};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Positions and velocities, one entry per particle.
pub(crate) type State = (Vec<[f64; 3]>, Vec<[f64; 3]>);

pub(crate) fn initial_state(p: &Params, geo: &Geometry) -> Result<State, ParamError> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(p.seed);
    let n = p.n as usize;
    let l = geo.l;
    let periodic = [0, 1, 2].map(|k| p.boundary.periodic(k));
    let min = geo.dc * (1.0 + 1e-9);
    let mut grid = Grid::new(l, min, min, periodic, n);
    let mut r: Vec<[f64; 3]> = Vec::with_capacity(n);
    let (zlo, zhi) = if periodic[2] {
        (0.0, l)
    } else {
        (D / 2.0, l - D / 2.0)
    };
    let dc2 = geo.dc * geo.dc;
    let budget = 2000 * n as u64 + 1_000_000;
    let mut attempts = 0u64;
    while r.len() < n {
        attempts += 1;
        if attempts > budget {
            return Err(ParamError::TooDense {
                phi: p.phi,
                n: p.n,
                d_c: p.d_c,
                placed: r.len() as u32,
            });
        }
        let x = [
            rng.random::<f64>() * l,
            rng.random::<f64>() * l,
            zlo + rng.random::<f64>() * (zhi - zlo),
        ];
        let x = x.map(|c| if c >= l { 0.0 } else { c });
        let cell = grid.cell_of(x);
        let mut free = true;
        grid.for_each_neighbour_cell(grid.coords(cell), None, |c| {
            let mut j = grid.first(c);
            while j != NONE && free {
                let y = r[j as usize];
                let mut d2 = 0.0;
                for k in 0..3 {
                    let mut dx = y[k] - x[k];
                    if periodic[k] {
                        dx -= l * (dx / l).round();
                    }
                    d2 += dx * dx;
                }
                if d2 <= dc2 {
                    free = false;
                }
                j = grid.next(j);
            }
        });
        if free {
            grid.insert(r.len() as u32, cell);
            r.push(x);
        }
    }

    let mut v: Vec<[f64; 3]> = (0..n).map(|_| [0.0; 3]).collect();
    let mut spare = None;
    for vi in v.iter_mut() {
        for c in vi.iter_mut() {
            *c = match spare.take() {
                Some(g) => g,
                None => {
                    let (a, b) = gaussian_pair(&mut rng);
                    spare = Some(b);
                    a
                }
            };
        }
    }
    let mut mean = [0.0; 3];
    for vi in &v {
        for k in 0..3 {
            mean[k] += vi[k] / n as f64;
        }
    }
    let mut sum2 = 0.0;
    for vi in v.iter_mut() {
        for k in 0..3 {
            vi[k] -= mean[k];
            sum2 += MASS * vi[k] * vi[k];
        }
    }
    let scale = (p.temperature0 * 3.0 * n as f64 / sum2).sqrt();
    for vi in v.iter_mut() {
        for c in vi.iter_mut() {
            *c *= scale;
        }
    }
    Ok((r, v))
}

/// Two independent standard normal numbers (Box-Muller).
fn gaussian_pair(rng: &mut Xoshiro256PlusPlus) -> (f64, f64) {
    // 1 - u lies in (0, 1], so the logarithm is finite.
    let u1 = 1.0 - rng.random::<f64>();
    let u2 = rng.random::<f64>();
    let rad = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    (rad * c, rad * s)
}

//! A frame: the gas at one sample time as stored for looking at it (positions unwrapped through
//! each cluster's bonds, velocities, cluster id and coordination per particle), in a compact
//! binary form (29 bytes per particle), and as extended XYZ for OVITO, ASE and ParaView.

use super::clusters::{clusters, neighbour_pairs};
use crate::sim::{Boundary, Snapshot};

#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub t: f64,
    /// Box side (a cube).
    pub l: f64,
    /// Periodic in x, y, z.
    pub pbc: [bool; 3],
    /// Positions, each cluster unwrapped through its bonds (single precision).
    pub r: Vec<[f32; 3]>,
    pub v: Vec<[f32; 3]>,
    /// Cluster of every particle: 0, 1, ... in the order of each cluster's lowest particle.
    pub cluster: Vec<u32>,
    /// Neighbours of every particle.
    pub coordination: Vec<u8>,
}

const MAGIC: &[u8; 8] = b"SWEEPFR1";

#[derive(Debug, thiserror::Error, PartialEq)]
#[error("not a sweep frame: {0}")]
pub struct FrameError(String);

impl Frame {
    pub fn of(s: &Snapshot) -> Frame {
        let pairs = neighbour_pairs(s);
        let c = clusters(s, &pairs);
        let p = matches!(s.boundary, Boundary::Periodic);
        Frame {
            t: s.t,
            l: s.l,
            pbc: [true, true, p],
            r: c.unwrapped.iter().map(|r| r.map(|x| x as f32)).collect(),
            v: s.v.iter().map(|v| v.map(|x| x as f32)).collect(),
            cluster: c.label.clone(),
            coordination: c.coordination.iter().map(|&k| k.min(255) as u8).collect(),
        }
    }

    pub fn len(&self) -> usize {
        self.r.len()
    }

    pub fn is_empty(&self) -> bool {
        self.r.is_empty()
    }

    /// Mass of the cluster of every particle.
    pub fn cluster_mass(&self) -> Vec<u32> {
        let mut m = vec![0u32; self.len()];
        for &c in &self.cluster {
            m[c as usize] += 1;
        }
        self.cluster.iter().map(|&c| m[c as usize]).collect()
    }

    /// The label of the largest cluster (the lowest label among equals).
    pub fn largest(&self) -> Option<u32> {
        let mass = self.cluster_mass();
        (0..self.len())
            .max_by_key(|&i| (mass[i], std::cmp::Reverse(self.cluster[i])))
            .map(|i| self.cluster[i])
    }

    /// A position wrapped into the box on periodic axes.
    pub fn wrapped(&self, i: usize) -> [f64; 3] {
        let mut p = self.r[i].map(|x| x as f64);
        for (k, x) in p.iter_mut().enumerate() {
            if self.pbc[k] {
                *x = x.rem_euclid(self.l);
            }
        }
        p
    }

    pub fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(48 + 29 * self.len());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&self.t.to_le_bytes());
        out.extend_from_slice(&self.l.to_le_bytes());
        out.push(
            self.pbc
                .iter()
                .enumerate()
                .fold(0u8, |a, (k, &p)| a | ((p as u8) << k)),
        );
        out.extend_from_slice(&(self.len() as u64).to_le_bytes());
        for i in 0..self.len() {
            for x in self.r[i].iter().chain(&self.v[i]) {
                out.extend_from_slice(&x.to_le_bytes());
            }
            out.extend_from_slice(&self.cluster[i].to_le_bytes());
            out.push(self.coordination[i]);
        }
        out
    }

    /// The particle count in an encoded frame's header.
    pub fn count_in(b: &[u8]) -> Option<usize> {
        (b.len() >= 33 && &b[..8] == MAGIC)
            .then(|| u64::from_le_bytes(b[25..33].try_into().unwrap()) as usize)
    }

    pub fn decode(b: &[u8]) -> Result<Frame, FrameError> {
        let bad = |m: &str| FrameError(m.to_string());
        if b.len() < 33 || &b[..8] != MAGIC {
            return Err(bad("wrong magic"));
        }
        let f64_at = |k: usize| f64::from_le_bytes(b[k..k + 8].try_into().unwrap());
        let (t, l, flags) = (f64_at(8), f64_at(16), b[24]);
        let n = u64::from_le_bytes(b[25..33].try_into().unwrap());
        if n.checked_mul(29).and_then(|x| x.checked_add(33)) != Some(b.len() as u64) {
            return Err(bad(&format!("{} bytes for {n} particles", b.len())));
        }
        let n = n as usize;
        let mut f = Frame {
            t,
            l,
            pbc: [flags & 1 != 0, flags & 2 != 0, flags & 4 != 0],
            r: Vec::with_capacity(n),
            v: Vec::with_capacity(n),
            cluster: Vec::with_capacity(n),
            coordination: Vec::with_capacity(n),
        };
        for i in 0..n {
            let p = &b[33 + 29 * i..33 + 29 * (i + 1)];
            let x = |k: usize| f32::from_le_bytes(p[4 * k..4 * k + 4].try_into().unwrap());
            f.r.push([x(0), x(1), x(2)]);
            f.v.push([x(3), x(4), x(5)]);
            let c = u32::from_le_bytes(p[24..28].try_into().unwrap());
            if c as usize >= n {
                return Err(bad(&format!("cluster id {c} of particle {i} out of range")));
            }
            f.cluster.push(c);
            f.coordination.push(p[28]);
        }
        Ok(f)
    }

    /// Extended XYZ: the count, a comment line with `Lattice`, `Properties` and `pbc`, then one
    /// line per particle: species, position, velocity, radius, cluster id, cluster mass,
    /// coordination. Positions are unwrapped per cluster, or wrapped into the box.
    ///
    /// The names are the ones both readers map: the species is `X` (ASE's dummy atom: ASE
    /// refuses a species that is not a chemical symbol), the velocity is `velo` (OVITO's name
    /// for Velocity) and `radius` is d / 2 (OVITO draws particles of that radius).
    pub fn to_xyz(&self, wrap: bool, extra: &str) -> String {
        let mass = self.cluster_mass();
        let b = |x: bool| if x { "T" } else { "F" };
        let l = self.l;
        let radius = crate::sim::D / 2.0;
        let mut out = format!(
            "{}\nLattice=\"{l} 0 0 0 {l} 0 0 0 {l}\" Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:cluster:I:1:cluster_mass:I:1:coordination:I:1 \
             pbc=\"{} {} {}\" Time={}{}{extra}\n",
            self.len(),
            b(self.pbc[0]),
            b(self.pbc[1]),
            b(self.pbc[2]),
            self.t,
            if extra.is_empty() { "" } else { " " },
        );
        // Particle i indexes six arrays of the frame and `wrapped(i)`: an index loop reads best.
        #[allow(clippy::needless_range_loop)]
        for i in 0..self.len() {
            let r = if wrap {
                self.wrapped(i)
            } else {
                self.r[i].map(|x| x as f64)
            };
            let v = self.v[i];
            out += &format!(
                "X {:.5} {:.5} {:.5} {} {} {} {radius} {} {} {}\n",
                r[0], r[1], r[2], v[0], v[1], v[2], self.cluster[i], mass[i], self.coordination[i]
            );
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn snap() -> Snapshot {
        // A dimer across the periodic x face, at rest relative to each other, and a single.
        Snapshot {
            t: 12.5,
            l: 40.0,
            boundary: Boundary::Walls,
            r: vec![[39.0, 10.0, 10.0], [1.5, 10.0, 10.0], [20.0, 20.0, 20.0]],
            v: vec![[0.1, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, -1.0, 0.5]],
            bonds: vec![(0, 1)],
        }
    }

    /// Found by fuzzing: a particle count whose byte size overflows was a panic.
    #[test]
    fn a_frame_claiming_too_many_particles_is_refused() {
        let mut b = Frame::of(&snap()).encode();
        let n = u64::MAX / 29 + 2;
        b[25..33].copy_from_slice(&n.to_le_bytes());
        let e = Frame::decode(&b).unwrap_err().to_string();
        assert!(e.contains(&format!("for {n} particles")), "{e}");
    }

    /// Every combination of periodic axes, an empty gas, the largest cluster not labelled 0,
    /// and headers cut anywhere.
    #[test]
    fn frames_of_every_shape_round_trip() {
        let mut f = Frame::of(&snap());
        // A single first, then the dimer: the largest cluster is label 1.
        f.cluster = vec![0, 1, 1];
        assert_eq!(f.largest(), Some(1));
        assert!(!f.is_empty());
        for bits in 0..8u8 {
            f.pbc = [bits & 1 != 0, bits & 2 != 0, bits & 4 != 0];
            let b = f.encode();
            assert_eq!(b[24], bits);
            assert_eq!(Frame::count_in(&b), Some(3));
            assert_eq!(Frame::decode(&b).unwrap(), f, "pbc {:?}", f.pbc);
        }
        let empty = Frame {
            r: vec![],
            v: vec![],
            cluster: vec![],
            coordination: vec![],
            ..f.clone()
        };
        assert!(empty.is_empty());
        assert_eq!(empty.largest(), None);
        let b = empty.encode();
        assert_eq!(b.len(), 33);
        assert_eq!(Frame::count_in(&b), Some(0));
        assert_eq!(Frame::decode(&b).unwrap(), empty);
        for cut in 0..33 {
            assert_eq!(Frame::count_in(&b[..cut]), None, "{cut} bytes");
            assert_eq!(
                Frame::decode(&b[..cut]).unwrap_err().to_string(),
                "not a sweep frame: wrong magic"
            );
        }
        let mut other = b.clone();
        other[0] = b'X';
        assert_eq!(Frame::count_in(&other), None);
    }

    #[test]
    fn frames_round_trip_and_unwrap() {
        let f = Frame::of(&snap());
        assert_eq!(f.cluster, vec![0, 0, 1]);
        assert_eq!(f.cluster_mass(), vec![2, 2, 1]);
        assert_eq!(f.coordination, vec![1, 1, 0]);
        assert_eq!(f.largest(), Some(0));
        // Unwrapped: the dimer's partner sits beside particle 0, beyond the face.
        assert!((f.r[1][0] - 41.5).abs() < 1e-4, "{:?}", f.r[1]);
        assert!((f.wrapped(1)[0] - 1.5).abs() < 1e-4);
        let b = f.encode();
        assert_eq!(b.len(), 33 + 29 * 3);
        assert_eq!(Frame::decode(&b).unwrap(), f);
        assert!(Frame::decode(&b[..40]).is_err());
        assert!(Frame::decode(b"garbage garbage garbage garbage!!").is_err());
        let xyz = f.to_xyz(false, "job=abc");
        let lines: Vec<&str> = xyz.lines().collect();
        assert_eq!(lines[0], "3");
        assert!(
            lines[1].starts_with("Lattice=\"40 0 0 0 40 0 0 0 40\" Properties=species:S:1:pos:R:3")
        );
        assert!(lines[1].contains("pbc=\"T T F\"") && lines[1].ends_with("Time=12.5 job=abc"));
        assert_eq!(lines.len(), 5);
        assert!(
            lines[3].starts_with("X 41.50000 10.00000 10.00000 0.1 0 0 2 "),
            "{}",
            lines[3]
        );
        assert!(lines[3].ends_with(" 0 2 1"), "{}", lines[3]);
        assert!(
            f.to_xyz(true, "")
                .lines()
                .nth(3)
                .unwrap()
                .starts_with("X 1.50000 ")
        );
    }
}

//! Simulation parameters, in the paper's units (dE = 1, m = 1, d = 4), validated once.
//!
//! A [`Params`] value is what a user asks for; [`Geometry`] is what follows from it (box side,
//! absolute distances). Validation happens in [`Params::validate`]; after that a run cannot fail.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Bond energy dE.
pub const DE: f64 = 1.0;
/// Particle mass m.
pub const MASS: f64 = 1.0;
/// Particle diameter d.
pub const D: f64 = 4.0;
/// Reduced mass of a pair, m / 2.
pub const MU: f64 = MASS / 2.0;
/// The cell grid needs this many cells (each at least d_c wide) per axis, so that the minimum
/// image of a pair in adjacent cells is unambiguous (2 cells < L / 2).
pub const MIN_CELLS: u32 = 5;

/// How a liquid bridge forms (MODEL.md, "Dynamics").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Film {
    /// The bridge forms at a hard-core contact.
    Thin,
    /// The bridge forms when an unbonded pair approaches through d_c.
    Thick,
}

impl Film {
    pub fn as_str(self) -> &'static str {
        match self {
            Film::Thin => "thin",
            Film::Thick => "thick",
        }
    }
}

impl fmt::Display for Film {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Film {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "thin" => Ok(Film::Thin),
            "thick" => Ok(Film::Thick),
            _ => Err(format!(
                "unknown film model {s:?}: expected \"thin\" or \"thick\""
            )),
        }
    }
}

/// Boundary conditions of the cubic box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Boundary {
    /// Periodic in x and y, hard elastic walls in z (the paper's choice, the default).
    Walls,
    /// Periodic in x, y and z.
    Periodic,
}

impl Boundary {
    pub fn as_str(self) -> &'static str {
        match self {
            Boundary::Walls => "walls",
            Boundary::Periodic => "periodic",
        }
    }
    /// Whether axis `k` (0 = x, 1 = y, 2 = z) is periodic.
    pub fn periodic(self, k: usize) -> bool {
        k < 2 || self == Boundary::Periodic
    }
}

impl fmt::Display for Boundary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Boundary {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "walls" => Ok(Boundary::Walls),
            "periodic" => Ok(Boundary::Periodic),
            _ => Err(format!(
                "unknown boundary {s:?}: expected \"walls\" or \"periodic\""
            )),
        }
    }
}

/// Everything that determines a run: a run is a pure function of this value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    pub film: Film,
    /// Volume fraction phi = (pi d^3 / 6) N / L^3 (a fraction, not a percentage).
    pub phi: f64,
    /// Number of particles.
    pub n: u32,
    /// Bond-breaking distance as a ratio to d (1.07 in the paper).
    pub d_c: f64,
    pub seed: u64,
    /// Initial granular temperature T0 (45 in the paper).
    pub temperature0: f64,
    pub boundary: Boundary,
    /// Coefficient of normal restitution of hard-core collisions (1 = elastic, the paper's model).
    pub restitution: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            film: Film::Thin,
            phi: 0.0195,
            n: 4096,
            d_c: 1.07,
            seed: 1,
            temperature0: 45.0,
            boundary: Boundary::Walls,
            restitution: 1.0,
        }
    }
}

/// A parameter that cannot be simulated, with the name the user knows it by.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    #[error("invalid parameter {name} = {value}: {why}")]
    Invalid {
        name: &'static str,
        value: String,
        why: String,
    },
    #[error("{}", too_dense(*phi, *n, *d_c, *placed))]
    TooDense {
        phi: f64,
        n: u32,
        d_c: f64,
        placed: u32,
    },
}

fn too_dense(phi: f64, n: u32, d_c: f64, placed: u32) -> String {
    let why = if placed == 0 {
        "their exclusion spheres of diameter d_c would fill more than 30 % of the box, where random insertion stalls".to_string()
    } else {
        format!("random insertion stalled after placing {placed}")
    };
    format!(
        "phi = {phi} is too high to place n = {n} spheres with every pair farther apart than d_c = {d_c} d \
         ({why}); lower phi or d_c"
    )
}

fn invalid(name: &'static str, value: impl fmt::Display, why: impl Into<String>) -> ParamError {
    ParamError::Invalid {
        name,
        value: value.to_string(),
        why: why.into(),
    }
}

/// Quantities derived from [`Params`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    /// Box side L.
    pub l: f64,
    /// Absolute bond-breaking distance d_c * d.
    pub dc: f64,
    /// Number density N / V.
    pub density: f64,
}

impl Params {
    /// Checks every parameter and returns the derived geometry. Error messages name the parameter.
    pub fn validate(&self) -> Result<Geometry, ParamError> {
        if self.n < 2 {
            return Err(invalid("n", self.n, "need at least 2 particles"));
        }
        if !(self.phi.is_finite() && self.phi > 0.0) {
            return Err(invalid(
                "phi",
                self.phi,
                "the volume fraction must be positive",
            ));
        }
        if self.phi >= 0.3 {
            return Err(invalid(
                "phi",
                self.phi,
                "a volume fraction at or above 0.3 cannot be filled by random insertion at distance d_c \
                 (phi is a fraction: 1.95 % is 0.0195)",
            ));
        }
        if !(self.d_c.is_finite() && self.d_c > 1.0) {
            return Err(invalid(
                "d_c",
                self.d_c,
                "the bond-breaking distance is a ratio to d and must be above 1 (the paper uses 1.01 to 1.07)",
            ));
        }
        if self.d_c > 3.0 {
            return Err(invalid(
                "d_c",
                self.d_c,
                "a bond longer than 3 d is outside the model",
            ));
        }
        if !(self.temperature0.is_finite() && self.temperature0 > 0.0) {
            return Err(invalid(
                "temperature0",
                self.temperature0,
                "T0 must be positive",
            ));
        }
        if !(self.restitution.is_finite() && self.restitution > 0.0 && self.restitution <= 1.0) {
            return Err(invalid(
                "restitution",
                self.restitution,
                "must lie in (0, 1]",
            ));
        }
        let geo = self.geometry();
        let dc = geo.dc;
        if geo.l < MIN_CELLS as f64 * dc * (1.0 + 1e-9) {
            return Err(invalid(
                "n",
                self.n,
                format!(
                    "the box side L = {:.3} is below {MIN_CELLS} d_c = {:.3} (the cell grid needs {MIN_CELLS} cells \
                     per axis); raise n or lower phi",
                    geo.l,
                    MIN_CELLS as f64 * dc
                ),
            ));
        }
        // Exclusion spheres of diameter d_c filling more than ~ 0.3 stall random insertion.
        let excl = self.phi * self.d_c.powi(3) * self.wall_factor(geo.l);
        if excl > 0.30 {
            return Err(ParamError::TooDense {
                phi: self.phi,
                n: self.n,
                d_c: self.d_c,
                placed: 0,
            });
        }
        Ok(geo)
    }

    /// Ratio of the box volume to the volume the centres may occupy.
    fn wall_factor(&self, l: f64) -> f64 {
        match self.boundary {
            Boundary::Walls => l / (l - D),
            Boundary::Periodic => 1.0,
        }
    }

    /// Derived geometry without validation.
    pub fn geometry(&self) -> Geometry {
        let n = self.n as f64;
        let l = (n * std::f64::consts::PI * D.powi(3) / (6.0 * self.phi)).cbrt();
        Geometry {
            l,
            dc: self.d_c * D,
            density: n / (l * l * l),
        }
    }

    /// MODEL.md's closed form t0 = 3 sqrt(pi m T0) / (2 g(d) sigma n dE).
    pub fn t0_theory(&self) -> f64 {
        let phi = self.phi;
        let g = (2.0 - phi) / (2.0 * (1.0 - phi).powi(3));
        let reach = match self.film {
            Film::Thin => D,
            Film::Thick => self.d_c * D,
        };
        let sigma = std::f64::consts::PI * reach * reach;
        let density = self.geometry().density;
        3.0 * (std::f64::consts::PI * MASS * self.temperature0).sqrt()
            / (2.0 * g * sigma * density * DE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_err(p: Params, name: &str) {
        match p.validate() {
            Err(ParamError::Invalid { name: got, .. }) => assert_eq!(got, name),
            Err(e @ ParamError::TooDense { .. }) => assert_eq!(name, "too dense", "{e}"),
            Ok(_) => panic!("expected an error naming {name}"),
        }
    }

    #[test]
    fn bad_parameters_are_named() {
        let ok = Params::default();
        check_err(Params { n: 1, ..ok.clone() }, "n");
        check_err(
            Params {
                d_c: 1.0,
                ..ok.clone()
            },
            "d_c",
        );
        check_err(
            Params {
                d_c: f64::NAN,
                ..ok.clone()
            },
            "d_c",
        );
        check_err(
            Params {
                temperature0: 0.0,
                ..ok.clone()
            },
            "temperature0",
        );
        check_err(
            Params {
                phi: -0.1,
                ..ok.clone()
            },
            "phi",
        );
        check_err(
            Params {
                phi: 0.5,
                ..ok.clone()
            },
            "phi",
        );
        check_err(
            Params {
                phi: 0.25,
                d_c: 1.2,
                ..ok.clone()
            },
            "too dense",
        );
        check_err(
            Params {
                restitution: 1.5,
                ..ok.clone()
            },
            "restitution",
        );
        check_err(
            Params {
                n: 2,
                phi: 0.01,
                ..ok.clone()
            },
            "n",
        );
        assert!(ok.validate().is_ok());
    }

    #[test]
    fn geometry_matches_the_definition_of_phi() {
        let p = Params::default();
        let g = p.validate().unwrap();
        let phi = std::f64::consts::PI * D.powi(3) / 6.0 * p.n as f64 / g.l.powi(3);
        assert!((phi - p.phi).abs() < 1e-15);
    }

    #[test]
    fn t0_theory_by_hand() {
        // The closed form t0 = 3 sqrt(pi m T0) / (2 g(d) sigma n dE) at phi = 1.95 %, T0 = 45,
        // d = 4, m = dE = 1, worked out by hand:
        //   particle volume pi d^3 / 6 = 33.5103216, n = 0.0195 / 33.5103216 = 5.8191026e-4;
        //   g(d) = (2 - phi) / (2 (1 - phi)^3) = 1.9805 / (2 x 0.9426168) = 1.0505145;
        //   sqrt(pi x 45) = 11.8899819;
        //   thin film, sigma = pi d^2 = 50.2654825:
        //     t0 = 35.6699457 / (2 x 1.0505145 x 50.2654825 x 5.8191026e-4) = 580.42288;
        //   thick film, sigma = pi (1.07 d)^2 = 57.5493509: t0 = 506.96382.
        let p = Params::default();
        assert!(
            (p.t0_theory() - 580.42288).abs() < 1e-4,
            "{}",
            p.t0_theory()
        );
        let thick = Params {
            film: Film::Thick,
            ..p
        };
        assert!(
            (thick.t0_theory() - 506.96382).abs() < 1e-4,
            "{}",
            thick.t0_theory()
        );
        // It scales as sqrt(T0) and, at fixed phi, not with N.
        let hot = Params {
            temperature0: 4.0 * 45.0,
            n: 9999,
            ..p
        };
        assert!((hot.t0_theory() / p.t0_theory() - 2.0).abs() < 1e-12);
    }
}

//! What a job costs: CPU seconds per particle per t0 of simulated time, as a power law of phi
//! fitted per film to the store's finished jobs, or the documented default. Pure.
//!
//! In units of t0 the gas makes about the same number of collisions per particle at every
//! phi, but t0 itself grows as 1/phi (fewer collisions per unit time), so the cost of a t0
//! falls as 1/phi: `sweeps/paper-small.toml` (N = 2000, to 5 t0) measured 4.1, 2.0 and 0.95 ms
//! per particle per t0 (thick film) and 3.3, 1.7 and 0.81 ms (thin) at phi = 0.98, 1.95 and
//! 3.9 %, i.e. phi times the cost 4.0 to 3.7 x 10^-5 CPU-s (thick) and 3.3 to 3.2 x 10^-5
//! (thin).

/// CPU seconds per particle per t0 times phi, when no job of the store has finished: the thick
/// film of `sweeps/paper-small.toml` at phi = 1.95 % (the dearer film, so that a first estimate
/// errs long).
pub const DEFAULT_COST_PHI: f64 = 3.8e-5;

/// Finished work at one (film, phi, n): its jobs, their CPU seconds and their work, the sum
/// of n x simulated t0.
#[derive(Clone, Debug, PartialEq)]
pub struct Done {
    pub film: String,
    pub phi: f64,
    pub n: i64,
    pub jobs: i64,
    pub cpu_seconds: f64,
    pub work: f64,
}

/// cost(phi) = a phi^b CPU-s per particle per t0, fitted to `jobs` finished jobs.
#[derive(Clone, Debug, PartialEq)]
pub struct Law {
    pub a: f64,
    pub b: f64,
    pub jobs: i64,
}

impl Law {
    pub fn at(&self, phi: f64) -> f64 {
        self.a * phi.powf(self.b)
    }
}

/// Where an estimate comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// Fitted to this many finished jobs of the same film.
    Film(i64),
    /// Fitted to this many finished jobs of the other film.
    OtherFilm(i64),
    /// [`DEFAULT_COST_PHI`] / phi.
    Default,
}

#[derive(Clone, Debug, PartialEq, Default)]
pub struct CostModel {
    /// One law per film with finished jobs.
    pub films: Vec<(String, Law)>,
}

/// The least-squares power law through (phi, cost) points weighted by their jobs; the slope is
/// -1 when all points share one phi, and held in [-2, 0] (the measured -1, with room), so that
/// it never extrapolates to a cost that rises with phi or falls faster than 1/phi^2.
fn fit_law(points: &[(f64, f64, i64)]) -> Option<Law> {
    let pts: Vec<(f64, f64, f64)> = points
        .iter()
        .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.1.is_finite() && p.2 > 0)
        .map(|&(phi, c, w)| (phi.ln(), c.ln(), w as f64))
        .collect();
    let w: f64 = pts.iter().map(|p| p.2).sum();
    if w <= 0.0 {
        return None;
    }
    let mx = pts.iter().map(|p| p.2 * p.0).sum::<f64>() / w;
    let my = pts.iter().map(|p| p.2 * p.1).sum::<f64>() / w;
    let sxx: f64 = pts.iter().map(|p| p.2 * (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| p.2 * (p.0 - mx) * (p.1 - my)).sum();
    let b = if sxx > 1e-12 * w {
        (sxy / sxx).clamp(-2.0, 0.0)
    } else {
        -1.0
    };
    Some(Law {
        a: (my - b * mx).exp(),
        b,
        jobs: points.iter().map(|p| p.2).sum(),
    })
}

impl CostModel {
    /// Fitted to finished work, per film.
    pub fn fit(done: &[Done]) -> CostModel {
        let mut films: Vec<String> = done.iter().map(|d| d.film.clone()).collect();
        films.sort();
        films.dedup();
        CostModel {
            films: films
                .into_iter()
                .filter_map(|f| {
                    let pts: Vec<(f64, f64, i64)> = done
                        .iter()
                        .filter(|d| d.film == f && d.work > 0.0)
                        .map(|d| (d.phi, d.cpu_seconds / d.work, d.jobs))
                        .collect();
                    fit_law(&pts).map(|l| (f, l))
                })
                .collect(),
        }
    }

    /// CPU seconds per particle per t0 of a film at phi, and where the figure comes from. A
    /// film without finished jobs takes the other film's law.
    pub fn per_particle_t0(&self, film: &str, phi: f64) -> (f64, Source) {
        if let Some((_, l)) = self.films.iter().find(|(f, _)| f == film) {
            return (l.at(phi), Source::Film(l.jobs));
        }
        if let Some((_, l)) = self.films.iter().max_by_key(|(_, l)| l.jobs) {
            return (l.at(phi), Source::OtherFilm(l.jobs));
        }
        (DEFAULT_COST_PHI / phi, Source::Default)
    }

    /// CPU seconds of `n` particles over `t0s` t0 of simulated time.
    pub fn seconds(&self, film: &str, phi: f64, n: f64, t0s: f64) -> f64 {
        self.per_particle_t0(film, phi).0 * n * t0s
    }

    /// Where the model's figures come from, in words.
    pub fn describe(&self) -> String {
        if self.films.is_empty() {
            return format!(
                "the default cost model ({DEFAULT_COST_PHI:e} CPU-s per particle per t0, over phi): no job is done yet"
            );
        }
        let parts: Vec<String> = self
            .films
            .iter()
            .map(|(f, l)| {
                format!(
                    "{f} {:.3e} phi^{:.2} CPU-s per particle per t0 ({} jobs)",
                    l.a, l.b, l.jobs
                )
            })
            .collect();
        format!("a cost model fitted to the store's finished jobs: {}", parts.join("; "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn done(film: &str, phi: f64, jobs: i64, per: f64) -> Done {
        Done {
            film: film.into(),
            phi,
            n: 1000,
            jobs,
            cpu_seconds: per * 1000.0 * 5.0 * jobs as f64,
            work: 1000.0 * 5.0 * jobs as f64,
        }
    }

    /// An exact 1/phi law is found again; one phi alone takes the slope -1; a film without
    /// jobs borrows the other's law; an empty store falls back to the default.
    #[test]
    fn the_law_by_hand() {
        let m = CostModel::fit(&[
            done("thick", 0.01, 3, 4e-3),
            done("thick", 0.02, 3, 2e-3),
            done("thick", 0.04, 1, 1e-3),
        ]);
        let (c, src) = m.per_particle_t0("thick", 0.005);
        assert!((c / 8e-3 - 1.0).abs() < 1e-12, "{c}");
        assert_eq!(src, Source::Film(7));
        assert!((m.films[0].1.b + 1.0).abs() < 1e-12);
        let (c, src) = m.per_particle_t0("thin", 0.02);
        assert!((c / 2e-3 - 1.0).abs() < 1e-12);
        assert_eq!(src, Source::OtherFilm(7));
        assert!((m.seconds("thick", 0.02, 2000.0, 10.0) - 2e-3 * 2000.0 * 10.0).abs() < 1e-9);
        let one = CostModel::fit(&[done("thin", 0.02, 2, 1.5e-3)]);
        assert!((one.per_particle_t0("thin", 0.04).0 / 0.75e-3 - 1.0).abs() < 1e-12);
        let none = CostModel::fit(&[]);
        assert_eq!(none.per_particle_t0("thin", 0.02), (DEFAULT_COST_PHI / 0.02, Source::Default));
        assert!(none.describe().contains("no job is done yet"));
        // The slope is held in [-2, 0]: a cost rising with phi is not extrapolated.
        let rising = CostModel::fit(&[done("thin", 0.01, 1, 1e-3), done("thin", 0.02, 1, 4e-3)]);
        assert_eq!(rising.films[0].1.b, 0.0);
        // The job counts add up over the points.
        let w = fit_law(&[(0.01, 4e-3, 2), (0.02, 2e-3, 2), (0.04, 1e-3, 1)]).unwrap();
        assert_eq!(w.jobs, 5);
        assert!((w.b + 1.0).abs() < 1e-12);
    }
}

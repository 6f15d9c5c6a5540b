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

/// cost(phi, n) = a phi^b (n / 2000)^c CPU-s per particle per t0, fitted to `jobs` finished
/// jobs.
#[derive(Clone, Debug, PartialEq)]
pub struct Law {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub jobs: i64,
}

impl Law {
    pub fn at(&self, phi: f64, n: f64) -> f64 {
        self.a * phi.powf(self.b) * (n / N_REF).powf(self.c)
    }
}

/// The size the default cost and the N term are referred to.
pub const N_REF: f64 = 2000.0;

/// How the cost per particle grows with N when the store has one size only: the per-event cost
/// rises with N as the gas outgrows the caches. BENCHMARKS.md: the clustered rate at N = 1048576
/// is 0.55 of that at 32768 (N^0.17), the hot rate at 262144 0.32 to 0.43 of that at 4000
/// (N^0.2 to N^0.27).
pub const DEFAULT_N_EXPONENT: f64 = 0.2;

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
    /// Speedups measured on the store's finished jobs of several threads: (threads, speedup,
    /// jobs), by threads.
    pub speedups: Vec<(usize, f64, i64)>,
}

/// Finished work of one (film, phi, n) run on `threads` threads: its jobs, their wall seconds
/// and their work (as in [`Done`]).
#[derive(Clone, Debug, PartialEq)]
pub struct DoneThreaded {
    pub film: String,
    pub phi: f64,
    pub n: i64,
    pub threads: usize,
    pub jobs: i64,
    pub wall_seconds: f64,
    pub work: f64,
}

/// Wall-time speedups of one job on K threads over one thread, measured with
/// `scripts/threads-bench.sh` on the 2-core machine of BENCHMARKS.md ("One simulation on
/// several threads"), hot gas at N = 262144: K = 2 the mean of the two films' medians (thin
/// 0.87, thick 0.68, five alternated runs each); K = 4, 8 and 16 the thick film oversubscribed
/// (one run each). Between them the speedup is interpolated in K, past 16 held.
pub const DEFAULT_SPEEDUPS: [(usize, f64); 5] =
    [(1, 1.0), (2, 0.78), (4, 1.16), (8, 1.22), (16, 1.15)];

/// Where a speedup comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum SpeedupSource {
    /// One thread: 1 by definition.
    One,
    /// Measured on this many of the store's finished jobs of the same thread count.
    Store(i64),
    /// [`DEFAULT_SPEEDUPS`].
    Default,
}

/// The default speedup at `threads`: [`DEFAULT_SPEEDUPS`] interpolated.
pub fn default_speedup(threads: usize) -> f64 {
    let k = threads.max(1);
    let t = &DEFAULT_SPEEDUPS;
    for w in t.windows(2) {
        let ((k0, s0), (k1, s1)) = (w[0], w[1]);
        if k <= k1 {
            return s0 + (s1 - s0) * (k - k0) as f64 / (k1 - k0) as f64;
        }
    }
    t[t.len() - 1].1
}

/// The weighted least-squares law through (phi, n, cost, jobs) points. A slope is fitted only
/// where its variable takes two values or more (else -1 for phi, [`DEFAULT_N_EXPONENT`] for n),
/// and held in [-2, 0] for phi and [0, 0.5] for n (the measured -1 and 0.2, with room), so that
/// it never extrapolates to a cost that rises with phi or falls with N.
fn fit_law(points: &[(f64, f64, f64, i64)]) -> Option<Law> {
    // (ln phi, ln (n / N_REF), ln cost, weight)
    type Point = (f64, f64, f64, f64);
    let pts: Vec<Point> = points
        .iter()
        .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.2 > 0.0 && p.2.is_finite() && p.3 > 0)
        .map(|&(phi, n, c, w)| (phi.ln(), (n / N_REF).ln(), c.ln(), w as f64))
        .collect();
    let w: f64 = pts.iter().map(|p| p.3).sum();
    if w <= 0.0 {
        return None;
    }
    let mean = |f: &dyn Fn(&Point) -> f64| pts.iter().map(|p| p.3 * f(p)).sum::<f64>() / w;
    let (mx, mn, my) = (mean(&|p| p.0), mean(&|p| p.1), mean(&|p| p.2));
    let s = |f: &dyn Fn(&Point) -> f64| pts.iter().map(|p| p.3 * f(p)).sum::<f64>();
    let sxx = s(&|p| (p.0 - mx).powi(2));
    let snn = s(&|p| (p.1 - mn).powi(2));
    let sxn = s(&|p| (p.0 - mx) * (p.1 - mn));
    let sxy = s(&|p| (p.0 - mx) * (p.2 - my));
    let sny = s(&|p| (p.1 - mn) * (p.2 - my));
    let tiny = 1e-12 * w;
    let det = sxx * snn - sxn * sxn;
    let (b, c) = match (sxx > tiny, snn > tiny) {
        (true, true) if det > tiny * (sxx + snn) => (
            ((sxy * snn - sny * sxn) / det).clamp(-2.0, 0.0),
            ((sny * sxx - sxy * sxn) / det).clamp(0.0, 0.5),
        ),
        // One of them varies (or both together, along one line): fit that one, the other at
        // its default.
        (true, _) => {
            let c = DEFAULT_N_EXPONENT;
            (((sxy - c * sxn) / sxx).clamp(-2.0, 0.0), c)
        }
        (false, true) => {
            let b = -1.0;
            (b, ((sny - b * sxn) / snn).clamp(0.0, 0.5))
        }
        (false, false) => (-1.0, DEFAULT_N_EXPONENT),
    };
    Some(Law {
        a: (my - b * mx - c * mn).exp(),
        b,
        c,
        jobs: points.iter().map(|p| p.3).sum(),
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
                    let pts: Vec<(f64, f64, f64, i64)> = done
                        .iter()
                        .filter(|d| d.film == f && d.work > 0.0)
                        .map(|d| (d.phi, d.n as f64, d.cpu_seconds / d.work, d.jobs))
                        .collect();
                    fit_law(&pts).map(|l| (f, l))
                })
                .collect(),
            speedups: vec![],
        }
    }

    /// With the speedups of the jobs in `threaded` measured: for each thread count, the CPU
    /// seconds this model gives their work on one thread over their wall seconds. Only the
    /// work of films whose law is fitted to one-thread jobs is used (a default law would make
    /// the speedup the default's error).
    pub fn with_threaded(mut self, threaded: &[DoneThreaded]) -> CostModel {
        let mut ks: Vec<usize> = threaded.iter().map(|d| d.threads).collect();
        ks.sort();
        ks.dedup();
        self.speedups = ks
            .into_iter()
            .filter_map(|k| {
                let (mut serial, mut wall, mut jobs) = (0.0, 0.0, 0i64);
                for d in threaded.iter().filter(|d| d.threads == k && d.work > 0.0) {
                    let (per, source) = self.per_particle_t0(&d.film, d.phi, d.n as f64);
                    if matches!(source, Source::Film(_)) && d.wall_seconds > 0.0 {
                        serial += per * d.work;
                        wall += d.wall_seconds;
                        jobs += d.jobs;
                    }
                }
                (jobs > 0 && serial > 0.0).then(|| (k, serial / wall, jobs))
            })
            .collect();
        self
    }

    /// How many times as fast as on one thread a job runs on `threads` threads, and where the
    /// figure comes from.
    pub fn speedup(&self, threads: usize) -> (f64, SpeedupSource) {
        if threads <= 1 {
            return (1.0, SpeedupSource::One);
        }
        match self.speedups.iter().find(|s| s.0 == threads) {
            Some(&(_, s, jobs)) => (s, SpeedupSource::Store(jobs)),
            None => (default_speedup(threads), SpeedupSource::Default),
        }
    }

    /// Wall seconds of a job of `n` particles over `t0s` t0 run on `threads` threads: its CPU
    /// seconds on one thread over the speedup at `threads`.
    pub fn wall_seconds(&self, film: &str, phi: f64, n: f64, t0s: f64, threads: usize) -> f64 {
        self.seconds(film, phi, n, t0s) / self.speedup(threads).0
    }

    /// The speedup at `threads`, in words (empty for one thread).
    pub fn describe_speedup(&self, threads: usize) -> String {
        match self.speedup(threads) {
            (_, SpeedupSource::One) => String::new(),
            (s, SpeedupSource::Store(jobs)) => format!(
                "{threads} threads per job at {s:.2} times the speed of one, as measured on {jobs} of the store's jobs"
            ),
            (s, SpeedupSource::Default) => format!(
                "{threads} threads per job at {s:.2} times the speed of one (the default speedup: no job of the store ran on {threads})"
            ),
        }
    }

    /// CPU seconds per particle per t0 of a film at phi and n, and where the figure comes
    /// from. A film without finished jobs takes the other film's law.
    pub fn per_particle_t0(&self, film: &str, phi: f64, n: f64) -> (f64, Source) {
        if let Some((_, l)) = self.films.iter().find(|(f, _)| f == film) {
            return (l.at(phi, n), Source::Film(l.jobs));
        }
        if let Some((_, l)) = self.films.iter().max_by_key(|(_, l)| l.jobs) {
            return (l.at(phi, n), Source::OtherFilm(l.jobs));
        }
        (
            DEFAULT_COST_PHI / phi * (n / N_REF).powf(DEFAULT_N_EXPONENT),
            Source::Default,
        )
    }

    /// CPU seconds of `n` particles over `t0s` t0 of simulated time.
    pub fn seconds(&self, film: &str, phi: f64, n: f64, t0s: f64) -> f64 {
        self.per_particle_t0(film, phi, n).0 * n * t0s
    }

    /// Where the model's figures come from, in words.
    pub fn describe(&self) -> String {
        if self.films.is_empty() {
            return format!(
                "the default cost model ({DEFAULT_COST_PHI:e} / phi x (N / {N_REF})^{DEFAULT_N_EXPONENT} CPU-s per particle per t0): no job is done yet"
            );
        }
        let parts: Vec<String> = self
            .films
            .iter()
            .map(|(f, l)| {
                format!(
                    "{f} {:.3e} phi^{:.2} (N / {N_REF})^{:.2} CPU-s per particle per t0 ({} jobs)",
                    l.a, l.b, l.c, l.jobs
                )
            })
            .collect();
        format!(
            "a cost model fitted to the store's finished jobs: {}",
            parts.join("; ")
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default speedups are the measured ones at their K, interpolated between, held
    /// past 16; one thread is 1.
    #[test]
    fn default_speedups_interpolate_the_measured_ones() {
        assert_eq!(default_speedup(1), 1.0);
        assert_eq!(default_speedup(2), 0.78);
        assert!((default_speedup(3) - (0.78 + 1.16) / 2.0).abs() < 1e-12);
        assert_eq!(default_speedup(8), 1.22);
        assert_eq!(default_speedup(200), 1.15);
        let m = CostModel::default();
        assert_eq!(m.speedup(1), (1.0, SpeedupSource::One));
        assert_eq!(m.speedup(2), (0.78, SpeedupSource::Default));
        assert!(m.describe_speedup(1).is_empty());
        assert!(m.describe_speedup(2).contains("default"));
    }

    /// A store's jobs of two threads give the speedup at two: the one-thread law's CPU for
    /// their work over their wall time. A wall time is that CPU over the speedup.
    #[test]
    fn speedups_are_measured_on_the_stores_threaded_jobs() {
        // 2e-4 CPU-s per particle per t0 at phi = 0.02, N = 1000.
        let m = CostModel::fit(&[done("thin", 0.02, 4, 2e-4)]);
        let serial = m.seconds("thin", 0.02, 1000.0, 5.0);
        let threaded = |film: &str, wall: f64| DoneThreaded {
            film: film.into(),
            phi: 0.02,
            n: 1000,
            threads: 2,
            jobs: 2,
            wall_seconds: wall,
            work: 2.0 * 1000.0 * 5.0,
        };
        // Two jobs of `serial` CPU each took 1.6 x serial of wall together: 1.25 times as fast.
        let m = m.with_threaded(&[threaded("thin", 1.6 * serial)]);
        let (s, source) = m.speedup(2);
        assert!((s - 1.25).abs() < 1e-9, "{s}");
        assert_eq!(source, SpeedupSource::Store(2));
        assert!((m.wall_seconds("thin", 0.02, 1000.0, 5.0, 2) - serial / 1.25).abs() < 1e-9);
        assert_eq!(m.speedup(4).1, SpeedupSource::Default);
        assert!(m.describe_speedup(2).contains("measured on 2"));
        // A film with no one-thread law of its own measures nothing.
        let m =
            CostModel::fit(&[done("thin", 0.02, 4, 2e-4)]).with_threaded(&[threaded("thick", 1.0)]);
        assert_eq!(m.speedup(2).1, SpeedupSource::Default);
    }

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
    /// jobs borrows the other's law; an empty store falls back to the default; with two sizes
    /// the N exponent is fitted.
    #[test]
    fn the_law_by_hand() {
        let m = CostModel::fit(&[
            done("thick", 0.01, 3, 4e-3),
            done("thick", 0.02, 3, 2e-3),
            done("thick", 0.04, 1, 1e-3),
        ]);
        // One size (1000): the default N exponent, referred to 2000.
        // One size (1000): N's exponent is the default; twice the size costs 2^0.2 more.
        let twice = m.per_particle_t0("thick", 0.005, 2000.0).0;
        assert!((twice / (8e-3 * 2f64.powf(DEFAULT_N_EXPONENT)) - 1.0).abs() < 1e-12);
        let (c, src) = m.per_particle_t0("thin", 0.02, 1000.0);
        assert!((c / 2e-3 - 1.0).abs() < 1e-12);
        assert_eq!(src, Source::OtherFilm(7));
        assert!((m.seconds("thick", 0.02, 1000.0, 10.0) - 2e-3 * 1000.0 * 10.0).abs() < 1e-9);
        let one = CostModel::fit(&[done("thin", 0.02, 2, 1.5e-3)]);
        assert!((one.per_particle_t0("thin", 0.04, 1000.0).0 / 0.75e-3 - 1.0).abs() < 1e-12);
        let none = CostModel::fit(&[]);
        assert_eq!(
            none.per_particle_t0("thin", 0.02, N_REF),
            (DEFAULT_COST_PHI / 0.02, Source::Default)
        );
        assert!(none.describe().contains("no job is done yet"));
        // The slope is held in [-2, 0]: a cost rising with phi is not extrapolated.
        let rising = CostModel::fit(&[done("thin", 0.01, 1, 1e-3), done("thin", 0.02, 1, 4e-3)]);
        assert_eq!(rising.films[0].1.b, 0.0);
        // Two sizes and two phi: cost = 1e-5 / phi x (n / 2000)^0.25 found again.
        let law = |phi: f64, n: f64| 1e-5 / phi * (n / N_REF).powf(0.25);
        let pts: Vec<(f64, f64, f64, i64)> = [
            (0.01, 500.0),
            (0.02, 500.0),
            (0.01, 8000.0),
            (0.04, 32000.0),
        ]
        .iter()
        .map(|&(phi, n)| (phi, n, law(phi, n), 2))
        .collect();
        let l = fit_law(&pts).unwrap();
        assert!(
            (l.b + 1.0).abs() < 1e-9
                && (l.c - 0.25).abs() < 1e-9
                && (l.a / 1e-5 - 1.0).abs() < 1e-9,
            "{l:?}"
        );
        assert_eq!(l.jobs, 8);
        // One phi, two sizes: the N exponent fitted, phi's slope -1.
        let l = fit_law(&[
            (0.02, 500.0, law(0.02, 500.0), 1),
            (0.02, 4000.0, law(0.02, 4000.0), 1),
        ])
        .unwrap();
        assert!(
            (l.b + 1.0).abs() < 1e-12 && (l.c - 0.25).abs() < 1e-9,
            "{l:?}"
        );
    }

    /// Points that cannot be fitted (phi, n or cost zero, a cost that is not finite, no jobs)
    /// are left out: the law of the good points is found again.
    #[test]
    fn points_that_cannot_be_fitted_are_left_out() {
        let law = |phi: f64, n: f64| 2e-5 / phi * (n / N_REF).powf(0.3);
        let good: Vec<(f64, f64, f64, i64)> = [(0.01, 500.0), (0.03, 500.0), (0.01, 8000.0)]
            .iter()
            .map(|&(phi, n)| (phi, n, law(phi, n), 1))
            .collect();
        let clean = fit_law(&good).unwrap();
        let mut bad = good.clone();
        bad.extend([
            (0.0, 500.0, 1e-3, 1),
            (0.02, 0.0, 1e-3, 1),
            (0.02, 500.0, 0.0, 1),
            (0.02, 500.0, f64::INFINITY, 1),
            (0.02, 500.0, 5.0, 0),
        ]);
        let l = fit_law(&bad).unwrap();
        assert_eq!((l.a, l.b, l.c), (clean.a, clean.b, clean.c));
        assert!(
            (l.b + 1.0).abs() < 1e-9 && (l.c - 0.3).abs() < 1e-9,
            "{l:?}"
        );
        assert_eq!(
            l.jobs,
            3 + 5 - 1 + 1 - 1,
            "the weight counts every point given"
        );
    }

    /// phi and N doubling together (one line in the plane): N's exponent is held at its default
    /// and phi's slope fitted along the line with it, exactly.
    #[test]
    fn phi_and_n_that_vary_together_fit_phi_alone() {
        let law = |phi: f64, n: f64| 3e-5 / phi * (n / N_REF).powf(DEFAULT_N_EXPONENT);
        let pts: Vec<(f64, f64, f64, i64)> = [(0.01, 500.0), (0.02, 1000.0), (0.04, 2000.0)]
            .iter()
            .map(|&(phi, n)| (phi, n, law(phi, n), 1))
            .collect();
        let l = fit_law(&pts).unwrap();
        assert!(
            (l.b + 1.0).abs() < 1e-9
                && l.c == DEFAULT_N_EXPONENT
                && (l.a / 3e-5 - 1.0).abs() < 1e-9,
            "{l:?}"
        );
    }

    /// Each film is fitted to its own jobs only.
    #[test]
    fn each_film_has_its_own_law() {
        let m = CostModel::fit(&[
            done("thick", 0.01, 1, 4e-3),
            done("thick", 0.02, 1, 2e-3),
            done("thin", 0.01, 1, 1e-3),
            done("thin", 0.02, 1, 0.25e-3),
        ]);
        let (thick, thin) = (&m.films[0].1, &m.films[1].1);
        assert_eq!(
            (m.films[0].0.as_str(), m.films[1].0.as_str()),
            ("thick", "thin")
        );
        assert!(
            (thick.b + 1.0).abs() < 1e-9 && (thin.b + 2.0).abs() < 1e-9,
            "{m:?}"
        );
        assert_eq!((thick.jobs, thin.jobs), (2, 2));
    }
}

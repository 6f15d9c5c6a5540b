//! One simulation observed at every sample of the default schedule, all its fits, and the
//! paper's claims judged on them: what `sweep check` runs. Pure, like the rest of
//! [`crate::campaign`]: the caller times it and prints it.

use crate::analysis::observe::{
    Exponents, Fitted, Observation, Windows, exponents, largest_cluster_box_counts, observe,
};
use crate::analysis::schedule::Schedule;
use crate::sim::{ParamError, Params, Sim};
use std::fmt;
use std::str::FromStr;

/// A claim of the paper that a check run is judged on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Check {
    /// t0 / t0_theory within 5 %.
    T0,
    /// D_f by gyration in [1.8, 2.2].
    DF,
    /// xi in [1.6, 2.4].
    Xi,
    /// A percolating cluster found.
    TC,
    /// Late T linear in 1 / ln t.
    Late,
}

/// Every check, in the order they are judged and printed.
pub const ALL_CHECKS: [Check; 5] = [Check::T0, Check::DF, Check::Xi, Check::TC, Check::Late];

impl Check {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Check::T0 => "t0",
            Check::DF => "d_f",
            Check::Xi => "xi",
            Check::TC => "t_c",
            Check::Late => "late",
        }
    }
    /// What the check asks, with its threshold.
    pub fn claim(self) -> &'static str {
        match self {
            Check::T0 => "t0 / t0_theory within 5 %",
            Check::DF => "D_f (gyration) in [1.8, 2.2]",
            Check::Xi => "xi in [1.6, 2.4]",
            Check::TC => "percolating cluster found",
            Check::Late => "late T linear in 1 / ln t (corr > 0.95)",
        }
    }
}

impl fmt::Display for Check {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Check {
    type Err = String;
    fn from_str(s: &str) -> Result<Check, String> {
        ALL_CHECKS
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| format!("unknown check {s:?}: one of t0, d_f, xi, t_c, late"))
    }
}

/// A run observed at every sample, with its fits.
#[derive(Clone, Debug)]
pub struct CheckRun {
    pub params: Params,
    pub t0_theory: f64,
    pub events: u64,
    pub samples: usize,
    pub temperature_final: f64,
    pub exponents: Exponents,
    /// The correlation of T with 1 / ln t over the samples with T < 0.5 dE (None with fewer
    /// than three).
    pub late_correlation: Option<f64>,
    /// The box counts of the largest cluster at the end: (box side, boxes).
    pub final_box_counts: Vec<(f64, u64)>,
}

/// One check judged.
#[derive(Clone, Debug, PartialEq)]
pub struct Verdict {
    pub check: Check,
    pub passed: bool,
    /// The value it was judged on, as text.
    pub got: String,
}

fn value(f: &Fitted) -> Option<f64> {
    match f {
        Fitted::Value(v) => Some(v.value),
        Fitted::Missing { .. } => None,
    }
}

/// Pearson's correlation coefficient of the points (None with fewer than three).
pub fn correlation(p: &[(f64, f64)]) -> Option<f64> {
    if p.len() < 3 {
        return None;
    }
    let n = p.len() as f64;
    let (mx, my) = (
        p.iter().map(|q| q.0).sum::<f64>() / n,
        p.iter().map(|q| q.1).sum::<f64>() / n,
    );
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    let syy: f64 = p.iter().map(|q| (q.1 - my).powi(2)).sum();
    Some(sxy / (sxx * syy).sqrt())
}

/// The late-stage correlation of T with 1 / ln t over the samples with T < 0.5 dE.
pub fn late_correlation(obs: &[Observation]) -> Option<f64> {
    let late: Vec<(f64, f64)> = obs
        .iter()
        .filter(|o| o.temperature < 0.5)
        .map(|o| (1.0 / o.t.ln(), o.temperature))
        .collect();
    correlation(&late)
}

/// Why a check run stopped.
#[derive(Debug, thiserror::Error)]
pub enum CheckError<E: std::error::Error + 'static> {
    #[error("cannot set up the simulation: {0}")]
    Params(#[source] ParamError),
    /// What the caller's `on_sample` returned.
    #[error(transparent)]
    Sample(E),
}

/// Runs `params` to `t_end_t0` closed-form t0, observing at every sample of the default
/// schedule (each observation handed to `on_sample` as it is made; an error there stops the
/// run), then fits everything.
pub fn check<E: std::error::Error + 'static>(
    params: &Params,
    t_end_t0: f64,
    on_sample: impl FnMut(&Observation) -> Result<(), E>,
) -> Result<CheckRun, CheckError<E>> {
    check_on(params, t_end_t0, 1, on_sample)
}

/// [`check`] with the simulation on `threads` threads: the same run to the last bit.
pub fn check_on<E: std::error::Error + 'static>(
    params: &Params,
    t_end_t0: f64,
    threads: usize,
    mut on_sample: impl FnMut(&Observation) -> Result<(), E>,
) -> Result<CheckRun, CheckError<E>> {
    let t0 = params.t0_theory();
    let mut sim = Sim::new(params).map_err(CheckError::Params)?;
    sim.set_threads(threads);
    let mut obs = vec![];
    for ts in Schedule::default().times(t0, t_end_t0 * t0) {
        sim.advance_to(ts);
        let o = observe(&sim.snapshot());
        on_sample(&o).map_err(CheckError::Sample)?;
        obs.push(o);
    }
    let boxes = largest_cluster_box_counts(&sim.snapshot());
    let e = exponents(&obs, &boxes, t0, params.temperature0, &Windows::default());
    Ok(CheckRun {
        params: params.clone(),
        t0_theory: t0,
        events: sim.counts().total(),
        samples: obs.len(),
        temperature_final: sim.temperature(),
        exponents: e,
        late_correlation: late_correlation(&obs),
        final_box_counts: boxes,
    })
}

impl CheckRun {
    /// Every check of [`ALL_CHECKS`] judged against the paper's thresholds.
    pub fn verdicts(&self) -> Vec<Verdict> {
        let e = &self.exponents;
        let t0 = self.t0_theory;
        let ratio = value(&e.t0).map(|v| v / t0);
        let corr = self.late_correlation;
        ALL_CHECKS
            .into_iter()
            .map(|check| {
                let (passed, got) = match check {
                    Check::T0 => (
                        ratio.is_some_and(|r| (r - 1.0).abs() < 0.05),
                        format!("{ratio:?}"),
                    ),
                    Check::DF => (
                        value(&e.d_f).is_some_and(|d| (1.8..=2.2).contains(&d)),
                        format!("{:?}", value(&e.d_f)),
                    ),
                    Check::Xi => (
                        value(&e.xi).is_some_and(|x| (1.6..=2.4).contains(&x)),
                        format!("{:?}", value(&e.xi)),
                    ),
                    Check::TC => (
                        e.t_c.is_some(),
                        format!(
                            "t_c = {:?}, box-long from {:?} (in t0)",
                            e.t_c.map(|t| t / t0),
                            e.t_c_long.as_ref().ok().map(|t| t / t0)
                        ),
                    ),
                    Check::Late => (corr.is_some_and(|c| c > 0.95), format!("{corr:?}")),
                };
                Verdict { check, passed, got }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn correlation_by_hand() {
        assert_eq!(correlation(&[(0.0, 1.0), (1.0, 2.0)]), None);
        let up = correlation(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)]).unwrap();
        assert!((up - 1.0).abs() < 1e-15, "{up}");
        let down = correlation(&[(0.0, 5.0), (1.0, 3.0), (2.0, 1.0)]).unwrap();
        assert!((down + 1.0).abs() < 1e-15, "{down}");
        // x = 0, 1, 2, 3 and y = 1, 0, 0, 1: no linear trend.
        let none = correlation(&[(0.0, 1.0), (1.0, 0.0), (2.0, 0.0), (3.0, 1.0)]).unwrap();
        assert!(none.abs() < 1e-15, "{none}");
        // By hand: x = 0, 1, 2, y = 0, 2, 1: sxy = 1, sxx = 2, syy = 2, r = 1/2.
        let half = correlation(&[(0.0, 0.0), (1.0, 2.0), (2.0, 1.0)]).unwrap();
        assert!((half - 0.5).abs() < 1e-15, "{half}");
    }

    #[test]
    fn checks_parse_by_their_names() {
        for c in ALL_CHECKS {
            assert_eq!(c.name().parse::<Check>(), Ok(c));
        }
        assert!("tc".parse::<Check>().unwrap_err().contains("t_c"));
    }

    /// A short hot run: every verdict is there, in order; t0 is not reached so no fit of it
    /// passes, and no cluster percolates.
    #[test]
    fn a_short_run_is_judged_on_every_check() {
        let p = Params {
            n: 200,
            ..Params::default()
        };
        let mut seen = 0;
        let run = check(&p, 0.05, |_| {
            seen += 1;
            Ok::<(), std::io::Error>(())
        })
        .unwrap();
        assert_eq!(seen, run.samples);
        assert!(run.samples > 0 && run.events > 0);
        let v = run.verdicts();
        assert_eq!(v.iter().map(|v| v.check).collect::<Vec<_>>(), ALL_CHECKS);
        let tc = &v[3];
        assert!(
            !tc.passed && tc.got == "t_c = None, box-long from None (in t0)",
            "{tc:?}"
        );
        // On two threads: the same run.
        let two = check_on(&p, 0.05, 2, |_| Ok::<(), std::io::Error>(())).unwrap();
        assert_eq!(two.events, run.events);
        assert_eq!(
            two.temperature_final.to_bits(),
            run.temperature_final.to_bits()
        );
    }
}

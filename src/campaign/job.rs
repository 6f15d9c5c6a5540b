//! One job: a simulation's parameters with everything that decides its stored results, and its id.

use crate::analysis::observe::Windows;
use crate::analysis::schedule::Schedule;
use crate::sim::Params;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// How a job is run and fitted, shared by every grid point of a sweep file: stored once per
/// campaign plan (table `run_configs`), not once per job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// End time in multiples of t0_theory.
    pub t_end_t0: f64,
    pub schedule: Schedule,
    /// Stop at the first sample with T below this (the late stage reached).
    pub stop_temperature: Option<f64>,
    pub windows: Windows,
    /// Frames (positions, velocities, clusters) are stored at the first sample at or after each
    /// of these times (in t0), and always at the end. Left out of the canonical text when empty,
    /// so job ids planned before this key existed stay the same.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub snapshots_t0: Vec<f64>,
}

impl RunConfig {
    /// Canonical JSON text (fields in declaration order, shortest round-trip floats).
    pub fn canonical(&self) -> String {
        serde_json::to_string(self).expect("a run config serialises")
    }
    /// The config's id: 16 hex digits of SHA-256 over its canonical text.
    pub fn id(&self) -> String {
        hash(b"sweep-run-config-v1\n", &self.canonical())
    }
}

/// Everything that determines a job's samples and fits: two jobs with equal specs store equal
/// results, so the spec's hash is the job's id.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JobSpec {
    pub params: Params,
    pub run: RunConfig,
}

fn hash(domain: &[u8], text: &str) -> String {
    let mut h = Sha256::new();
    h.update(domain);
    h.update(text.as_bytes());
    let digest = h.finalize();
    digest[..8].iter().map(|b| format!("{b:02x}")).collect()
}

impl JobSpec {
    /// The canonical text of the spec: JSON with the fields in declaration order and floats in
    /// their shortest round-trip form, so the same spec always gives the same bytes.
    pub fn canonical(&self) -> String {
        serde_json::to_string(self).expect("a job spec serialises")
    }

    /// The job id: the first 16 hex digits (64 bits) of SHA-256 over a versioned canonical text.
    /// Collisions are negligible (p ~ 3e-10 for 10^5 jobs).
    pub fn id(&self) -> String {
        hash(b"sweep-job-v1\n", &self.canonical())
    }

    pub fn t0_theory(&self) -> f64 {
        self.params.t0_theory()
    }

    /// The sample indices at which frames are stored: the first sample at or after each
    /// requested time, and the last sample.
    pub fn snapshot_indices(&self) -> Vec<usize> {
        let times = self.sample_times();
        let t0 = self.t0_theory();
        let mut out: Vec<usize> = self
            .run
            .snapshots_t0
            .iter()
            .filter_map(|&x| times.iter().position(|&t| t >= x * t0 * (1.0 - 1e-12)))
            .collect();
        if !times.is_empty() {
            out.push(times.len() - 1);
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The sample times of the job (a pure function of the spec).
    pub fn sample_times(&self) -> Vec<f64> {
        let t0 = self.t0_theory();
        self.run.schedule.times(t0, self.run.t_end_t0 * t0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> JobSpec {
        JobSpec {
            params: Params::default(),
            run: RunConfig {
                t_end_t0: 3.0,
                schedule: Schedule::default(),
                stop_temperature: None,
                windows: Windows::default(),
                snapshots_t0: vec![],
            },
        }
    }

    /// Frames by hand: samples at 0.1, 1 and 5 t0 (one per decade from 0.1 t0, no band, to
    /// 5 t0); frames asked at 0.05, 0.5, 1, 3 and 7 t0 fall on the first sample at or after
    /// each (7 t0 is past the end), and the last sample always has one.
    #[test]
    fn frames_are_stored_at_the_first_sample_at_or_after_each_time_and_at_the_end() {
        let mut s = spec();
        s.run.t_end_t0 = 5.0;
        s.run.schedule = Schedule {
            start_t0: 0.1,
            per_decade: 1,
            band_lo_t0: 0.0,
            band_hi_t0: 0.0,
            band_samples: 0,
        };
        let t0 = s.t0_theory();
        assert_eq!(s.sample_times(), vec![0.1 * t0, 0.1 * t0 * 10.0, 5.0 * t0]);
        s.run.snapshots_t0 = vec![0.05, 0.5, 3.0, 7.0];
        assert_eq!(s.snapshot_indices(), vec![0, 1, 2]);
        s.run.snapshots_t0 = vec![0.5];
        assert_eq!(s.snapshot_indices(), vec![1, 2]);
        s.run.snapshots_t0 = vec![];
        assert_eq!(s.snapshot_indices(), vec![2], "the end alone");
        // A sample meant to be on t0 may land an ulp below it (0.01 t0 x 10^2): a frame asked
        // at 1 t0 is still stored there, not at the next sample.
        s.run.schedule = Schedule::default();
        s.run.snapshots_t0 = vec![1.0];
        let mut below = 0;
        for k in 0..200 {
            s.params.phi = 0.005 + 0.0002 * k as f64;
            let (t0, times) = (s.t0_theory(), s.sample_times());
            let at = s.snapshot_indices()[0];
            assert!(
                (times[at] / t0 - 1.0).abs() < 1e-9,
                "phi {}: frame at {} t0",
                s.params.phi,
                times[at] / t0
            );
            below += (times[at] < t0) as usize;
        }
        assert!(
            below > 0,
            "no t0 whose sample lands below it: the case is not tested"
        );
    }

    /// Ids pinned across builds: a change of `canonical()` (a renamed field, a new default that
    /// is written out, another float format) would re-id every planned job, so that it could
    /// no longer be found in an existing store. If one of these changes, it is a migration to
    /// plan, not an accident.
    #[test]
    fn job_ids_are_pinned() {
        let thick = {
            let mut s = spec();
            s.params.film = crate::sim::Film::Thick;
            s.params.phi = 0.039;
            s.params.n = 500;
            s.params.seed = 3;
            s
        };
        let windows = {
            let mut s = spec();
            s.run.windows.gamma_from_t_c = true;
            s.run.snapshots_t0 = vec![1.0, 4.0];
            s.run.stop_temperature = Some(0.09);
            s
        };
        let got = [spec().id(), thick.id(), windows.id(), spec().run.id()];
        assert_eq!(
            got,
            [
                "26a69218b7c305be",
                "fd16da1b7b6c46f8",
                "e30465534652a0a0",
                "5b224709383f2860"
            ]
        );
    }

    #[test]
    fn the_id_is_a_stable_hash_of_every_field() {
        let a = spec();
        assert_eq!(a.id().len(), 16);
        assert_eq!(a.id(), spec().id());
        let back: JobSpec = serde_json::from_str(&a.canonical()).unwrap();
        assert_eq!(back.id(), a.id(), "the canonical text round-trips");
        let mut b = spec();
        b.params.seed = 2;
        assert_ne!(a.id(), b.id());
        let mut c = spec();
        c.run.windows.t0_min_temperature = 4.0;
        assert_ne!(a.id(), c.id());
        let mut e = spec();
        e.run.snapshots_t0 = vec![1.0];
        assert_ne!(a.id(), e.id());
        assert!(!a.canonical().contains("snapshots_t0"), "absent when empty");
        let mut f = spec();
        f.run.windows.gamma_from_t_c = true;
        assert_ne!(a.id(), f.id());
        assert!(!a.canonical().contains("gamma_from_t_c"), "absent when off");
        let mut d = spec();
        d.params.phi = f64::from_bits(d.params.phi.to_bits() + 1);
        assert_ne!(a.id(), d.id(), "one ulp of phi is another job");
    }
}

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
    /// A run to `t_end_t0` (in t0) with the defaults of a sweep file's `[run]` table: the
    /// default schedule and windows, no stopping temperature, no frames but the end's.
    pub fn ending_at(t_end_t0: f64) -> RunConfig {
        RunConfig {
            t_end_t0,
            schedule: Schedule::default(),
            stop_temperature: None,
            windows: Windows::default(),
            snapshots_t0: vec![],
        }
    }
    /// Canonical JSON text (fields in declaration order, shortest round-trip floats).
    pub fn canonical(&self) -> String {
        serde_json::to_string(self).expect("a run config serialises")
    }
    /// The config's id: 16 hex digits of SHA-256 over its canonical text.
    pub fn id(&self) -> String {
        hash(b"sweep-run-config-v1\n", &self.canonical())
    }
}

/// A job to run: its identity (the physics and the sample schedule) and how far to run it and
/// how to fit it (the rest of the run config, which campaigns sharing the job may set apart).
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

/// What a job is: two specs with equal identities run the same trajectory and sample it at the
/// same times, whatever their ends, stopping rules, fit windows or frames.
#[derive(Serialize)]
struct Identity<'a> {
    params: &'a Params,
    schedule: &'a Schedule,
}

impl RunConfig {
    /// Whether running to `self` goes further than running to `other`: a later end, or the same
    /// end with a lower stopping temperature (none is lowest).
    pub fn goes_beyond(&self, other: &RunConfig) -> bool {
        let stop = |r: &RunConfig| r.stop_temperature.unwrap_or(f64::NEG_INFINITY);
        self.t_end_t0 > other.t_end_t0
            || (self.t_end_t0 == other.t_end_t0 && stop(self) < stop(other))
    }

    /// The config a job shared by two configs is run to: the later end, the lower stopping
    /// temperature (none if either has none), every frame either asks for, and the fit windows
    /// of `self` (each campaign's fits are made with its own windows in any case).
    pub fn furthest(&self, other: &RunConfig) -> RunConfig {
        let stop_temperature = match (self.stop_temperature, other.stop_temperature) {
            (Some(a), Some(b)) => Some(a.min(b)),
            _ => None,
        };
        let mut snapshots_t0: Vec<f64> = self
            .snapshots_t0
            .iter()
            .chain(&other.snapshots_t0)
            .copied()
            .collect();
        snapshots_t0.sort_by(f64::total_cmp);
        snapshots_t0.dedup();
        RunConfig {
            t_end_t0: self.t_end_t0.max(other.t_end_t0),
            schedule: self.schedule.clone(),
            stop_temperature,
            windows: self.windows.clone(),
            snapshots_t0,
        }
    }
}

impl JobSpec {
    /// The canonical text of the spec: JSON with the fields in declaration order and floats in
    /// their shortest round-trip form, so the same spec always gives the same bytes.
    pub fn canonical(&self) -> String {
        serde_json::to_string(self).expect("a job spec serialises")
    }

    /// The job id: the first 16 hex digits (64 bits) of SHA-256 over the versioned canonical
    /// text of the job's identity (its `Params` and sample `Schedule`), so that the end, the
    /// stopping rule, the windows and the frames of a campaign can change without making another
    /// job. Collisions are negligible (p ~ 3e-10 for 10^5 jobs).
    pub fn id(&self) -> String {
        let identity = Identity {
            params: &self.params,
            schedule: &self.run.schedule,
        };
        let text = serde_json::to_string(&identity).expect("a job identity serialises");
        hash(b"sweep-job-v2\n", &text)
    }

    /// The id this spec had in stores before schema 7, when the whole run config was hashed:
    /// used to migrate those stores and to recognise their checkpoints.
    pub fn legacy_id(&self) -> String {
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

    /// Ids pinned across builds: a change of the identity's text (a renamed field, a new
    /// default that is written out, another float format) would re-id every planned job, so
    /// that it could no longer be found in an existing store. If one of these changes, it is a
    /// migration to plan, not an accident. The legacy ids (before schema 7) are pinned too: the
    /// migration of older stores maps them.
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
        let legacy = [spec().legacy_id(), thick.legacy_id(), windows.legacy_id()];
        assert_eq!(
            legacy,
            ["26a69218b7c305be", "fd16da1b7b6c46f8", "e30465534652a0a0"]
        );
        assert_eq!(spec().run.id(), "5b224709383f2860");
        let got = [spec().id(), thick.id(), windows.id()];
        assert_eq!(
            got,
            ["6fb820f510fe44a9", "beaee58437ca2c3e", "6fb820f510fe44a9"]
        );
        assert_eq!(
            windows.id(),
            spec().id(),
            "windows, frames and stop: one job"
        );
    }

    #[test]
    fn the_id_is_a_stable_hash_of_the_physics_and_the_schedule() {
        let a = spec();
        assert_eq!(a.id().len(), 16);
        assert_eq!(a.id(), spec().id());
        let back: JobSpec = serde_json::from_str(&a.canonical()).unwrap();
        assert_eq!(back.id(), a.id(), "the canonical text round-trips");
        let mut b = spec();
        b.params.seed = 2;
        assert_ne!(a.id(), b.id());
        let mut d = spec();
        d.params.phi = f64::from_bits(d.params.phi.to_bits() + 1);
        assert_ne!(a.id(), d.id(), "one ulp of phi is another job");
        let mut g = spec();
        g.run.schedule.per_decade += 1;
        assert_ne!(a.id(), g.id(), "another schedule is another job");
        let mut r = spec();
        r.params.restitution = 0.95;
        assert_ne!(a.id(), r.id());
        // How far and how a job is fitted is not what it is.
        let mut c = spec();
        c.run.windows.t0_min_temperature = 4.0;
        c.run.t_end_t0 = 52.0;
        c.run.stop_temperature = Some(0.05);
        c.run.snapshots_t0 = vec![1.0];
        c.run.windows.gamma_from_t_c = true;
        assert_eq!(a.id(), c.id());
        assert_ne!(
            a.legacy_id(),
            c.legacy_id(),
            "but they were before schema 7"
        );
        assert!(!a.canonical().contains("snapshots_t0"), "absent when empty");
        assert!(!a.canonical().contains("gamma_from_t_c"), "absent when off");
    }

    #[test]
    fn the_furthest_of_two_configs_runs_far_enough_for_both() {
        let (mut a, mut b) = (spec().run, spec().run);
        a.t_end_t0 = 1.6;
        b.t_end_t0 = 3.2;
        assert!(b.goes_beyond(&a) && !a.goes_beyond(&b) && !a.goes_beyond(&a));
        a.stop_temperature = Some(0.1);
        b.stop_temperature = Some(0.2);
        a.snapshots_t0 = vec![2.0, 1.0];
        b.snapshots_t0 = vec![1.0, 3.0];
        let f = a.furthest(&b);
        assert_eq!(f.t_end_t0, 3.2);
        assert_eq!(f.stop_temperature, Some(0.1));
        assert_eq!(f.snapshots_t0, vec![1.0, 2.0, 3.0]);
        assert_eq!(f.windows, a.windows);
        b.stop_temperature = None;
        assert_eq!(a.furthest(&b).stop_temperature, None, "none is lowest");
        // The same end with a lower stopping temperature goes further.
        let mut c = a.clone();
        c.stop_temperature = Some(0.05);
        assert!(c.goes_beyond(&a) && !a.goes_beyond(&c));
        c.stop_temperature = None;
        assert!(c.goes_beyond(&a));
    }
}

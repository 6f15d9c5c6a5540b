//! Fuzzing of everything `sweep` parses: sweep files, simulator checkpoints, job checkpoints
//! (the runner's envelope), stored frames and shard files. Inputs are valid ones mutated (bits
//! flipped, bytes inserted and cut, numbers replaced by extreme ones) and random bytes. Each
//! input must give a value or a clear error, never a panic (proptest reports a panic as a failure
//! and shrinks it). `SWEEP_FUZZ_CASES` sets the cases per parser (the suite's default is small;
//! `scripts/torture.sh` runs 10^5 per parser and prints the figures of RELIABILITY.md). Each
//! parser must also accept some of the mutated inputs and refuse others, so that both of its
//! paths are exercised (the default seed is fixed, so the counts are too). An
//! allocation failure aborts the process, which proptest cannot catch: `SWEEP_FUZZ_LAST=FILE`
//! writes each sweep-file input there first, so the one that aborted is kept.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use std::cell::RefCell;
use std::collections::BTreeSet;
use sweep::analysis::frame::Frame;
use sweep::campaign::{job::JobSpec, runner, spec};
use sweep::sim::{Params, Sim};

fn cases(default: u32) -> u32 {
    std::env::var("SWEEP_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// One change to an input.
#[derive(Clone, Debug)]
enum Edit {
    Flip(usize, u8),
    Cut(usize),
    Insert(usize, u8),
    /// Replace the run of digits at or after the position with an extreme number.
    Number(usize, usize),
}

const EXTREMES: [&str; 10] = [
    "0",
    "-1",
    "1e308",
    "-0.0",
    "nan",
    "inf",
    "18446744073709551616",
    "4294967297",
    "1e-320",
    "999999999999",
];

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    let edit = prop_oneof![
        (any::<usize>(), 1..=255u8).prop_map(|(p, x)| Edit::Flip(p, x)),
        any::<usize>().prop_map(Edit::Cut),
        (any::<usize>(), any::<u8>()).prop_map(|(p, x)| Edit::Insert(p, x)),
        (any::<usize>(), 0..EXTREMES.len()).prop_map(|(p, k)| Edit::Number(p, k)),
    ];
    prop::collection::vec(edit, 1..6)
}

fn apply(base: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut b = base.to_vec();
    for e in edits {
        if b.is_empty() {
            break;
        }
        match *e {
            Edit::Flip(p, x) => {
                let n = b.len();
                b[p % n] ^= x;
            }
            Edit::Cut(p) => b.truncate(p % b.len()),
            Edit::Insert(p, x) => {
                let n = b.len();
                b.insert(p % (n + 1), x)
            }
            Edit::Number(p, k) => {
                let n = b.len();
                let Some(start) = (p % n..n).find(|&i| b[i].is_ascii_digit()) else {
                    continue;
                };
                let end = (start..n)
                    .find(|&i| !b[i].is_ascii_digit() && b[i] != b'.')
                    .unwrap_or(n);
                b.splice(start..end, EXTREMES[k].bytes());
            }
        }
    }
    b
}

/// Inputs: a valid one mutated (3 in 4) or random bytes.
fn inputs(base: Vec<u8>) -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        3 => edits().prop_map(move |e| apply(&base, &e)),
        1 => prop::collection::vec(any::<u8>(), 0..300),
    ]
}

/// Runs `check` on `cases` inputs, prints the tally (cases, values, distinct errors with
/// numbers blanked out) and requires both: some inputs accepted and some refused.
fn fuzz(
    name: &str,
    default_cases: u32,
    base: Vec<u8>,
    check: impl Fn(&[u8]) -> Result<(), String>,
) {
    let n = cases(default_cases);
    // A fixed seed by default, so that a run is reproducible; the soak varies it.
    let seed: u64 = std::env::var("SWEEP_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1);
    if let Ok(dir) = std::env::var("SWEEP_FUZZ_BASES") {
        std::fs::write(format!("{dir}/{}.bin", name.replace(' ', "-")), &base).unwrap();
    }
    let errors = RefCell::new(BTreeSet::new());
    let ok = RefCell::new(0u64);
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: n,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &bytes),
    );
    runner
        .run(&inputs(base), |input| {
            match check(&input) {
                Ok(()) => *ok.borrow_mut() += 1,
                Err(e) if e.is_empty() => {
                    return Err(TestCaseError::fail("an error without a message"));
                }
                Err(e) => {
                    let shape: String = e
                        .chars()
                        .map(|c| if c.is_ascii_digit() { '#' } else { c })
                        .collect::<String>()
                        .split('#')
                        .filter(|s| !s.is_empty())
                        .collect::<Vec<_>>()
                        .join("#");
                    errors
                        .borrow_mut()
                        .insert(shape.chars().take(90).collect::<String>());
                }
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let (accepted, distinct) = (*ok.borrow(), errors.borrow().len());
    eprintln!(
        "fuzz {name}: {n} cases (seed {seed}), 0 panics, {accepted} accepted, {distinct} distinct errors"
    );
    if n >= 100 {
        assert!(
            accepted > 0 && distinct > 0,
            "fuzz {name}: {accepted} accepted and {distinct} kinds of error over {n} cases: \
             both paths of the parser must be exercised"
        );
    }
}

const SWEEP_FILE: &str = include_str!("../../sweeps/quick.toml");

#[test]
fn sweep_files() {
    fuzz("sweep files", 2000, SWEEP_FILE.as_bytes().to_vec(), |b| {
        let text = String::from_utf8_lossy(b);
        if let Ok(p) = std::env::var("SWEEP_FUZZ_LAST") {
            std::fs::write(p, text.as_bytes()).unwrap();
        }
        match spec::parse("f.toml", &text) {
            Ok(c) => {
                // What planning and running read of a campaign must be computable too.
                for j in c.jobs.iter().take(3) {
                    let _ = j.id();
                    let times = j.sample_times();
                    assert!(!times.is_empty());
                }
                Ok(())
            }
            Err(e) => {
                let text = e.to_string();
                assert!(text.starts_with("f.toml:"), "{text}");
                Err(text)
            }
        }
    });
}

fn small_gas() -> Sim {
    let mut sim = Sim::new(&Params {
        n: 40,
        phi: 0.05,
        ..Params::default()
    })
    .unwrap();
    sim.advance_events(3000);
    sim
}

#[test]
fn simulator_checkpoints() {
    // Restoring never panics, and a state it accepts passes every invariant. (Running such a
    // state is another matter: a flip in the low bits of a position, below the checks'
    // tolerances, can leave a bonded pair a rounding beyond d_c, which only the checksum that
    // the store keeps can catch; see RELIABILITY.md.)
    fuzz(
        "simulator checkpoints",
        2000,
        small_gas().checkpoint(),
        |b| match Sim::restore(b) {
            Ok(sim) => {
                sim.validate().unwrap();
                Ok(())
            }
            Err(e) => Err(e.to_string()),
        },
    );
}

#[test]
fn frames() {
    let snap = small_gas().snapshot();
    fuzz(
        "frames",
        2000,
        Frame::of(&snap).encode(),
        |b| match Frame::decode(b) {
            Ok(f) => {
                let _ = f.to_xyz(false, "");
                let _ = f.to_xyz(true, "");
                Ok(())
            }
            Err(e) => Err(e.to_string()),
        },
    );
}

/// The runner's envelope (job state and simulator), through `runner::inspect`, which decodes a
/// checkpoint as `runner::run` resumes it.
#[test]
fn job_checkpoints() {
    let spec: JobSpec = {
        let text = "name = \"j\"\n[grid]\nfilm = \"thin\"\nphi = \"5%\"\nn = 40\nseed = 1\n[run]\nt_end_t0 = 0.05\n";
        spec::parse("j.toml", text).unwrap().jobs.remove(0)
    };
    struct Keep(Option<Vec<u8>>);
    impl runner::Sink for Keep {
        fn sample(
            &mut self,
            _: usize,
            _: &sweep::analysis::observe::Observation,
            _: &sweep::sim::EventCounts,
        ) {
        }
        fn checkpoint(&mut self, _: usize, state: Vec<u8>) {
            self.0.get_or_insert(state);
        }
        fn wants_checkpoint(&mut self) -> bool {
            self.0.is_none()
        }
    }
    let mut keep = Keep(None);
    let _ = runner::run(&spec, None, &mut keep).unwrap();
    let base = keep.0.expect("the job checkpointed");
    fuzz("job checkpoints", 2000, base, |b| {
        match runner::inspect(&spec, b) {
            Ok(_) => Ok(()),
            Err(e) => Err(e.to_string()),
        }
    });
}

/// The merged results a shard must carry over exactly: its done jobs, samples and fits.
const MERGED: &str = "select j.job_id, j.state, s.idx, s.t, s.temperature, s.n_clusters, s.events, \
     (select group_concat(name || '=' || coalesce(value, 'null'), ',') from fits f where f.job_id = j.job_id) \
     from jobs j join samples s using (job_id) where j.state = 'done' order by j.job_id, s.idx";

/// Shard files: a real shard's bytes mutated, given to `merge` in a fresh copy of the main store.
/// Merging either refuses, naming the shard, or merges exactly what the shard holds; it never
/// panics. (SQLite parses the
/// file; the merge examines it first: integrity, checksums, done jobs complete.)
#[test]
fn shard_files() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("s.toml");
    std::fs::write(
        &f,
        "name = \"s\"\n[grid]\nfilm = \"thin\"\nphi = \"5%\"\nn = 40\nseed = [1, 2]\n[run]\nt_end_t0 = 0.3\n",
    )
    .unwrap();
    let (main, whole) = (
        dir.path().join("main.sqlite"),
        dir.path().join("whole.sqlite"),
    );
    let rt = super::util::rt();
    rt.block_on(async {
        super::util::planned(&main, &f).await.close().await;
        let w = super::util::planned(&whole, &f).await;
        super::util::run(&w, &sweep::exec::RunOptions::new(None)).await;
        w.close().await;
    });
    let (main_bytes, shard_bytes) = (
        std::fs::read(&main).unwrap(),
        std::fs::read(&whole).unwrap(),
    );
    let (m, s) = (dir.path().join("m.sqlite"), dir.path().join("shard.sqlite"));
    fuzz("shard files", 200, shard_bytes, |b| {
        for p in [&m, &s] {
            for ext in ["-wal", "-shm"] {
                let _ = std::fs::remove_file(format!("{}{ext}", p.display()));
            }
        }
        std::fs::write(&m, &main_bytes).unwrap();
        std::fs::write(&s, b).unwrap();
        rt.block_on(async {
            let store = sweep::store::open(&m, false).await.unwrap();
            let r = store.merge(&s).await;
            let merged = match r {
                Ok(_) => Some(super::util::rows(&store, MERGED).await),
                Err(_) => None,
            };
            store.close().await;
            match r {
                Ok(_) => {
                    // What was merged is what the shard holds, row for row.
                    let shard = sweep::store::open_read_only(&s).await.unwrap();
                    let held = super::util::rows(&shard, MERGED).await;
                    shard.close().await;
                    assert_eq!(merged.unwrap(), held, "an accepted shard merged otherwise");
                    Ok(())
                }
                Err(e) => {
                    let text = e.to_string();
                    assert!(!text.is_empty());
                    Err(text.replace(&s.display().to_string(), "SHARD"))
                }
            }
        })
    });
}

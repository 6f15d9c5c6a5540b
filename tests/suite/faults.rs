//! Faults a campaign meets on real machines, through the real binary: runners killed with
//! SIGKILL at random moments (in checkpoints and sample writes too), one or both of two at a
//! time; the result must be every job done, each sample stored once, the store sound
//! (`sweep doctor`), and the results of an uninterrupted run. `SWEEP_KILLS` sets the number of
//! kills (the suite: 5; `scripts/torture.sh`: 100), `SWEEP_KILL_SEED` the seed of the moments.

use super::campaign::{assert_doctor_clean, csv, frames, ok, results, scalar, stderr, sweep};
use rand::{RngExt, SeedableRng};
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

fn env(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

const CAMPAIGN: &str = "name = \"kills\"\n[grid]\nfilm = [\"thin\", \"thick\"]\nphi = \"3.9%\"\nn = 300\nseed = [1, 2, 3]\n[run]\nt_end_t0 = 2.0\nsnapshots_t0 = [1.0]\n";

fn runner(db: &Path) -> Child {
    sweep(db)
        .args([
            "run",
            "--workers",
            "1",
            "--checkpoint-every",
            "0.05",
            "--no-progress",
        ])
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

fn running(db: &Path) -> u64 {
    scalar(db, "select count(*) from jobs where state = 'running'")
        .parse()
        .unwrap()
}

/// Running jobs claimed by the process `pid` (a claim reads `host/pid/stamp`).
fn claims_of(db: &Path, pid: u32) -> u64 {
    scalar(
        db,
        &format!(
            "select count(*) from jobs where state = 'running' and claimed_by like '%/{pid}/%'"
        ),
    )
    .parse()
    .unwrap()
}

fn done(db: &Path) -> u64 {
    scalar(db, "select count(*) from jobs where state = 'done'")
        .parse()
        .unwrap()
}

#[test]
fn random_kills_of_two_runners_lose_nothing() {
    let kills = env("SWEEP_KILLS", 5);
    let seed = env("SWEEP_KILL_SEED", 1);
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("kills.toml");
    std::fs::write(&f, CAMPAIGN).unwrap();
    let reference = dir.path().join("reference.sqlite");
    ok(sweep(&reference).arg("run").arg(&f).arg("--no-progress"));
    let want = (results(&reference), frames(&reference));
    let jobs: u64 = scalar(&reference, "select count(*) from jobs")
        .parse()
        .unwrap();

    // Rounds of fresh stores, each killed until it is done, until `kills` kills are made.
    // Each kill waits until a job is running (a condition, not a time), then a random while
    // more; a kill that leaves the killed runner's claim on a running job landed mid-job.
    let (mut made, mut rounds, mut both, mut mid_job) = (0, 0, 0, 0);
    while made < kills {
        rounds += 1;
        let db = dir.path().join(format!("round-{rounds}.sqlite"));
        ok(sweep(&db).arg("plan").arg(&f));
        while done(&db) < jobs && made < kills {
            let mut pair = [runner(&db), runner(&db)];
            let started = Instant::now();
            while running(&db) == 0 && pair.iter_mut().any(|c| c.try_wait().unwrap().is_none()) {
                assert!(
                    started.elapsed() < Duration::from_secs(120),
                    "round {rounds}: no job started"
                );
                std::thread::sleep(Duration::from_millis(10));
            }
            std::thread::sleep(Duration::from_millis(rng.random_range(0..300)));
            let which = rng.random_range(0..3);
            let mut killed = vec![];
            for (k, c) in pair.iter_mut().enumerate() {
                if which == 2 || which == k {
                    c.kill().unwrap(); // SIGKILL
                    c.wait().unwrap();
                    killed.push(c.id());
                }
            }
            // Before the survivor (if any) takes the dead claims over.
            mid_job += killed.iter().any(|&pid| claims_of(&db, pid) > 0) as u64;
            both += (which == 2) as u64;
            made += 1;
            for c in pair.iter_mut() {
                c.wait().unwrap();
            }
        }
        // A final run finishes what the kills left.
        let e = stderr(&ok(sweep(&db).args(["run", "--no-progress"])));
        assert_eq!(done(&db), jobs, "round {rounds}: {e}");
        assert_doctor_clean(&db, &format!("round {rounds}"));
        assert_eq!(
            (results(&db), frames(&db)),
            want,
            "round {rounds} (seed {seed}): results differ from the uninterrupted run"
        );
    }
    assert!(
        mid_job > 0,
        "none of the {made} kills landed while the killed runner held a running job"
    );
    eprintln!(
        "{made} kills ({both} of both runners, {mid_job} mid-job) over {rounds} campaigns of {jobs} \
         jobs (seed {seed}): 0 jobs lost, every result identical, doctor clean"
    );
}

/// A shard cut short in a copy (at a page boundary and in the middle of a page) or with a
/// flipped bit in a frame is refused by `sweep merge`, naming the shard, and the main store is
/// unchanged; the whole shard then merges.
#[test]
fn a_cut_or_damaged_shard_is_refused_and_nothing_is_merged() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("kills.toml");
    std::fs::write(&f, CAMPAIGN.replace("seed = [1, 2, 3]", "seed = 1")).unwrap();
    let (main, whole) = (
        dir.path().join("main.sqlite"),
        dir.path().join("whole.sqlite"),
    );
    ok(sweep(&main).arg("plan").arg(&f));
    // The shard: the same campaign, run to the end elsewhere.
    ok(sweep(&whole).arg("run").arg(&f).arg("--no-progress"));
    let bytes = std::fs::read(&whole).unwrap();
    let state = || (results(&main), scalar(&main, "select count(*) from merges"));
    let before = state();
    let cut_page = (bytes.len() / 4096 / 2) * 4096;
    let frame_at = {
        // A byte inside a stored frame: its blob's text is unique enough to find.
        let hex = scalar(
            &whole,
            "select hex(substr(frame, 100, 16)) from snapshots limit 1",
        );
        let needle: Vec<u8> = (0..hex.len())
            .step_by(2)
            .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
            .collect();
        bytes
            .windows(needle.len())
            .position(|w| w == needle)
            .unwrap_or_else(|| panic!("{hex} not in the {} bytes", bytes.len()))
    };
    for (name, damaged) in [
        ("cut at a page", bytes[..cut_page].to_vec()),
        ("cut mid-page", bytes[..cut_page + 1000].to_vec()),
        ("a flipped bit in a frame", {
            let mut b = bytes.clone();
            b[frame_at + 3] ^= 0x20;
            b
        }),
    ] {
        let shard = dir.path().join("shard.sqlite");
        std::fs::write(&shard, &damaged).unwrap();
        let out = sweep(&main).arg("merge").arg(&shard).output().unwrap();
        assert!(!out.status.success(), "{name}: merged");
        let e = stderr(&out);
        assert!(
            e.contains("shard.sqlite")
                && (e.contains("nothing of it was merged")
                    || e.contains("malformed")
                    || e.contains("not a SQLite")),
            "{name}: {e}"
        );
        assert_eq!(state(), before, "{name}: the main store changed");
    }
    let shard = dir.path().join("shard.sqlite");
    std::fs::write(&shard, &bytes).unwrap();
    ok(sweep(&main).arg("merge").arg(&shard));
    assert_eq!(results(&main), results(&whole), "the whole shard merges");
}

/// `sweep query`, `status` and `report` read while two runners write the same store: WAL
/// readers never wait for the writers, and the busy timeout covers the instants of a checkpoint,
/// so no reader fails with "database is locked".
#[test]
fn readers_beside_two_writers_are_never_locked_out() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("kills.toml");
    std::fs::write(&f, CAMPAIGN).unwrap();
    let db = dir.path().join("rw.sqlite");
    ok(sweep(&db).arg("plan").arg(&f));
    let mut writers = [runner(&db), runner(&db)];
    let (mut rounds, out) = (0, dir.path().join("report"));
    while writers.iter_mut().all(|w| w.try_wait().unwrap().is_none()) {
        for args in [
            vec![
                "query",
                "--csv",
                "select state, count(*) from jobs group by state",
            ],
            vec!["query", "select count(*) from samples"],
            vec!["status"],
        ] {
            let o = sweep(&db).args(&args).output().unwrap();
            assert!(
                o.status.success(),
                "{args:?} beside two writers: {}",
                stderr(&o)
            );
        }
        let o = sweep(&db)
            .args(["report", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "report beside two writers: {}",
            stderr(&o)
        );
        rounds += 1;
    }
    for w in writers.iter_mut() {
        assert!(w.wait().unwrap().success());
    }
    // Each round began while both writers ran (the loop's condition), so any round read
    // beside them; how many fit in depends on the machine's speed, not on the code.
    assert!(rounds >= 1, "no round of reads while the writers ran");
    assert_eq!(done(&db), 6);
    eprintln!("{rounds} rounds of query, status and report beside two writers, none locked out");
}

/// Whether this process may mount a file system (root, and `mount` works here).
fn tmpfs(dir: &Path, size: &str) -> bool {
    std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
        .arg(dir)
        .status()
        .is_ok_and(|s| s.success())
}

/// The database's file system fills up mid-run: `sweep run` exits 1 naming it, the file stays
/// sound, and once there is room again the campaign finishes with the results of an
/// uninterrupted run. Needs root for a small tmpfs; without it the test says so loudly, and fails
/// under CI=true.
#[test]
fn a_full_disk_stops_the_run_and_loses_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mnt = dir.path().join("small");
    std::fs::create_dir(&mnt).unwrap();
    if !tmpfs(&mnt, "64m") {
        super::util::tool_missing(
            "NO TMPFS: the full-disk test did not run (it mounts a small tmpfs, which needs root)",
        );
        return;
    }
    struct Unmount<'a>(&'a Path);
    impl Drop for Unmount<'_> {
        fn drop(&mut self) {
            let _ = std::process::Command::new("umount").arg(self.0).status();
        }
    }
    let _guard = Unmount(&mnt);
    let f = dir.path().join("full.toml");
    std::fs::write(&f, CAMPAIGN.replace("seed = [1, 2, 3]", "seed = [1, 2]")).unwrap();
    let reference = dir.path().join("reference.sqlite");
    ok(sweep(&reference).arg("run").arg(&f).arg("--no-progress"));
    let db = mnt.join("full.sqlite");
    ok(sweep(&db).arg("plan").arg(&f));
    // Room for half of what the run stores (the reference's growth past the plan): the disk
    // fills after the writer's first transactions (each holds up to 100 ms of writes) and
    // before the last.
    let size = |p: &Path| std::fs::metadata(p).map_or(0, |m| m.len());
    let run_bytes = size(&reference).saturating_sub(size(&db));
    let room = (run_bytes / 2).max(96 * 1024);
    let free = {
        let path = std::ffi::CString::new(mnt.to_str().unwrap()).unwrap();
        // SAFETY: statvfs writes one struct we own, for a path we own.
        let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
        assert_eq!(unsafe { libc::statvfs(path.as_ptr(), &mut st) }, 0);
        st.f_bavail as u64 * st.f_frsize as u64
    };
    let filler = mnt.join("filler");
    std::fs::write(&filler, vec![0u8; (free - room) as usize]).unwrap();
    let o = sweep(&db).args(["run", "--no-progress"]).output().unwrap();
    assert!(!o.status.success(), "the run fitted in {room} bytes");
    let e = stderr(&o);
    assert!(e.contains("database or disk is full"), "{e}");
    let integrity = csv(&db, "pragma integrity_check");
    assert_eq!(
        integrity, "integrity_check\nok\n",
        "the file is sound after the full disk"
    );
    let kept: u64 = scalar(&db, "select count(*) from samples").parse().unwrap();
    assert!(
        kept > 0,
        "the disk filled before the first sample: not mid-run"
    );
    eprintln!(
        "the disk filled mid-run with {kept} samples stored: {}",
        e.lines().last().unwrap_or("")
    );
    std::fs::remove_file(&filler).unwrap();
    ok(sweep(&db).args(["run", "--no-progress"]));
    assert_doctor_clean(&db, "after the full disk");
    assert_eq!(
        (results(&db), frames(&db)),
        (results(&reference), frames(&reference)),
        "the results of an uninterrupted run"
    );
}

//! `sweep submit` / `sweep merge` against a real one-node Slurm (scripts/slurm-local.sh: munge,
//! slurmctld and slurmd on this machine), compared with a plain local run of the same file.

use super::campaign::{csv, ok, results, scalar, stderr, sweep};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/slurm-local.sh")
}

/// The running cluster; stopped when dropped (also when the test fails).
struct Cluster {
    conf: String,
    /// Started by this test (so stopped by it); false when one was already running.
    owned: bool,
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if self.owned {
            let _ = Command::new("bash").arg(script()).arg("stop").output();
        }
    }
}

/// A message on the real stderr (not captured by the test harness): a skipped test is loud.
pub(crate) fn shout(msg: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "\n!!!!!!!! {msg} !!!!!!!!\n");
}

fn start() -> Option<Cluster> {
    let o = Command::new("bash")
        .arg(script())
        .arg("start")
        .output()
        .unwrap();
    let already = String::from_utf8_lossy(&o.stderr).contains("already running");
    if !o.status.success() && !already {
        let msg = format!(
            "SLURM COULD NOT BE STARTED: the Slurm test did not run. scripts/slurm-local.sh start said:\n{}",
            String::from_utf8_lossy(&o.stderr)
        );
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("{msg}\n(CI=true: this is a failure)");
        }
        shout(&msg);
        return None;
    }
    let env = Command::new("bash")
        .arg(script())
        .arg("env")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&env.stdout);
    let conf = text
        .split("SLURM_CONF=")
        .nth(1)
        .expect("slurm-local.sh env prints SLURM_CONF")
        .split_whitespace()
        .next()
        .unwrap()
        .trim_matches('"')
        .to_string();
    Some(Cluster {
        conf,
        owned: !already,
    })
}

fn slurm(c: &Cluster, prog: &str, args: &[&str]) -> String {
    let o = Command::new(prog)
        .args(args)
        .env("SLURM_CONF", &c.conf)
        .output()
        .unwrap();
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// States of the array's tasks still known to squeue: (task, state).
fn tasks(c: &Cluster, array: &str) -> Vec<(String, String)> {
    slurm(
        c,
        "squeue",
        &["-h", "-r", "-t", "all", "-o", "%K %T", "-j", array],
    )
    .lines()
    .filter_map(|l| {
        l.split_once(' ')
            .map(|(a, b)| (a.to_string(), b.to_string()))
    })
    .collect()
}

fn wait_until(what: &str, limit: Duration, mut f: impl FnMut() -> bool) {
    let t = Instant::now();
    while !f() {
        assert!(t.elapsed() < limit, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(300));
    }
}

fn finished(c: &Cluster, array: &str) -> bool {
    tasks(c, array)
        .iter()
        .all(|(_, s)| matches!(s.as_str(), "COMPLETED" | "CANCELLED" | "FAILED" | "TIMEOUT"))
}

#[test]
fn a_campaign_on_slurm_with_a_killed_and_a_cancelled_task_equals_a_local_run() {
    let Some(cluster) = start() else { return };
    let (local_dir, _) = super::report::quick();
    let local = local_dir.path().join("quick.sqlite");
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("main.sqlite");
    let quick = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/quick.toml");
    ok(sweep(&db).arg("plan").arg(&quick));
    let sub = |extra: &[&str]| {
        let o = ok(sweep(&db)
            .args(["submit", "--time", "00:10:00", "--checkpoint-every", "0.5"])
            .args(extra)
            .env("SLURM_CONF", &cluster.conf));
        let id = String::from_utf8_lossy(&o.stdout).trim().to_string();
        assert!(
            id.parse::<u64>().is_ok(),
            "sbatch job id {id:?}: {}",
            stderr(&o)
        );
        id
    };
    let first = sub(&["--tasks", "4"]);
    assert_eq!(
        scalar(&db, "select group_concat(tasks) from submissions"),
        "4",
        "the submission is recorded"
    );
    // Kill task 2's sweep with SIGKILL inside its allocation (not by scancel, as a node's
    // out-of-memory killer would), once it runs and has checkpointed.
    let shard_of = |t: u32| {
        PathBuf::from(scalar(
            &db,
            &format!("select shard from submission_tasks where task = {t}"),
        ))
    };
    let checkpointed = |shard: &Path| {
        shard.exists()
            && sweep(shard)
                .args(["query", "--csv", "select count(*) from checkpoints"])
                .output()
                .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).lines().nth(1) == Some("1"))
    };
    let shard2 = shard_of(2);
    wait_until(
        "task 2 to run and checkpoint",
        Duration::from_secs(300),
        || {
            tasks(&cluster, &first)
                .iter()
                .any(|(t, s)| t == "2" && s == "RUNNING")
                && checkpointed(&shard2)
        },
    );
    let killed = Command::new("pkill")
        .args(["-KILL", "-f", &format!("{} run", shard2.display())])
        .status()
        .unwrap();
    assert!(killed.success(), "no process of task 2 to kill");
    // Cancel the last task in the middle of its work: running, with a checkpoint in its shard.
    let shard3 = shard_of(3);
    wait_until(
        "task 3 to run and checkpoint",
        Duration::from_secs(300),
        || {
            tasks(&cluster, &first)
                .iter()
                .any(|(t, s)| t == "3" && s == "RUNNING")
                && checkpointed(&shard3)
        },
    );
    slurm(&cluster, "scancel", &[&format!("{first}_3")]);
    wait_until("the first array to end", Duration::from_secs(300), || {
        finished(&cluster, &first)
    });
    let states = tasks(&cluster, &first);
    assert!(
        states.iter().any(|(t, s)| t == "3" && s == "CANCELLED")
            && states.iter().any(|(t, s)| t == "2" && s == "FAILED"),
        "{states:?}"
    );
    // The status shows the array from squeue.
    let st =
        String::from_utf8(ok(sweep(&db).arg("status").env("SLURM_CONF", &cluster.conf)).stdout)
            .unwrap();
    assert!(
        st.contains(&format!("slurm array {first}")) && st.contains("CANCELLED"),
        "{st}"
    );
    // --missing merges what finished and submits only the rest.
    let second = sub(&["--missing"]);
    let done_before: u64 = scalar(&db, "select count(*) from jobs where state = 'done'")
        .parse()
        .unwrap();
    assert!(
        (6..12).contains(&done_before),
        "{done_before} done after the first array"
    );
    let resubmitted: u64 = scalar(
        &db,
        &format!("select jobs from submissions where slurm_job_id = '{second}'"),
    )
    .parse()
    .unwrap();
    assert_eq!(resubmitted, 12 - done_before);
    wait_until("the second array to end", Duration::from_secs(300), || {
        finished(&cluster, &second)
    });
    let e = stderr(&ok(sweep(&db).arg("merge")));
    assert!(e.contains("merged"), "{e}");
    // Merging again adds nothing.
    let again = stderr(&ok(sweep(&db).arg("merge")));
    assert!(again.contains("0 jobs done, 0 samples new here"), "{again}");
    assert_eq!(
        scalar(&db, "select count(*) from jobs where state = 'done'"),
        "12"
    );
    assert_eq!(scalar(&db, "select count(*) from checkpoints"), "0");
    // Identical to the local run: samples, fits, distributions, exponents; nothing lost or twice.
    assert_eq!(results(&db), results(&local));
    assert_eq!(
        scalar(
            &db,
            "select count(*) from jobs where slurm_job_id is null or host is null"
        ),
        "0",
        "every result knows its Slurm job"
    );
    let by_array = csv(
        &db,
        "select slurm_job_id, count(*) from jobs group by slurm_job_id order by 1",
    );
    assert!(
        by_array.contains(&format!("{second},{}", 12 - done_before)),
        "{by_array}"
    );
    // A shard of another campaign is refused.
    let other = dir.path().join("other.sqlite");
    let f = dir.path().join("o.toml");
    std::fs::write(
        &f,
        "name = \"o\"\n[grid]\nfilm = \"thin\"\nphi = 0.02\nn = 250\n[run]\nt_end_t0 = 0.2\n",
    )
    .unwrap();
    ok(sweep(&other).arg("plan").arg(&f));
    let out = sweep(&db).arg("merge").arg(&other).output().unwrap();
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("another campaign"),
        "{}",
        stderr(&out)
    );
}

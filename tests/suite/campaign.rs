//! Campaigns through the real binary: planning, running, bad sweep files and bad databases, a
//! campaign killed with SIGKILL and resumed, SIGTERM. (The engine's orchestration, in-process:
//! `engine.rs`.)

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

pub(crate) fn sweep(db: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sweep"));
    c.arg("--db")
        .arg(db)
        .env_remove("SWEEP_DB")
        .env_remove("RUST_LOG");
    c
}

pub(crate) fn ok(cmd: &mut Command) -> Output {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{:?} failed:\n{}",
        cmd,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

pub(crate) fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The result of a query as CSV text.
pub(crate) fn csv(db: &Path, sql: &str) -> String {
    String::from_utf8(ok(sweep(db).args(["query", "--csv", sql])).stdout).unwrap()
}

pub(crate) fn scalar(db: &Path, sql: &str) -> String {
    csv(db, sql).lines().nth(1).unwrap_or("").to_string()
}

/// A small campaign: `films` x 2 phi x `seeds` seeds of N = `n`, to `t_end` t0.
pub(crate) fn sweep_file(dir: &Path, name: &str, seeds: &str, n: u32, t_end: f64) -> PathBuf {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(
        &path,
        format!(
            "name = \"{name}\"\n[grid]\nfilm = [\"thin\", \"thick\"]\nphi = [\"1.95%\", \"3.9%\"]\nn = {n}\n\
             seed = {seeds}\n[run]\nt_end_t0 = {t_end}\n"
        ),
    )
    .unwrap();
    path
}

/// Everything a job stores that must be bit-identical between runs.
/// The stored frames, bytes included, for comparisons beside [`results`].
pub(crate) fn frames(db: &Path) -> String {
    csv(
        db,
        "select job_id, idx, t, n, hex(frame) from snapshots order by job_id, idx",
    )
}

/// `sweep doctor` on the store finds nothing (`what` says which store, for the message).
pub(crate) fn assert_doctor_clean(db: &Path, what: &str) {
    let d = ok(sweep(db).arg("doctor"));
    assert!(
        stderr(&d).contains("no problems found"),
        "{what}: {}",
        stderr(&d)
    );
}

pub(crate) fn results(db: &Path) -> String {
    [
        "select * from samples order by job_id, idx",
        "select job_id, name, value, stderr, window_lo, window_hi, points, rms, reason from fits order by job_id, name",
        "select * from distributions order by job_id, idx, kind",
        "select * from exponents order by job_id",
        "select job_id, state, events from jobs order by job_id",
    ]
    .iter()
    .map(|q| csv(db, q))
    .collect::<Vec<_>>()
    .join("\n")
}

/// temperature0, restitution and boundary as grid axes: the product is planned, each job stores
/// its own values, and t0_theory follows T0 (t0 ~ 1/sqrt(T0) at fixed phi and N).
#[test]
fn a_grid_over_restitution_temperature_and_boundary_plans_the_product() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("g.sqlite");
    let f = dir.path().join("g.toml");
    std::fs::write(
        &f,
        "name = \"g\"\n[grid]\nfilm = \"thin\"\nphi = \"0.977%\"\nn = 300\ntemperature0 = [45, 11.25]\n\
         restitution = [1.0, 0.9]\nboundary = [\"walls\", \"periodic\"]\nseed = [1, 2]\n[run]\nt_end_t0 = 1.0\n",
    )
    .unwrap();
    let e = stderr(&ok(sweep(&db).arg("plan").arg(&f)));
    assert!(e.contains("16 jobs"), "{e}");
    assert_eq!(
        csv(
            &db,
            "select temperature0, restitution, boundary, count(*) from jobs group by 1, 2, 3 order by 1, 2, 3"
        ),
        "temperature0,restitution,boundary,count(*)\n\
         11.25,0.9,periodic,2\n11.25,0.9,walls,2\n11.25,1.0,periodic,2\n11.25,1.0,walls,2\n\
         45.0,0.9,periodic,2\n45.0,0.9,walls,2\n45.0,1.0,periodic,2\n45.0,1.0,walls,2\n"
    );
    let ratio: f64 = scalar(
        &db,
        "select max(t0_theory) / min(t0_theory) from jobs where restitution = 1.0 and boundary = 'walls'",
    )
    .parse()
    .unwrap();
    assert!(
        (ratio - 2.0).abs() < 1e-12,
        "a quarter of T0 doubles t0: {ratio}"
    );
}

#[test]
fn planning_twice_adds_nothing_and_an_overlap_adds_only_the_new() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("s.sqlite");
    let a = sweep_file(dir.path(), "c", "[1, 2]", 300, 1.0);
    let e = stderr(&ok(sweep(&db).arg("plan").arg(&a)));
    assert!(
        e.contains("8 jobs") && e.contains("8 new, 0 already planned"),
        "{e}"
    );
    let e = stderr(&ok(sweep(&db).arg("plan").arg(&a)));
    assert!(e.contains("0 new, 8 already planned"), "{e}");
    // The same campaign with seeds 2..3: seed 3 is new.
    let b = sweep_file(dir.path(), "c", "[2, 3]", 300, 1.0);
    let e = stderr(&ok(sweep(&db).arg("plan").arg(&b)));
    assert!(e.contains("4 new, 4 already planned"), "{e}");
    assert_eq!(scalar(&db, "select count(*) from jobs"), "12");
    assert_eq!(scalar(&db, "select count(*) from plans"), "3");
    // Another campaign over the same points shares the jobs.
    let c = sweep_file(dir.path(), "other", "[1, 2]", 300, 1.0);
    let e = stderr(&ok(sweep(&db).arg("plan").arg(&c)));
    assert!(
        e.contains("8 new") && e.contains("8 of them already stored"),
        "{e}"
    );
    assert_eq!(scalar(&db, "select count(*) from jobs"), "12");
    // Provenance is kept with the file's text.
    let p = csv(
        &db,
        "select sweep_version, host, file_text from plans where plan_id = 1",
    );
    assert!(
        p.contains(env!("CARGO_PKG_VERSION")) && p.contains("t_end_t0 = 1"),
        "{p}"
    );
    // A dry run writes nothing, and says what planning would add and what it would cost.
    let d = sweep_file(dir.path(), "dry", "[2, 7]", 300, 1.0);
    let out =
        String::from_utf8(ok(sweep(&db).arg("plan").arg("--dry-run").arg(&d)).stdout).unwrap();
    assert!(
        out.contains("8 jobs")
            && out.contains("4 new, 0 to extend, 0 to refit, 4 already planned (left alone)"),
        "{out}"
    );
    assert!(
        out.contains("estimated CPU time: ") && out.contains("the default cost model"),
        "{out}"
    );
    assert_eq!(
        out.lines().filter(|l| l.contains("the default")).count(),
        1 + 4,
        "{out}"
    );
    assert_eq!(
        scalar(&db, "select count(*) from campaigns where name = 'dry'"),
        "0"
    );
    let out =
        String::from_utf8(ok(sweep(&db).arg("plan").arg("--dry-run").arg(&a)).stdout).unwrap();
    assert!(
        out.contains("0 new, 0 to extend, 0 to refit, 8 already planned")
            && out.contains("nothing to simulate"),
        "{out}"
    );
    // Without a database, nothing is created.
    let none = dir.path().join("none.sqlite");
    let out =
        String::from_utf8(ok(sweep(&none).arg("plan").arg("--dry-run").arg(&d)).stdout).unwrap();
    assert!(
        out.contains("8 new, 0 to extend, 0 to refit, 0 already planned"),
        "{out}"
    );
    assert!(!none.exists());
    // The status table covers the grid.
    let s = String::from_utf8(ok(sweep(&db).arg("status")).stdout).unwrap();
    assert!(
        s.contains("campaign c: 12 jobs: 0 done, 0 running, 12 pending"),
        "{s}"
    );
    // Before any job is done the default cost model estimates what is left.
    assert!(
        s.contains(" left; ETA unknown: no job is running") && s.contains("the default cost model"),
        "{s}"
    );
    assert!(s.contains("1.95%") && s.contains("0/3"), "{s}");
}

fn file_state(db: &Path) -> Vec<(String, Option<Vec<u8>>)> {
    ["", "-wal"]
        .iter()
        .map(|s| {
            let p = format!("{}{s}", db.display());
            (p.clone(), std::fs::read(&p).ok())
        })
        .collect()
}

/// Every sweep file shipped in `sweeps/` loads, with jobs, and is listed in `sweeps/README.md`;
/// files that share a campaign (the finite-size pair) share its run config, so that planning
/// one never changes the other's jobs' ends or windows.
#[test]
fn every_shipped_sweep_file_loads_and_is_listed() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 8, "{files:?}");
    let mut runs: std::collections::BTreeMap<String, (PathBuf, String)> = Default::default();
    for f in &files {
        let c = sweep::load_sweep_file(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert!(!c.jobs.is_empty(), "{}: no jobs", f.display());
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        assert!(
            readme.contains(&format!("`{name}`")),
            "sweeps/README.md does not list {name}"
        );
        let run = c.run.canonical();
        if let Some((other, theirs)) = runs.get(&c.name) {
            assert_eq!(
                &run,
                theirs,
                "{} and {} share campaign {} with different runs",
                f.display(),
                other.display(),
                c.name
            );
        }
        runs.insert(c.name.clone(), (f.clone(), run));
    }
}

#[test]
fn bad_sweep_files_say_where_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("s.sqlite");
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bad-sweeps");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&fixtures)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 12, "{files:?}");
    let check = |db: &Path, existed: bool| {
        for f in &files {
            let text = std::fs::read_to_string(f).unwrap();
            let expect: Vec<&str> = text
                .lines()
                .next()
                .and_then(|l| l.strip_prefix("# expect: "))
                .expect("each fixture starts with '# expect: '")
                .split(" | ")
                .collect();
            let before = file_state(db);
            for cmd in ["plan", "run"] {
                let out = sweep(db).arg(cmd).arg(f).output().unwrap();
                assert_eq!(out.status.code(), Some(1), "{} {cmd}", f.display());
                let e = stderr(&out);
                assert!(e.contains(&f.display().to_string()), "{e}");
                for s in &expect {
                    assert!(e.contains(s), "{}: expected {s:?} in: {e}", f.display());
                }
            }
            assert_eq!(
                file_state(db),
                before,
                "{} changed the database",
                f.display()
            );
            assert_eq!(db.exists(), existed);
        }
    };
    check(&db, false);
    let good = sweep_file(dir.path(), "g", "[1]", 300, 1.0);
    ok(sweep(&db).arg("plan").arg(&good));
    check(&db, true);
}

#[test]
fn bad_databases_are_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let good = sweep_file(dir.path(), "g", "[1]", 300, 1.0);
    // Missing.
    let missing = dir.path().join("missing.sqlite");
    let e = stderr(&sweep(&missing).arg("status").output().unwrap());
    assert!(
        e.contains("no database at") && e.contains("missing.sqlite"),
        "{e}"
    );
    assert!(!missing.exists());
    // Not SQLite at all.
    let junk = dir.path().join("junk.sqlite");
    std::fs::write(&junk, vec![0x5a; 8192]).unwrap();
    for args in [vec!["status"], vec!["query", "select 1"]] {
        let out = sweep(&junk).args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(1));
        let e = stderr(&out);
        assert!(e.contains("is not a SQLite database"), "{e}");
    }
    let out = sweep(&junk).arg("plan").arg(&good).output().unwrap();
    assert!(stderr(&out).contains("is not a SQLite database"));
    assert_eq!(
        std::fs::read(&junk).unwrap(),
        vec![0x5a; 8192],
        "left as it was"
    );
    // SQLite, but someone else's.
    let foreign = dir.path().join("foreign.sqlite");
    let rt = tokio::runtime::Runtime::new().unwrap();
    rt.block_on(async {
        use sqlx::ConnectOptions;
        let mut c = sqlx::sqlite::SqliteConnectOptions::new()
            .filename(&foreign)
            .create_if_missing(true)
            .connect()
            .await
            .unwrap();
        sqlx::query("create table people (name text)")
            .execute(&mut c)
            .await
            .unwrap();
    });
    let e = stderr(&sweep(&foreign).arg("plan").arg(&good).output().unwrap());
    assert!(
        e.contains("not a sweep database") && e.contains("people"),
        "{e}"
    );
    // A sweep database from a newer schema.
    let newer = dir.path().join("newer.sqlite");
    ok(sweep(&newer).arg("plan").arg(&good));
    rt.block_on(async {
        use sqlx::ConnectOptions;
        let mut c = sqlx::sqlite::SqliteConnectOptions::new()
            .filename(&newer)
            .connect()
            .await
            .unwrap();
        sqlx::query(
            "insert into _sqlx_migrations (version, description, success, checksum, execution_time) \
             values (999, 'future', 1, x'00', 0)",
        )
        .execute(&mut c)
        .await
        .unwrap();
    });
    for args in [vec!["status"], vec!["run"]] {
        let e = stderr(&sweep(&newer).args(&args).output().unwrap());
        assert!(e.contains("newer sweep") && e.contains("999"), "{e}");
    }
    // Query is read-only: a write is refused by SQLite itself, and the rows survive. (On the
    // newer file above any query is refused for its schema, so this needs a current one.)
    let plain = dir.path().join("plain.sqlite");
    ok(sweep(&plain).arg("plan").arg(&good));
    let jobs = |db: &Path| {
        let o = sweep(db)
            .args(["query", "--csv", "select count(*) from jobs"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        String::from_utf8(o.stdout).unwrap()
    };
    let before = jobs(&plain);
    assert_eq!(before, "count(*)\n4\n");
    for sql in [
        "delete from jobs",
        "drop table jobs",
        "update jobs set seed = 9",
    ] {
        let out = sweep(&plain).args(["query", sql]).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{sql}");
        let e = stderr(&out);
        assert!(
            e.contains("attempt to write a readonly database"),
            "{sql}: {e}"
        );
        assert_eq!(jobs(&plain), before, "{sql} changed the rows");
    }
}

#[test]
fn a_campaign_runs_stores_everything_and_is_not_run_again() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("s.sqlite");
    let f = sweep_file(dir.path(), "r", "[1]", 250, 1.6);
    let e = stderr(&ok(sweep(&db).arg("run").arg(&f).args(["--workers", "2"])));
    assert!(e.contains("4 jobs done, 0 failed"), "{e}");
    let samples: usize = scalar(&db, "select count(*) from samples").parse().unwrap();
    assert!(samples > 4 * 50, "{samples}");
    // Every sample has its distributions; every job its fits, exponents and no checkpoint.
    assert_eq!(
        scalar(
            &db,
            "select count(*) from distributions where idx >= 0
             and kind in ('mass', 'gyration', 'coordination')"
        ),
        (3 * samples).to_string()
    );
    // The final state's box counts and partial clusters, at each job's last sample.
    assert_eq!(
        scalar(
            &db,
            "select count(*) from distributions d where kind in ('box_counts', 'partial_clusters')
             and idx = (select max(idx) from samples s where s.job_id = d.job_id)"
        ),
        "8"
    );
    assert_eq!(scalar(&db, "select count(*) from fits"), "44");
    // Every sample is judged by both spanning rules, and a wrapping cluster is box-long.
    assert_eq!(
        scalar(
            &db,
            "select count(*) from samples where box_long is null or (spanning and not box_long)"
        ),
        "0"
    );
    assert_eq!(
        scalar(
            &db,
            "select count(*) from exponents where t_c_long > t_c or (t_c is not null and t_c_long is null)"
        ),
        "0"
    );
    assert_eq!(scalar(&db, "select count(*) from checkpoints"), "0");
    assert_eq!(
        scalar(&db, "select count(*) from exponents where t0 > 0"),
        "4"
    );
    let ratio: f64 = scalar(&db, "select avg(t0 / t0_theory) from exponents")
        .parse()
        .unwrap();
    assert!((ratio - 1.0).abs() < 0.1, "{ratio}");
    // One seed per point: the mean is that seed's value and its standard error is NULL.
    let m = csv(
        &db,
        "select m.seeds, m.t0_ratio = e.t0 / e.t0_theory, m.t0_ratio_se is null, m.xi = e.xi, m.xi_se is null
         from exponents_mean m join exponents e using (campaign, film, phi, n, d_c, temperature0)
         order by e.job_id",
    );
    assert_eq!(
        m,
        format!(
            "seeds,m.t0_ratio = e.t0 / e.t0_theory,m.t0_ratio_se is null,m.xi = e.xi,m.xi_se is null\n{}",
            "1,1,1,1,1\n".repeat(4)
        )
    );
    // Running again finds nothing to do.
    let e = stderr(&ok(sweep(&db).arg("run").arg(&f)));
    assert!(
        e.contains("0 new, 4 already planned") && e.contains("0 jobs done"),
        "{e}"
    );
    assert_eq!(scalar(&db, "select sum(attempts) from jobs"), "4");
    // JSON output of a query.
    let j: serde_json::Value = serde_json::from_slice(
        &ok(sweep(&db).args([
            "query",
            "--json",
            "select job_id, n from jobs order by job_id",
        ]))
        .stdout,
    )
    .unwrap();
    assert_eq!(j.as_array().unwrap().len(), 4);
    assert_eq!(j[0]["n"], 250);
}

/// Waits until `sql` returns a first cell that parses to at least `min`.
fn wait_for(db: &Path, sql: &str, min: i64, limit: Duration) -> bool {
    let t = Instant::now();
    while t.elapsed() < limit {
        if let Ok(o) = sweep(db).args(["query", "--csv", sql]).output() {
            let text = String::from_utf8_lossy(&o.stdout);
            if text
                .lines()
                .nth(1)
                .and_then(|l| l.parse::<i64>().ok())
                .is_some_and(|v| v >= min)
            {
                return true;
            }
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    false
}

#[test]
fn a_killed_campaign_resumes_to_identical_results() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.sqlite"), dir.path().join("b.sqlite"));
    let f = dir.path().join("k.toml");
    std::fs::write(
        &f,
        "name = \"k\"\n[grid]\nfilm = \"thick\"\nphi = \"1.95%\"\nn = 400\nseed = [1, 2]\n[run]\nt_end_t0 = 4\n",
    )
    .unwrap();
    // The reference, uninterrupted, alongside the one that is killed.
    let reference = sweep(&a)
        .arg("run")
        .arg(&f)
        .args(["--workers", "1", "--no-progress"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut victim = sweep(&b)
        .arg("run")
        .arg(&f)
        .args([
            "--workers",
            "1",
            "--checkpoint-every",
            "0.2",
            "--no-progress",
        ])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Kill it in the middle of its first job, after a checkpoint and some samples beyond it.
    assert!(
        wait_for(
            &b,
            "select count(*) from checkpoints where next_sample >= 20",
            1,
            Duration::from_secs(120)
        ),
        "no checkpoint appeared"
    );
    // Then samples past it (a condition, not a time: the rest of the job to 4 t0 takes longer
    // than the query that sees them).
    assert!(
        wait_for(
            &b,
            "select count(*) from samples s join checkpoints c using (job_id) where s.idx >= c.next_sample",
            1,
            Duration::from_secs(120)
        ),
        "no sample after the checkpoint"
    );
    victim.kill().unwrap(); // SIGKILL
    victim.wait().unwrap();
    assert_eq!(
        scalar(&b, "select count(*) from jobs where state = 'running'"),
        "1"
    );
    assert_eq!(
        scalar(&b, "select count(*) from jobs where state = 'done'"),
        "0"
    );
    // The next run sees the dead claimer and continues from the checkpoint.
    let e = stderr(&ok(sweep(&b).args(["run", "--no-progress"])));
    assert!(e.contains("abandoned") && e.contains("(1 resumed)"), "{e}");
    assert!(e.contains("2 jobs done"), "{e}");
    // The take-over is logged, without colour codes: stderr is a pipe, not a terminal.
    assert!(
        e.contains("WARN") && e.contains("took over an abandoned job"),
        "{e}"
    );
    assert!(
        !e.contains('\u{1b}'),
        "colour codes in a log that is not a terminal: {e:?}"
    );
    // A bad query says SQLite's message once.
    let bad = stderr(&sweep(&b).args(["query", "selec 1"]).output().unwrap());
    assert_eq!(bad.matches("syntax error").count(), 1, "{bad}");
    assert!(bad.contains("near \"selec\""), "{bad}");
    let r = reference.wait_with_output().unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(
        results(&a),
        results(&b),
        "resumed results differ from the reference"
    );
    assert_eq!(
        scalar(
            &b,
            "select group_concat(attempts, ' ') from (select attempts from jobs order by attempts)"
        ),
        "1 2"
    );
}

#[test]
fn sigterm_checkpoints_and_releases_the_running_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("s.sqlite");
    let f = dir.path().join("t.toml");
    std::fs::write(
        &f,
        "name = \"t\"\n[grid]\nfilm = \"thin\"\nphi = \"1.95%\"\nn = 400\n[run]\nt_end_t0 = 8\n",
    )
    .unwrap();
    let child = sweep(&db)
        .arg("run")
        .arg(&f)
        .args(["--workers", "1", "--no-progress"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    assert!(wait_for(
        &db,
        "select count(*) from samples",
        30,
        Duration::from_secs(120)
    ));
    // SAFETY: sending SIGTERM to our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let out = child.wait_with_output().unwrap();
    let e = stderr(&out);
    assert!(out.status.success(), "{e}");
    assert!(
        e.contains("checkpointed and released") && e.contains("run `sweep run` again"),
        "{e}"
    );
    assert_eq!(
        csv(&db, "select state, claimed_by is null from jobs"),
        "state,claimed_by is null\npending,1\n"
    );
    assert_eq!(scalar(&db, "select count(*) from checkpoints"), "1");
    let before = summary_events(&e);
    let e = stderr(&ok(sweep(&db).args(["run", "--no-progress"])));
    assert!(
        e.contains("1 jobs done") && e.contains("(1 resumed)"),
        "{e}"
    );
    // Each summary counts the events its own process ran: the interrupted run's up to its
    // checkpoint, the resumed run's from there, together the job's.
    let after = summary_events(&e);
    let total: u64 = scalar(&db, "select max(events) from samples")
        .parse()
        .unwrap();
    assert!(before > 0 && after > 0, "{before} then {after}");
    assert_eq!(before + after, total);
}

/// The event count in a `sweep run` summary line ("... in 1.2 s; 12345 events, ...").
fn summary_events(e: &str) -> u64 {
    let at = e
        .find(" events, ")
        .unwrap_or_else(|| panic!("no summary in {e}"));
    let digits = e[..at].rsplit(' ').next().unwrap();
    digits
        .parse()
        .unwrap_or_else(|_| panic!("{digits:?} in {e}"))
}

/// A campaign of `[run] threads = 2` runs each job on two threads, one job at a time on two
/// cores, and stores the rows of one thread to the last bit: the same job ids, samples, fits
/// and distributions. The job records its threads and the CPU it held. Planned into the store
/// of the one-thread campaign it adds no job; more threads than cores asked for are refused.
#[test]
fn a_campaign_on_two_threads_per_job_stores_the_rows_of_one() {
    let dir = tempfile::tempdir().unwrap();
    let (one, two) = (dir.path().join("1.sqlite"), dir.path().join("2.sqlite"));
    let text = "name = \"t\"\n[grid]\nfilm = [\"thin\", \"thick\"]\nphi = \"1.95%\"\nn = 500\n\
                seed = 3\n[run]\nt_end_t0 = 2\n";
    let f1 = dir.path().join("t1.toml");
    let f2 = dir.path().join("t2.toml");
    std::fs::write(&f1, text).unwrap();
    std::fs::write(
        &f2,
        text.replace("t_end_t0 = 2\n", "t_end_t0 = 2\nthreads = 2\n"),
    )
    .unwrap();
    ok(sweep(&one)
        .arg("run")
        .arg(&f1)
        .args(["--workers", "2", "--no-progress"]));
    let e = stderr(&ok(sweep(&two).arg("run").arg(&f2).args([
        "--workers",
        "2",
        "--no-progress",
    ])));
    assert!(e.contains("2 threads per job, 1 jobs at a time"), "{e}");
    assert_eq!(
        results(&one),
        results(&two),
        "two threads changed the results"
    );
    assert_eq!(
        scalar(
            &two,
            "select group_concat(threads, ' ') from (select threads from jobs order by job_id)"
        ),
        "2 2"
    );
    assert_eq!(scalar(&two, "select threads from campaigns"), "2");
    // The CPU held: two threads for the wall time of each job.
    assert_eq!(
        scalar(
            &two,
            "select count(*) from jobs where abs(cpu_seconds - 2 * wall_seconds) > 1e-9"
        ),
        "0"
    );
    // The one-thread store has none of its jobs marked.
    assert_eq!(
        scalar(&one, "select count(*) from jobs where threads > 1"),
        "0"
    );
    // Planning the two-thread file into the one-thread store: the same jobs, nothing to run.
    let p = stderr(&ok(sweep(&one).arg("plan").arg(&f2)));
    assert!(p.contains("0 new"), "{p}");
    assert_eq!(scalar(&one, "select threads from campaigns"), "2");
    // More threads per job than cores asked for: refused before anything runs.
    let bad = sweep(&one)
        .args([
            "run",
            "--workers",
            "2",
            "--threads-per-job",
            "3",
            "--no-progress",
        ])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(
        stderr(&bad).contains("threads per job 3 exceed the 2 cores"),
        "{}",
        stderr(&bad)
    );
    // A campaign asking for more than the cores: lowered, with a word.
    let e = stderr(&ok(sweep(&two).arg("run").arg(&f2).args([
        "--workers",
        "1",
        "--no-progress",
    ])));
    assert!(
        e.contains("asks for 2 threads per job, more than the 1 cores"),
        "{e}"
    );
    // On Slurm: two CPUs per task by default, the task's run told the threads, tasks packed
    // by wall time at the speedup of two threads; fewer CPUs than threads are refused.
    let planned = dir.path().join("3.sqlite");
    ok(sweep(&planned).arg("plan").arg(&f2));
    let bad = sweep(&planned)
        .args(["submit", "--dry-run", "--cpus-per-task", "1"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(
        stderr(&bad).contains("--cpus-per-task 1 is fewer than the 2 threads per job"),
        "{}",
        stderr(&bad)
    );
    let s = ok(sweep(&planned).args(["submit", "--dry-run"]));
    let script = String::from_utf8(s.stdout.clone()).unwrap();
    assert!(script.contains("#SBATCH --cpus-per-task=2\n"), "{script}");
    assert!(script.contains(" --threads-per-job 2 "), "{script}");
    assert!(
        stderr(&s).contains("2 threads per job at 0.78 times the speed of one"),
        "{}",
        stderr(&s)
    );
}

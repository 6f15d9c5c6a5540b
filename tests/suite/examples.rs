//! The two programs of `examples/`, built by `cargo test` beside this suite, run as a user runs
//! them: each drives a campaign through `sweep::Project` alone, and what it prints is checked
//! against the store it wrote.

use std::path::PathBuf;
use std::process::Command;
use sweep::Project;
use sweep::project::Cell;

/// An example's binary: `cargo test` builds `target/<profile>/examples/NAME` next to the
/// `deps/` folder this suite runs from.
fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let profile = exe.parent().and_then(|d| d.parent()).unwrap();
    let path = profile.join("examples").join(name);
    assert!(
        path.exists(),
        "{} is missing: `cargo test` builds the examples (run the suite through cargo)",
        path.display()
    );
    path
}

fn run(name: &str, args: &[&std::path::Path]) -> String {
    let out = Command::new(example(name)).args(args).output().unwrap();
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "examples/{name}.rs failed: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The grid built in code: six jobs run, and each film's printed mean of t0 / t0_theory is the
/// one `sweep query` gives over the stored fits.
#[test]
fn the_grid_built_in_code_reads_its_exponents_back() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("grid.sqlite");
    let out = run("grid", &[&db]);
    assert!(out.contains("6 jobs done, 0 failed"), "{out}");
    let project = Project::open_read_only(&db).unwrap();
    for film in ["thin", "thick"] {
        let q = project
            .query(&format!(
                "select avg(t0 / t0_theory), count(t0) from exponents \
                 where campaign = 'grid' and film = '{film}'"
            ))
            .unwrap();
        let [Cell::Real(mean), Cell::Integer(3)] = q.rows[0][..] else {
            panic!("{film}: {:?}", q.rows);
        };
        let line = format!("{film}: t0 / t0_theory = {mean:.4} over 3 seeds");
        assert!(out.contains(&line), "{line:?} not in\n{out}");
    }
    let rows = project.exponents("grid").unwrap();
    assert_eq!(rows.len(), 6);
    assert!(rows.iter().all(|e| e.n == 200 && e.t_end_t0 == 1.0));
}

/// The README's main job from Rust: twelve jobs done, the report written, an exponent row per
/// job printed.
#[test]
fn the_quick_campaign_runs_end_to_end_through_the_project() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("quick.sqlite");
    let report = dir.path().join("report");
    let out = run("quick", &[&db, &report]);
    assert!(out.contains("campaign quick: 12 jobs, 12 new"), "{out}");
    assert!(out.contains("12 jobs done, 0 failed"), "{out}");
    assert!(report.join("index.html").exists());
    assert_eq!(out.matches("t0 / t0_theory Some(").count(), 12, "{out}");
}

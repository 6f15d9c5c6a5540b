//! `sweep sim` and `sweep check` through the real binary.

use std::process::Command;

fn sweep() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sweep"))
}

/// Runs a command that must succeed; its stdout parsed as JSON, and its stderr.
fn run_json(cmd: &mut Command) -> (serde_json::Value, String) {
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{err}");
    (serde_json::from_slice(&out.stdout).unwrap(), err)
}

#[test]
fn sim_json_and_series() {
    let dir = std::env::temp_dir().join(format!("sweep-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let series = dir.join("series.csv");
    let (v, _) = run_json(
        sweep()
            .args([
                "sim",
                "--film",
                "thick",
                "--phi",
                "1.95%",
                "--n",
                "600",
                "--t-end-t0",
                "1.5",
                "--json",
                "--series",
            ])
            .arg(&series),
    );
    for key in [
        "events",
        "events_by_kind",
        "wall_seconds",
        "events_per_second",
        "ruptures",
        "e_kin_initial",
        "e_kin_final",
        "t_end",
        "t0_theory",
        "temperature_final",
        "bytes_per_particle",
    ] {
        assert!(v.get(key).is_some(), "missing {key} in {v}");
    }
    let t0 = v["t0_theory"].as_f64().unwrap();
    assert!((v["t_end"].as_f64().unwrap() / t0 - 1.5).abs() < 1e-12);
    let lost = v["e_kin_initial"].as_f64().unwrap() - v["e_kin_final"].as_f64().unwrap();
    assert!((lost - v["ruptures"].as_f64().unwrap()).abs() < 1e-6);
    assert!(v["events_by_kind"]["captures"].as_u64().unwrap() > 0);
    let csv = std::fs::read_to_string(&series).unwrap();
    let mut lines = csv.lines();
    assert!(lines.next().unwrap().starts_with("t,temperature"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() > 50, "{} samples", rows.len());
    // Log-spaced from 0.01 t0, dense around t0, ending at the end time; T falls.
    assert!((rows[0][0] / t0 - 0.01).abs() < 1e-9);
    let near_t0 = rows
        .iter()
        .filter(|r| (0.5..=1.5).contains(&(r[0] / t0)))
        .count();
    assert!(near_t0 >= 25, "{near_t0} samples near t0");
    assert!(rows.last().unwrap()[1] < rows[0][1]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sim_max_events_and_bad_parameters() {
    let out = sweep()
        .args(["sim", "--n", "300", "--max-events", "5000", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["events"].as_u64(), Some(5000));

    let out = sweep()
        .args(["sim", "--d-c", "0.9", "--max-events", "10"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("d_c = 0.9"), "{err}");

    let out = sweep()
        .args(["sim", "--phi", "0.28", "--n", "4000", "--max-events", "10"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("too high to place"));

    // Threads: the same events on two as on one; none, or more than the engine takes, refused.
    let two = sweep()
        .args([
            "sim",
            "--n",
            "300",
            "--max-events",
            "5000",
            "--json",
            "--threads",
            "2",
        ])
        .output()
        .unwrap();
    assert!(two.status.success());
    let w: serde_json::Value = serde_json::from_slice(&two.stdout).unwrap();
    assert_eq!(w["e_kin_final"], v["e_kin_final"]);
    assert!(
        w["parallel"]["piped"].as_u64().unwrap() > 0,
        "{}",
        w["parallel"]
    );
    for k in ["0", "257"] {
        let out = sweep()
            .args(["sim", "--max-events", "10", "--threads", k])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&format!("invalid --threads {k}")), "{err}");
    }

    // No end given: a usage error from clap.
    let out = sweep().args(["sim"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// Each fit is a finite number or says why it is missing.
fn assert_every_exponent_or_a_reason(v: &serde_json::Value) {
    let e = &v["exponents"];
    for key in ["t0", "gamma", "d_f", "d_f_box", "xi"] {
        let f = &e[key];
        let value = f["value"].as_f64().filter(|x| x.is_finite());
        let reason = f["reason"].as_str().filter(|r| !r.is_empty());
        assert!(
            value.is_some() != reason.is_some(),
            "{key}: exactly one of a finite value and a reason: {f}"
        );
    }
}

/// A short run passes the t0 check it is asked for (exit 0), and fails the checks of the
/// clustered regime it never reaches (exit 1, naming them).
#[test]
fn check_exits_non_zero_exactly_when_a_counted_check_fails() {
    let args = ["check", "--film", "thin", "--n", "400", "--t-end-t0", "1.5"];
    let (v, err) = run_json(sweep().args(args).args(["--checks", "t0"]));
    assert_every_exponent_or_a_reason(&v);
    // This run reaches the growth regime: these five are numbers, in the paper's ball park.
    for (key, lo, hi) in [
        ("t0", 500.0, 700.0),
        ("gamma", 0.01, 10.0),
        ("d_f", 1.5, 3.0),
        ("d_f_box", 1.2, 3.0),
        ("xi", 0.5, 4.0),
    ] {
        let x = v["exponents"][key]["value"].as_f64().unwrap_or(f64::NAN);
        assert!(x > lo && x < hi, "{key} = {x}: {}", v["exponents"][key]);
    }
    // Early cooling is in the window of this short run.
    let ratio = v["exponents"]["t0"]["value"].as_f64().unwrap()
        / v["exponents"]["t0_theory"].as_f64().unwrap();
    assert!((ratio - 1.0).abs() < 0.05, "{ratio}");
    assert!(err.contains("PASS t0 / t0_theory within 5 %"), "{err}");
    assert!(
        err.contains("fail (not counted) percolating cluster found"),
        "{err}"
    );
    let verdicts = |err: &str| {
        err.lines()
            .filter(|l| l.starts_with("PASS") || l.starts_with("FAIL") || l.starts_with("fail"))
            .count()
    };
    assert_eq!(verdicts(&err), 5, "{err}");

    let out = sweep().args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("FAIL percolating cluster found: t_c = None"),
        "{err}"
    );
    assert!(
        err.contains("checks failed") && err.contains("percolating cluster found"),
        "{err}"
    );
    assert_eq!(verdicts(&err), 5, "{err}");
    assert!(err.contains("PASS t0 / t0_theory"), "{err}");
}

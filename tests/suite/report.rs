//! `sweep run sweeps/quick.toml --report DIR` end to end, and the page in a real browser.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The quick campaign, run once for every test here: (temp dir, report dir).
pub(crate) fn quick() -> &'static (tempfile::TempDir, PathBuf) {
    static RUN: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let db = dir.path().join("quick.sqlite");
        let out = dir.path().join("report");
        let quick = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/quick.toml");
        let o = Command::new(env!("CARGO_BIN_EXE_sweep"))
            .arg("--db")
            .arg(&db)
            .arg("run")
            .arg(&quick)
            .arg("--no-progress")
            .arg("--report")
            .arg(&out)
            .env_remove("SWEEP_DB")
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{e}");
        assert!(e.contains("12 jobs done, 0 failed"), "{e}");
        assert!(e.contains("report of campaign quick (12 jobs done)"), "{e}");
        assert!(e.contains("open ") && e.contains("index.html"), "{e}");
        (dir, out)
    })
}

const FIGURES: [&str; 16] = [
    "cooling",
    "cooling_films",
    "late_cooling",
    "energy_partition",
    "degrees_of_freedom",
    "mass_map",
    "gyration",
    "d_f_time",
    "mass_collapse",
    "n_clusters",
    "partial_clusters",
    "box_counting",
    "box_collapse",
    "coordination",
    "coordination_histogram",
    "asymptotic_coordination",
];

/// The sweep's own figures for the quick campaign, which varies phi and the film.
fn trends() -> Vec<String> {
    let exps = [
        "t0",
        "gamma",
        "d_f",
        "d_f_box",
        "xi",
        "t_star",
        "t_c",
        "t_c_long",
        "coordination",
    ];
    ["phi", "film"]
        .iter()
        .flat_map(|a| exps.iter().map(move |e| format!("trend_{e}_{a}")))
        .collect()
}

/// Every figure of the report, the paper's and the sweep's own.
fn all_figures() -> Vec<String> {
    FIGURES
        .iter()
        .map(|f| f.to_string())
        .chain(trends())
        .collect()
}

/// Every value of `attr="..."` in the page.
fn attrs<'a>(html: &'a str, attr: &str) -> Vec<&'a str> {
    let key = format!("{attr}=\"");
    html.match_indices(&key)
        .map(|(i, _)| {
            let rest = &html[i + key.len()..];
            &rest[..rest.find('"').unwrap()]
        })
        .collect()
}

#[test]
fn the_quick_report_has_every_figure_csv_and_a_page_naming_only_what_exists() {
    let (_, out) = quick();
    for f in all_figures() {
        let f = f.as_str();
        for ext in ["svg", "png", "pdf", "csv"] {
            let p = out.join(format!("{f}.{ext}"));
            let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
            // No quick job gets cold enough for the asymptotic coordination (T < 0.06): its
            // CSVs are a header alone, and the page says so.
            let empty = f == "asymptotic_coordination" || f.starts_with("trend_coordination");
            let least = if empty && ext == "csv" { 20 } else { 100 };
            assert!(len > least, "{} missing or empty", p.display());
        }
        let png = std::fs::read(out.join(format!("{f}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{f}.png");
        let svg = std::fs::read_to_string(out.join(format!("{f}.svg"))).unwrap();
        assert!(svg.starts_with("<svg"), "{f}.svg");
        // Each figure carries its command, build and the date of its newest result.
        assert!(
            svg.contains("sweep report --campaign quick") && svg.contains("results to 20"),
            "{f}.svg has no footer"
        );
        let pdf = std::fs::read(out.join(format!("{f}.pdf"))).unwrap();
        assert!(pdf.starts_with(b"%PDF-"), "{f}.pdf");
    }
    // The CSVs hold the plotted data: the cooling curves of all four points and the closed form.
    let csv = std::fs::read_to_string(out.join("cooling.csv")).unwrap();
    assert!(csv.starts_with("series,t / t0,T / T0,y_low,y_high\n"));
    for s in ["thin, phi 1.95 %", "thick, phi 3.9 %", "T0 (1 - t/t0)^2"] {
        assert!(csv.contains(s), "{s} not in cooling.csv");
    }
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let imgs = html.matches("<img ").count();
    // The figures, and three pictures of the gas for each of the four points.
    assert_eq!(imgs, all_figures().len() + 12);
    assert_eq!(html.matches("<img class=\"gas\"").count(), 12);
    assert_eq!(
        html.matches("src=\"data:image/png;base64,").count(),
        imgs,
        "images inlined"
    );
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "nothing fetched"
    );
    let named: Vec<&str> = attrs(&html, "data-file")
        .into_iter()
        .chain(attrs(&html, "href"))
        .collect();
    assert!(named.len() >= 5 * all_figures().len(), "{}", named.len());
    for f in named {
        assert!(
            out.join(f).is_file(),
            "the page names {f}, which is not there"
        );
    }
    for f in [
        "asymptotic_coordination",
        "trend_coordination_phi",
        "trend_coordination_film",
    ] {
        let at = html.find(&format!("id=\"{f}\"")).unwrap();
        assert!(html[at..].contains("(no data yet)"), "{f}");
    }
    assert_eq!(
        html.matches("(no data yet)").count(),
        3,
        "only the asymptotic coordination's figures are empty"
    );
    // Each figure names the paper's figure it reproduces, or says it is not in the paper.
    assert!(html.contains("The paper's Fig. 3 (its inset)."));
    assert_eq!(
        html.matches("Not in the paper: the sweep").count(),
        trends().len()
    );
    // The tables: every point, the exponents with their theory row, the provenance.
    assert!(html.contains("All 12 jobs are done"));
    for s in [
        "t0 / t0_theory",
        "xi",
        "D_f (box counting)",
        "theory",
        env!("CARGO_PKG_VERSION"),
        "quick.toml",
    ] {
        assert!(html.contains(s), "{s} missing from the page");
    }
}

fn chromium() -> Option<PathBuf> {
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .find_map(|c| {
            let o = Command::new("which").arg(c).output().ok()?;
            o.status
                .success()
                .then(|| PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()))
        })
}

#[test]
fn the_report_page_loads_every_image_in_headless_chromium() {
    let Some(browser) = chromium() else {
        super::util::tool_missing(
            "CHROMIUM IS MISSING: the browser test of the report did not run. \
             Install it with scripts/install-chromium.sh",
        );
        return;
    };
    let (_, out) = quick();
    let url = format!("file://{}", out.join("index.html").display());
    let run = |args: &[&str]| {
        let o = Command::new(&browser)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--hide-scrollbars",
            ])
            .args(args)
            .arg(&url)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        o
    };
    // The page's own script counts loaded and broken images once the load event fired.
    let dom =
        String::from_utf8(run(&["--virtual-time-budget=10000", "--dump-dom"]).stdout).unwrap();
    let body = &dom[dom.find("<body").expect("a body")..];
    let body = &body[..body.find('>').unwrap()];
    assert!(
        body.contains(&format!(
            "data-images-loaded=\"{}\"",
            all_figures().len() + 12
        )),
        "not every image loaded: {body}"
    );
    assert!(body.contains("data-images-broken=\"0\""), "{body}");
    // A desktop and a phone: the page never gets wider than the window (tables scroll inside
    // it, images scale down).
    for (name, width) in [("desktop", 1100), ("narrow", 420)] {
        let size = format!("--window-size={width},3000");
        let dom = String::from_utf8(
            run(&[size.as_str(), "--virtual-time-budget=10000", "--dump-dom"]).stdout,
        )
        .unwrap();
        let body = &dom[dom.find("<body").expect("a body")..];
        let body = &body[..body.find('>').unwrap()];
        let attr = |k: &str| -> u32 {
            let at = body
                .find(&format!("{k}=\""))
                .unwrap_or_else(|| panic!("no {k}: {body}"));
            let rest = &body[at + k.len() + 2..];
            rest[..rest.find('"').unwrap()].parse().unwrap()
        };
        let (page, view) = (attr("data-page-width"), attr("data-view-width"));
        assert!(
            page <= view,
            "{name}: the page is {page} px wide in a {view} px window"
        );
        let shot = out.join(format!("screenshot-{name}.png"));
        run(&[size.as_str(), &format!("--screenshot={}", shot.display())]);
        let png = std::fs::read(&shot).unwrap();
        assert!(
            png.len() > 20_000 && &png[..4] == b"\x89PNG",
            "screenshot of {} bytes",
            png.len()
        );
        // Kept for a look: target/report-screenshot-desktop.png and -narrow.png.
        let keep = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("target/report-screenshot-{name}.png"));
        let _ = std::fs::copy(&shot, keep);
    }
}

/// Every figure of the quick report: its data span at least a third of each axis (in log10 on
/// log axes), so that no band, error bar or reference squeezes them into a corner; every
/// labelled tick of a log axis is 1, 2 or 5 times a power of ten; linear ticks are evenly
/// spaced.
#[test]
fn every_figure_spans_its_axes_with_its_data_and_labels_log_axes_at_one_two_five() {
    let (dir, _) = quick();
    let db = dir.path().join("quick.sqlite");
    let figs = super::util::rt().block_on(async {
        let store = sweep::store::open_read_only(&db).await.unwrap();
        let input = sweep::report::load(&store, "quick").await.unwrap();
        sweep::report::figures(&input)
    });
    assert_eq!(figs.len(), all_figures().len());
    let mut log_axes = 0;
    for f in figs.iter().filter(|f| !f.is_empty()) {
        let (sx, sy) = f.scales();
        for (which, s) in [("x", &sx), ("y", &sy)] {
            let share = s.data_share();
            assert!(
                share >= 1.0 / 3.0,
                "{}: the data span {:.0} % of the {which} axis ({s:?})",
                f.name,
                100.0 * share
            );
            assert!(
                s.ticks.len() >= 2 || !f.x.categories.is_empty(),
                "{}: {which} ticks {s:?}",
                f.name
            );
            if s.log {
                log_axes += 1;
                for (pos, label) in &s.ticks {
                    let v = 10f64.powf(*pos);
                    let e = v.log10().floor();
                    let m = v / 10f64.powf(e);
                    assert!(
                        [1.0, 2.0, 5.0, 10.0].iter().any(|k| (m - k).abs() < 1e-6),
                        "{}: log tick {label} at {v}",
                        f.name
                    );
                }
            } else if s.ticks.len() >= 3 && f.x.categories.is_empty() {
                let d: Vec<f64> = s.ticks.windows(2).map(|w| w[1].0 - w[0].0).collect();
                assert!(
                    d.iter().all(|x| (x - d[0]).abs() < 1e-9 * d[0].abs()),
                    "{}: {d:?}",
                    f.name
                );
            }
        }
    }
    assert!(log_axes >= 20, "{log_axes} log axes");
}

#[test]
fn pictures_of_the_gas_are_drawn_and_not_blank() {
    let (_, out) = quick();
    let pics: Vec<PathBuf> = std::fs::read_dir(out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with("gas_"))
        .collect();
    assert_eq!(pics.len(), 12, "{pics:?}");
    // A blank 420 x 444 PNG compresses to about 2 kB; 500 shaded discs do not.
    for p in &pics {
        let b = std::fs::read(p).unwrap();
        assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n");
        assert!(
            b.len() > 15_000,
            "{} is {} bytes: blank?",
            p.display(),
            b.len()
        );
    }
}

/// Parses extended XYZ: (count, comment, rows of whitespace-separated fields).
fn read_xyz(text: &str) -> (usize, String, Vec<Vec<String>>) {
    let mut lines = text.lines();
    let n: usize = lines.next().unwrap().trim().parse().unwrap();
    let comment = lines.next().unwrap().to_string();
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split_whitespace().map(str::to_string).collect())
        .collect();
    (n, comment, rows)
}

#[test]
fn a_stored_frame_exports_as_extended_xyz_that_parses_back() {
    let (dir, _) = quick();
    let db = dir.path().join("quick.sqlite");
    let sweep = || {
        let mut c = Command::new(env!("CARGO_BIN_EXE_sweep"));
        c.arg("--db").arg(&db).env_remove("SWEEP_DB");
        c
    };
    let q = sweep()
        .args([
            "query",
            "--csv",
            "select job_id, t0_theory from jobs where film = 'thick' order by job_id limit 1",
        ])
        .output()
        .unwrap();
    let line = String::from_utf8(q.stdout)
        .unwrap()
        .lines()
        .nth(1)
        .unwrap()
        .to_string();
    let (job, _) = line.split_once(',').unwrap();
    let list = sweep()
        .args(["snapshot", &job[..6], "--list"])
        .output()
        .unwrap();
    let listing = String::from_utf8(list.stdout).unwrap();
    assert_eq!(
        listing.lines().count(),
        4,
        "header and three frames: {listing}"
    );
    for (wrap, name) in [(false, "unwrapped.xyz"), (true, "wrapped.xyz")] {
        let path = dir.path().join(name);
        let mut c = sweep();
        c.args(["snapshot", job, "--t0", "2", "--out"]).arg(&path);
        if wrap {
            c.arg("--wrap");
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let (n, comment, rows) = read_xyz(&std::fs::read_to_string(&path).unwrap());
        assert_eq!(n, 500);
        assert_eq!(rows.len(), 500);
        let lattice = comment
            .split("Lattice=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap();
        let l: Vec<f64> = lattice.split(' ').map(|x| x.parse().unwrap()).collect();
        assert_eq!(l.len(), 9);
        assert!(l[0] > 50.0 && l[0] == l[4] && l[4] == l[8] && l[1] == 0.0);
        assert!(comment.contains(
            "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:cluster:I:1:cluster_mass:I:1:coordination:I:1"
        ));
        assert!(
            comment.contains("pbc=\"T T F\"") && comment.contains("t_over_t0=2."),
            "{comment}"
        );
        let mut count = std::collections::HashMap::new();
        for r in &rows {
            assert_eq!(r.len(), 11, "{r:?}");
            assert_eq!(r[0], "X");
            assert_eq!(r[7], "2", "radius d / 2");
            let c: usize = r[8].parse().unwrap();
            assert!(c < 500);
            *count.entry(c).or_insert(0usize) += 1;
        }
        for r in &rows {
            let (c, m): (usize, usize) = (r[8].parse().unwrap(), r[9].parse().unwrap());
            assert_eq!(count[&c], m, "cluster_mass matches the cluster's members");
            let k: usize = r[10].parse().unwrap();
            assert!(k < 13 && (m > 1 || k == 0));
            if wrap {
                for x in &r[1..=2] {
                    let x: f64 = x.parse().unwrap();
                    assert!((0.0..=l[0]).contains(&x), "wrapped coordinate {x}");
                }
            }
        }
        assert!(count.values().any(|&m| m > 5), "clusters by 2 t0");
    }
    let bad = sweep()
        .args(["snapshot", "zzzz", "--out", "-"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no job id starts with"));
}

/// A frame exported by `sweep snapshot` loads in ASE and in OVITO with the same count, cell,
/// pbc, velocities, radius (d / 2) and cluster ids as the file's own columns.
#[test]
fn the_xyz_export_loads_in_ase_and_ovito() {
    let Some(python) =
        super::util::python_env("SWEEP_XYZ_VENV", "xyz-readers", "import ase.io, ovito.io")
    else {
        super::util::tool_missing(
            "ASE AND OVITO ARE MISSING: the XYZ export was not read by them. \
             Install them with scripts/install-xyz-readers.sh",
        );
        return;
    };
    let (dir, _) = quick();
    let db = dir.path().join("quick.sqlite");
    let path = dir.path().join("readers.xyz");
    let sweep = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_sweep"))
            .arg("--db")
            .arg(&db)
            .env_remove("SWEEP_DB")
            .args(args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let csv = sweep(&[
        "query",
        "--csv",
        "select job_id from jobs where film = 'thin' order by job_id limit 1",
    ]);
    let job = csv.lines().nth(1).unwrap().to_string();
    sweep(&["snapshot", &job, "--out", path.to_str().unwrap()]);
    let (n, comment, rows) = read_xyz(&std::fs::read_to_string(&path).unwrap());
    let o = Command::new(&python)
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/xyz_readers.py"))
        .arg(&path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let got: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let l: f64 = comment
        .split("Lattice=\"")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let cell = serde_json::json!([[l, 0.0, 0.0], [0.0, l, 0.0], [0.0, 0.0, l]]);
    let num = |s: &String| s.parse::<f64>().unwrap();
    let velocity: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| r[4..7].iter().map(num).collect())
        .collect();
    let cluster: Vec<i64> = rows.iter().map(|r| r[8].parse().unwrap()).collect();
    assert!(
        cluster.iter().any(|&c| c != cluster[0]),
        "more than one cluster"
    );
    for reader in ["ase", "ovito"] {
        let r = &got[reader];
        assert_eq!(r["count"], n, "{reader}");
        assert_eq!(r["cell"], cell, "{reader}");
        assert_eq!(r["pbc"], serde_json::json!([true, true, false]), "{reader}");
        let v: Vec<Vec<f64>> = serde_json::from_value(r["velocity"].clone()).unwrap();
        assert_eq!(v, velocity, "{reader}: velocities");
        let radius: Vec<f64> = serde_json::from_value(r["radius"].clone()).unwrap();
        assert!(
            radius.len() == n && radius.iter().all(|&x| x == sweep::sim::D / 2.0),
            "{reader}: radius"
        );
        let c: Vec<i64> = serde_json::from_value(r["cluster"].clone()).unwrap();
        assert_eq!(c, cluster, "{reader}: cluster ids");
    }
    assert_eq!(got["ase"]["species"], serde_json::json!(["X"]));
}

#[test]
fn a_second_report_of_the_same_store_is_byte_identical() {
    let (dir, out) = quick();
    let again = dir.path().join("again");
    let o = Command::new(env!("CARGO_BIN_EXE_sweep"))
        .arg("--db")
        .arg(dir.path().join("quick.sqlite"))
        .args(["report", "--campaign", "quick", "--out"])
        .arg(&again)
        .env_remove("SWEEP_DB")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in FIGURES {
        for ext in ["csv", "svg"] {
            let name = format!("{f}.{ext}");
            assert!(
                std::fs::read(out.join(&name)).unwrap()
                    == std::fs::read(again.join(&name)).unwrap(),
                "{name} differs between two reports of one store"
            );
        }
    }
}

/// `sweep refit` rebuilds each job's fit input from the store: on a campaign fitted by this very
/// build it must reproduce every stored value exactly, and a value changed behind its back is
/// put right (and only with --dry-run left alone).
#[test]
fn refit_reproduces_the_stored_fits_and_repairs_a_changed_one() {
    use super::campaign::{ok, scalar, stderr, sweep};
    let (dir, _) = quick();
    let work = tempfile::tempdir().unwrap();
    let db = work.path().join("refit.sqlite");
    // A copy of the shared campaign (the database and, if any, its write-ahead log).
    for ext in ["", "-wal"] {
        let from = dir.path().join(format!("quick.sqlite{ext}"));
        if from.exists() {
            std::fs::copy(&from, work.path().join(format!("refit.sqlite{ext}"))).unwrap();
        }
    }
    let refit = |dry: bool| {
        let mut c = sweep(&db);
        c.arg("refit");
        if dry {
            c.arg("--dry-run");
        }
        let o = ok(&mut c);
        (String::from_utf8_lossy(&o.stdout).into_owned(), stderr(&o))
    };
    let (out, err) = refit(true);
    assert!(
        err.contains("12 finished jobs refitted, 0 fitted values changed"),
        "{err}\n{out}"
    );
    assert!(out.is_empty(), "{out}");

    let job = scalar(&db, "select job_id from jobs order by job_id limit 1");
    let xi = |db: &Path| {
        scalar(
            db,
            &format!("select value from fits where job_id = '{job}' and name = 'xi'"),
        )
    };
    let right = xi(&db);
    assert!(right.parse::<f64>().is_ok(), "xi of {job}: {right}");
    let config = scalar(
        &db,
        &format!("select config_id from jobs where job_id = '{job}'"),
    );
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    rt.block_on(async {
        let store = sweep::store::open(&db, false).await.unwrap();
        let wrong = sweep::store::FitRow {
            name: "xi",
            value: Some(99.0),
            stderr: None,
            window: None,
            points: None,
            rms: None,
            reason: None,
        };
        store
            .replace_fits(&job, &config, &[wrong], &[])
            .await
            .unwrap();
        store.close().await;
    });
    assert_eq!(xi(&db), "99.0");
    let (out, err) = refit(true);
    assert!(err.contains("1 fitted values changed (dry run"), "{err}");
    assert!(
        out.contains(&job) && out.contains("xi: 99.000000 ->"),
        "{out}"
    );
    assert_eq!(xi(&db), "99.0", "the dry run wrote");
    let (_, err) = refit(false);
    assert!(err.contains("1 fitted values changed"), "{err}");
    assert_eq!(xi(&db), right);
    let (_, err) = refit(false);
    assert!(err.contains("0 fitted values changed"), "{err}");
    // --partial prints every fit of every job and writes nothing.
    let o = ok(sweep(&db).args(["refit", "--partial"]));
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(out.matches(" samples, to ").count(), 12, "{out}");
    let xi_lines = out
        .lines()
        .filter(|l| l.trim_start().starts_with("xi: "))
        .count();
    assert_eq!(xi_lines, 12, "{out}");
    assert!(stderr(&o).contains("nothing written"), "{}", stderr(&o));
    assert_eq!(xi(&db), right);

    // A dry run opens the file read-only: on an older schema it says so and migrates nothing.
    let latest: i64 = scalar(&db, "select max(version) from _sqlx_migrations")
        .parse()
        .unwrap();
    rt.block_on(async {
        use sqlx::Connection;
        let url = format!("sqlite://{}", db.display());
        let mut conn = sqlx::SqliteConnection::connect(&url).await.unwrap();
        sqlx::query("delete from _sqlx_migrations where version = ?")
            .bind(latest)
            .execute(&mut conn)
            .await
            .unwrap();
        conn.close().await.unwrap();
    });
    // So do the other commands that only read it, whose queries name the newest columns.
    let quick_toml = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/quick.toml");
    let commands: [&[&str]; 5] = [
        &["refit", "--dry-run"],
        &["refit", "--partial"],
        &["status"],
        &["snapshot", "--list", "1"],
        &["plan", "--dry-run", quick_toml],
    ];
    for args in commands {
        let o = sweep(&db).args(args).output().unwrap();
        let e = stderr(&o);
        assert!(!o.status.success(), "{args:?} ran on an older schema");
        assert!(
            e.contains(&format!("schema version {}", latest - 1)) && e.contains("writes nothing"),
            "{e}"
        );
    }
    let now = scalar(&db, "select max(version) from _sqlx_migrations");
    assert_eq!(now, (latest - 1).to_string(), "a dry run migrated the file");
}

/// Splits a CSV line (the report's CSVs quote only labels with commas).
fn csv_fields(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (vec![], String::new(), false);
    for ch in line.chars() {
        match ch {
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            c => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// The cooling figure plots, for every parameter point, the mean of T/T0 over its seeds at
/// each sample with a band of one standard error, and the closed form (1 - t/t0)^2: all three
/// recomputed here from the stored samples.
#[test]
fn the_cooling_figure_plots_the_mean_over_seeds_its_standard_error_and_the_closed_form() {
    let (dir, out) = quick();
    let db = dir.path().join("quick.sqlite");
    let q = Command::new(env!("CARGO_BIN_EXE_sweep"))
        .arg("--db")
        .arg(&db)
        .args([
            "query",
            "--csv",
            "select j.film, j.phi, s.idx, s.t_over_t0, s.temperature / j.temperature0
             from samples s join jobs j using (job_id) where j.state = 'done'",
        ])
        .output()
        .unwrap();
    assert!(q.status.success(), "{}", String::from_utf8_lossy(&q.stderr));
    // (film, phi in %, idx) -> (t/t0 values, T/T0 values) over the seeds.
    type Seeds = (Vec<f64>, Vec<f64>);
    let mut by: std::collections::BTreeMap<(String, String, i64), Seeds> = Default::default();
    for line in String::from_utf8(q.stdout).unwrap().lines().skip(1) {
        let f = csv_fields(line);
        let phi = format!("{}", (f[1].parse::<f64>().unwrap() * 1e5).round() / 1e3);
        let e = by
            .entry((f[0].clone(), phi, f[2].parse().unwrap()))
            .or_default();
        e.0.push(f[3].parse().unwrap());
        e.1.push(f[4].parse().unwrap());
    }
    let csv = std::fs::read_to_string(out.join("cooling.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("series,t / t0,T / T0,y_low,y_high"));
    let (mut checked, mut closed) = (0, 0);
    let mut per_label: std::collections::BTreeMap<String, usize> = Default::default();
    for line in lines {
        let f = csv_fields(line);
        let (x, y): (f64, f64) = (f[1].parse().unwrap(), f[2].parse().unwrap());
        if f[0] == "T0 (1 - t/t0)^2" {
            assert!((y - (1.0 - x).powi(2)).abs() <= 1e-12, "{line}");
            closed += 1;
            continue;
        }
        // "thin, phi 1.95 %, d_c 1.07": the point's film and phi.
        let film = f[0].split(',').next().unwrap().to_string();
        let phi = f[0]
            .split("phi ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .to_string();
        // The sample this row is: the index whose mean time is x.
        let ((_, _, idx), (ts, temps)) = by
            .iter()
            .find(|((fl, p, _), (ts, _))| {
                *fl == film
                    && *p == phi
                    && (ts.iter().sum::<f64>() / ts.len() as f64 - x).abs() <= 1e-12 * x
            })
            .unwrap_or_else(|| panic!("no stored sample at {line}"));
        let n = temps.len() as f64;
        assert_eq!(n, 3.0, "three seeds at {film} {phi} idx {idx}: {ts:?}");
        let mean = temps.iter().sum::<f64>() / n;
        let se = (temps.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
        assert!((y - mean).abs() <= 1e-12 * mean, "{line}: mean {mean}");
        let (lo, hi): (f64, f64) = (f[3].parse().unwrap(), f[4].parse().unwrap());
        assert!(
            (hi - (mean + se)).abs() <= 1e-12 * mean && (lo - (mean - se)).abs() <= 1e-12 * mean,
            "{line}: se {se}"
        );
        *per_label.entry(f[0].clone()).or_default() += 1;
        checked += 1;
    }
    assert_eq!(per_label.len(), 4, "{per_label:?}");
    let samples_per_point = by.len() / 4;
    assert!(
        per_label.values().all(|&k| k == samples_per_point),
        "{per_label:?} against {samples_per_point}"
    );
    assert_eq!(checked, by.len());
    assert_eq!(closed, 61);
}

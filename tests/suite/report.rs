//! `sweep run sweeps/quick.toml --report DIR` end to end, and the page in a real browser.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The quick campaign, run once for every test here: (temp dir, report dir).
fn quick() -> &'static (tempfile::TempDir, PathBuf) {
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
    for f in FIGURES {
        for ext in ["svg", "png", "csv"] {
            let p = out.join(format!("{f}.{ext}"));
            let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
            // No quick job gets cold enough for the asymptotic coordination (T < 0.06): its
            // CSV is a header alone, and the page says so.
            let least = if f == "asymptotic_coordination" && ext == "csv" {
                20
            } else {
                100
            };
            assert!(len > least, "{} missing or empty", p.display());
        }
        let png = std::fs::read(out.join(format!("{f}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{f}.png");
        let svg = std::fs::read_to_string(out.join(format!("{f}.svg"))).unwrap();
        assert!(svg.starts_with("<svg"), "{f}.svg");
    }
    // The CSVs hold the plotted data: the cooling curves of all four points and the closed form.
    let csv = std::fs::read_to_string(out.join("cooling.csv")).unwrap();
    assert!(csv.starts_with("series,t / t0,T / T0,y_low,y_high\n"));
    for s in ["thin, phi 1.95 %", "thick, phi 3.9 %", "T0 (1 - t/t0)^2"] {
        assert!(csv.contains(s), "{s} not in cooling.csv");
    }
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let imgs = html.matches("<img ").count();
    assert_eq!(imgs, FIGURES.len());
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
    assert!(named.len() >= 4 * FIGURES.len(), "{}", named.len());
    for f in named {
        assert!(
            out.join(f).is_file(),
            "the page names {f}, which is not there"
        );
    }
    let at = html.find("id=\"asymptotic_coordination\"").unwrap();
    assert!(html[at..].contains("(no data yet)"));
    assert_eq!(
        html.matches("(no data yet)").count(),
        1,
        "only that figure is empty"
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
        let msg = "CHROMIUM IS MISSING: the browser test of the report did not run. \
                   Install it with scripts/install-chromium.sh";
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("{msg} (CI=true: this is a failure)");
        }
        eprintln!("\n!!!!!!!! {msg} !!!!!!!!\n");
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
        body.contains(&format!("data-images-loaded=\"{}\"", FIGURES.len())),
        "not every image loaded: {body}"
    );
    assert!(body.contains("data-images-broken=\"0\""), "{body}");
    let shot = out.join("screenshot.png");
    run(&[
        "--window-size=1100,3000",
        &format!("--screenshot={}", shot.display()),
    ]);
    let png = std::fs::read(&shot).unwrap();
    assert!(
        png.len() > 20_000 && &png[..4] == b"\x89PNG",
        "screenshot of {} bytes",
        png.len()
    );
    // Kept for a look: target/report-screenshot.png.
    let keep = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/report-screenshot.png");
    let _ = std::fs::copy(&shot, keep);
}

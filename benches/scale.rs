//! `cargo bench --bench scale`: the orchestrator at 10^3, 10^4 and 10^5 jobs, with made-up
//! results (`Store::fill_synthetic`: the shape of a job of N = 100 to 1 t0) and no simulation.
//!
//! For each size, in a fresh store: `sweep plan` of the campaign; `sweep status` with every job
//! pending; `sweep submit --dry-run` in tasks of 1000 jobs (the shards written); the shards
//! filled with results and merged back (`sweep merge`); claim-and-store of 200 jobs of a second
//! campaign, one at a time as the runner does (claim, the samples in one batch, done), in the
//! store holding all the others; 80 real jobs of N = 100 to 1 t0 (60 ms each), then 80 of
//! N = 600 (a quarter of a second), run in it (`sweep run`: the process's CPU besides the
//! simulation's, which is the store's and the engine's, and the writer's time in transactions,
//! each against the simulation's CPU, and transactions per job; also in an empty store first);
//! `sweep status` with every job done; `sweep doctor`; `sweep export` (each table timed);
//! `sweep report`, as a child process with its peak memory. Then each step's growth exponent,
//! d ln(time) / d ln(jobs), between the sizes.
//!
//! `SWEEP_BENCH_SCALE_SIZES` (default `1000,10000,100000`) picks the sizes, and
//! `SWEEP_BENCH_SCALE_REPORT_MAX` (default: every size) the largest size the report is run at.
//! `SWEEP_BENCH_SCALE_KEEP=1` keeps each size's folder (the store, the shards, the exports) and
//! prints where it is.
use std::path::{Path, PathBuf};
use std::time::Instant;
use sweep::Project;
use sweep::project::{ExportOptions, ExportTable, Slurm, SubmitOptions};
use sweep::store::{
    Distribution, EndState, FitRow, Place, SampleRow, SyntheticShape, Usage, Write,
};

/// Real jobs to 1 t0, 2 films x 40 seeds: (campaign, N, what a row calls them). N = 100 takes
/// about 60 ms of CPU here, N = 600 about a quarter of a second.
const REAL: [(&str, u32, &str); 2] = [
    ("small", 100, "80 real jobs"),
    ("quarter", 600, "80 real 0.25-s jobs"),
];

/// The sweep file of one of [`REAL`].
fn real_text(name: &str, n: u32) -> String {
    format!(
        "name = \"{name}\"\n[grid]\nfilm = [\"thin\", \"thick\"]\nphi = 0.0195\nn = {n}\n\
         d_c = 1.07\nseed = {{ first = 1, count = 40 }}\n[run]\nt_end_t0 = 1\n"
    )
}

/// This process's CPU seconds so far (every thread).
fn process_cpu() -> f64 {
    // SAFETY: rusage is plain data, which getrusage fills.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    t(u.ru_utime) + t(u.ru_stime)
}

/// Runs the 80 real jobs of campaign `name` (N = `n`) in the project's store (which may hold
/// others) on every core, and returns (the CPU of everything but the simulation, as a share of
/// the simulation's CPU; the writer's time in transactions, likewise; transactions per job).
fn small_run(project: &Project, dir: &Path, name: &str, n: u32) -> (f64, f64, f64) {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, real_text(name, n)).unwrap();
    project
        .plan(&sweep::load_sweep_file(&file).unwrap())
        .unwrap();
    let opts = sweep::RunOptions::new(Some(name.into()));
    let before = process_cpu();
    let s = project
        .run(&opts, &sweep::StopToken::new(), |_| {})
        .unwrap();
    let other = process_cpu() - before - s.cpu_seconds;
    assert_eq!(s.done, 80);
    (
        other / s.cpu_seconds,
        s.store_seconds / s.cpu_seconds,
        s.transactions as f64 / 80.0,
    )
}

/// A campaign of `jobs` jobs: 2 films x 5 phi x 2 N (100, 200) points, jobs / 20 seeds each.
fn sweep_text(name: &str, jobs: usize, first_seed: usize) -> String {
    format!(
        "name = \"{name}\"\n[grid]\nfilm = [\"thin\", \"thick\"]\n\
         phi = [0.01, 0.02, 0.03, 0.04, 0.05]\nn = [100, 200]\nd_c = 1.07\n\
         seed = {{ first = {first_seed}, count = {} }}\n[run]\nt_end_t0 = 1\n",
        jobs / 20
    )
}

fn timed<T>(f: impl FnOnce() -> T) -> (f64, T) {
    let t = Instant::now();
    let out = f();
    (t.elapsed().as_secs_f64(), out)
}

/// Runs the binary and returns (wall seconds, peak resident bytes).
///
/// The peak is the child's `VmHWM` (its own address space's high-water mark), read every 10 ms
/// until it exits: `ru_maxrss` will not do, as on Linux it counts from the resident size of the
/// process a child was spawned from (kept across exec), here the bench with its fills.
fn child(db: &Path, args: &[&str]) -> (f64, u64) {
    let t = Instant::now();
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_sweep"))
        .arg("--db")
        .arg(db)
        .args(args)
        .env_remove("SWEEP_DB")
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let status_file = format!("/proc/{}/status", c.id());
    let mut peak = 0u64;
    let status = loop {
        if let Some(s) = c.try_wait().unwrap() {
            break s;
        }
        if let Ok(text) = std::fs::read_to_string(&status_file)
            && let Some(kb) = text
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        {
            peak = peak.max(kb * 1024);
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    };
    assert!(status.success(), "sweep {args:?} failed");
    (t.elapsed().as_secs_f64(), peak)
}

fn sample(idx: i64, t: f64) -> SampleRow {
    SampleRow {
        idx,
        t,
        t_over_t0: t / 100.0,
        temperature: 45.0 / (1.0 + idx as f64),
        t_trans: 1.0,
        t_rot: 0.5,
        t_int: 0.25,
        f_trans: 300,
        f_rot: 20,
        f_int: 10,
        n_clusters: 90,
        mean_mass: 1.1,
        largest_mass: 4,
        largest_fraction: 0.04,
        spanning: false,
        box_long: Some(false),
        coordination: 0.2,
        coordination_largest: 1.5,
        counters: [1000 * (idx + 1), 1, 2, 3, 4, 5, 6, 7, 8],
    }
}

/// One job's writes as the runner makes them: 30 samples with their distributions, then done.
fn job_writes(job: &str, worker: &str, config: &str) -> Vec<Write> {
    let mass: String = format!(
        "[{}]",
        (1..=20)
            .map(|m| format!("[{m},{}]", 1000 / m))
            .collect::<Vec<_>>()
            .join(",")
    );
    let mut w: Vec<Write> = (0..30)
        .map(|i| Write::Sample {
            job_id: job.into(),
            row: sample(i, 100.0 * (i + 1) as f64 / 30.0),
            distributions: vec![
                (i, "mass", mass.clone()),
                (i, "gyration", mass.clone()),
                (i, "coordination", "[40,30,20,8,2]".into()),
            ] as Vec<Distribution>,
        })
        .collect();
    let fit = |name| FitRow {
        name,
        value: Some(1.0),
        stderr: Some(0.1),
        window: Some((0.0, 1.0)),
        points: Some(10),
        rms: Some(0.01),
        reason: None,
    };
    w.push(Write::Done {
        job_id: job.into(),
        worker: worker.into(),
        config_id: config.into(),
        end_state: EndState {
            next_sample: 30,
            t: 100.0,
            state: vec![7; 4096],
        },
        fits: ["t0", "gamma", "d_f", "d_f_box", "xi", "t_star", "t_c"]
            .into_iter()
            .map(fit)
            .collect(),
        distributions: vec![(-1, "d_f_by_sample", "[[1.0,2.0,0.1]]".into())],
        usage: Usage {
            events: 30_000,
            cpu_seconds: 0.25,
            wall_seconds: 0.25,
            threads: 1,
        },
    });
    w
}

fn sqlite_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "sqlite"))
        .collect();
    v.sort();
    v
}

/// Every step's seconds at one size (and the report's peak bytes).
fn one_size(jobs: usize, report_max: usize) -> Vec<(String, f64)> {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("scale.sqlite");
    let file = dir.path().join("scale.toml");
    std::fs::write(&file, sweep_text("scale", jobs, 1)).unwrap();
    let probe_file = dir.path().join("probe.toml");
    std::fs::write(&probe_file, sweep_text("probe", 200, 1_000_000)).unwrap();
    let mut out = vec![];
    let project = Project::create(&db).unwrap();
    let (t, planned) = timed(|| {
        let c = sweep::load_sweep_file(&file).unwrap();
        project.plan(&c).unwrap()
    });
    assert_eq!(planned.counts.new as usize, jobs);
    out.push(("plan".to_string(), t));
    let probe = sweep::load_sweep_file(&probe_file).unwrap();
    project.plan(&probe).unwrap();
    let probe_config = probe.run.id();
    let (t, s) = timed(|| project.status("scale").unwrap());
    assert!(!s.points.is_empty());
    out.push(("status, all pending".into(), t));

    let shards = dir.path().join("shards");
    let opts = SubmitOptions {
        campaign: Some("scale".into()),
        tasks: None,
        jobs_per_task: Some(1000),
        partition: None,
        time: "04:00:00".into(),
        cpus_per_task: Some(1),
        threads_per_job: None,
        max_array_size: 1001,
        checkpoint_every: 60.0,
        missing: false,
        dry_run: true,
        shard_dir: Some(shards.clone()),
        exe: PathBuf::from(env!("CARGO_BIN_EXE_sweep")),
    };
    let (t, sub) = timed(|| project.submit(&opts, &Slurm).unwrap());
    assert_eq!(sub.jobs, jobs);
    out.push(("submit --dry-run".into(), t));
    let files = sqlite_files(&sub.dir);
    assert_eq!(files.len(), jobs.div_ceil(1000));
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    let (t, ()) = timed(|| {
        rt.block_on(async {
            for f in &files {
                let s = sweep::store::open(f, false).await.unwrap();
                s.fill_synthetic("scale", &SyntheticShape::default())
                    .await
                    .unwrap();
                s.close().await;
            }
        })
    });
    out.push(("(fill the shards, SQL)".into(), t));
    let (t, merged) = timed(|| project.merge(&files).unwrap());
    let done: u64 = merged.iter().map(|(_, c)| c.jobs_done).sum();
    assert_eq!(done as usize, jobs);
    out.push(("merge (shards of 1000 jobs)".into(), t));

    // Claim and store, job by job, in the store that holds every other job.
    let (t, ()) = timed(|| {
        rt.block_on(async {
            let store = sweep::store::open(&db, false).await.unwrap();
            for _ in 0..200 {
                let c = store
                    .claim(Some("probe"), "bench", &Place::default(), 0.0)
                    .await
                    .unwrap()
                    .unwrap();
                let w = job_writes(&c.job.job_id, "bench", &probe_config);
                let (samples, done) = w.split_at(30);
                store.apply(samples).await.unwrap();
                store.apply(done).await.unwrap();
            }
            store.close().await;
        })
    });
    out.push(("claim and store, per job (ms)".into(), t / 200.0 * 1e3));

    for (name, n, rows) in REAL {
        let (cpu, wall, tx) = small_run(&project, dir.path(), name, n);
        out.push((format!("{rows}: other CPU / simulation CPU"), cpu));
        out.push((
            format!("{rows}: writer's transactions / simulation CPU"),
            wall,
        ));
        out.push((format!("{rows}: transactions per job"), tx));
    }
    let (t, s) = timed(|| project.status("scale").unwrap());
    assert!(!s.points.is_empty());
    out.push(("status, all done".into(), t));
    let (t, d) = timed(|| {
        project
            .doctor(std::time::Duration::from_secs(3600), false)
            .unwrap()
    });
    assert!(d.problems.is_empty(), "{:?}", d.problems.first());
    out.push(("doctor".into(), t));
    for table in ExportTable::ALL {
        let o = ExportOptions {
            tables: vec![table],
            ..ExportOptions::default()
        };
        let (t, f) = timed(|| {
            project
                .export("scale", dir.path().join("export"), &o)
                .unwrap()
        });
        out.push((format!("export {} ({} rows)", table.name(), f[0].rows), t));
    }
    project.close();
    let (t, rss) = child(
        &db,
        &[
            "export",
            "--campaign",
            "scale",
            "--out",
            dir.path().join("e2").to_str().unwrap(),
        ],
    );
    out.push(("export, all tables (child)".into(), t));
    out.push(("export peak RSS (MB)".into(), rss as f64 / 1e6));
    if jobs <= report_max {
        let (t, rss) = child(
            &db,
            &[
                "report",
                "--campaign",
                "scale",
                "--out",
                dir.path().join("report").to_str().unwrap(),
            ],
        );
        out.push(("report (child)".into(), t));
        out.push(("report peak RSS (MB)".into(), rss as f64 / 1e6));
    }
    out.push((
        "database (MB)".into(),
        std::fs::metadata(&db).unwrap().len() as f64 / 1e6,
    ));
    if std::env::var_os("SWEEP_BENCH_SCALE_KEEP").is_some() {
        eprintln!("kept {}", dir.keep().display());
    }
    out
}

/// A step's name without its parenthesis (which may hold a count that changes with the size).
fn stem(s: &str) -> &str {
    s.split(" (").next().unwrap()
}

fn main() {
    let sizes: Vec<usize> = std::env::var("SWEEP_BENCH_SCALE_SIZES")
        .unwrap_or_else(|_| "1000,10000,100000".into())
        .split(',')
        .map(|s| {
            s.trim()
                .parse()
                .expect("SWEEP_BENCH_SCALE_SIZES: jobs, comma-separated")
        })
        .collect();
    let report_max: usize = std::env::var("SWEEP_BENCH_SCALE_REPORT_MAX")
        .map(|s| s.parse().expect("SWEEP_BENCH_SCALE_REPORT_MAX: jobs"))
        .unwrap_or(usize::MAX);
    // The real jobs alone in an empty store: what the store costs a job at all.
    for (name, n, _) in REAL {
        let dir = tempfile::tempdir().unwrap();
        let project = Project::create(dir.path().join("empty.sqlite")).unwrap();
        let (cpu, wall, tx) = small_run(&project, dir.path(), name, n);
        println!(
            "80 real jobs (N = {n} to 1 t0) in an empty store: other CPU / simulation CPU \
             {cpu:.3}, the writer's time in transactions / simulation CPU {wall:.3}, {tx:.2} \
             transactions per job\n"
        );
    }
    let mut runs = vec![];
    for &n in &sizes {
        eprintln!("scale bench: {n} jobs");
        runs.push(one_size(n, report_max));
    }
    let header: Vec<String> = sizes.iter().map(|n| format!("{n} jobs")).collect();
    println!(
        "| step (s unless named) | {} | growth exponent |",
        header.join(" | ")
    );
    println!("|---|{}---|", "---|".repeat(sizes.len()));
    // Every step measured at any size, in the order first met (the report is left out above
    // SWEEP_BENCH_SCALE_REPORT_MAX).
    let mut names: Vec<&String> = vec![];
    for (name, _) in runs.iter().flatten() {
        if !names.iter().any(|n| stem(n) == stem(name)) {
            names.push(name);
        }
    }
    for name in names {
        let cells: Vec<Option<f64>> = runs
            .iter()
            .map(|r| r.iter().find(|(n, _)| stem(n) == stem(name)).map(|x| x.1))
            .collect();
        let text: Vec<String> = cells
            .iter()
            .map(|c| c.map_or("-".into(), |v| format!("{v:.3}")))
            .collect();
        // The slope of ln(time) against ln(jobs) over the sizes measured.
        let pts: Vec<(f64, f64)> = sizes
            .iter()
            .zip(&cells)
            .filter_map(|(&n, c)| c.filter(|v| *v > 0.0).map(|v| ((n as f64).ln(), v.ln())))
            .collect();
        let slope = if pts.len() >= 2 {
            let (x, y): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
            format!("{:.2}", sweep::analysis::fit::line(&x, &y).slope)
        } else {
            "-".into()
        };
        println!("| {name} | {} | {slope} |", text.join(" | "));
    }
}

//! `cargo bench --bench report`: `sweep report` of a 1000-job campaign. The store is filled with
//! synthetic finished jobs shaped like real ones (2 films x 5 phi x 100 seeds, N = 2000, 90
//! samples each with mass, gyration and coordination distributions, 10 fits, box counts and
//! partial clusters), then the report is made three times each way, alternated: read at once
//! (`load` then `write`) and as `sweep report` makes it (`build`, a chunk of points at a time).
//! Medians of 3.
mod common;
use common::median;

use std::time::Instant;
use sweep::campaign::parse;
use sweep::report::{load, write};
use sweep::store::{
    CampaignRun, EndState, FitRow, JobRow, Provenance, SampleRow, Usage, Write, open,
};

const TEXT: &str = "name = \"bench\"\n[grid]\nfilm = [\"thin\", \"thick\"]\n\
    phi = [0.005, 0.01, 0.02, 0.04, 0.08]\nn = 2000\nseed = { first = 1, count = 100 }\n[run]\nt_end_t0 = 5\n";

fn fit(name: &'static str, value: f64) -> FitRow {
    FitRow {
        name,
        value: Some(value),
        stderr: Some(0.01 * value),
        window: Some((1.0, 2.0)),
        points: Some(20),
        rms: Some(0.01),
        reason: None,
    }
}

fn main() {
    let rt = tokio::runtime::Runtime::new().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("report.sqlite");
    let c = parse("bench.toml", TEXT).unwrap();
    let config_id = c.run.id();
    let rows: Vec<JobRow> = c
        .jobs
        .iter()
        .map(|j| sweep::exec::rows::job_row(j, &config_id))
        .collect();
    let prov = Provenance {
        file: "bench.toml".into(),
        file_text: TEXT.into(),
        sweep_version: "bench".into(),
        git_commit: None,
        host: "bench".into(),
    };
    let t_fill = Instant::now();
    rt.block_on(async {
        let store = open(&db, true).await.unwrap();
        store
            .plan(
                "bench",
                None,
                &[(config_id.clone(), c.run.canonical())],
                &rows,
                &CampaignRun {
                    config_id: config_id.clone().into(),
                    t_end_t0: c.run.t_end_t0,
                    stop_temperature: c.run.stop_temperature,
                    threads: 1,
                },
                &[],
                &prov,
            )
            .await
            .unwrap();
        while let Some(job) = store
            .claim(Some("bench"), "w", &sweep::store::Place::default(), 0.0)
            .await
            .unwrap()
        {
            let spec = c.jobs.iter().find(|j| j.id() == job.job.job_id).unwrap();
            let t0 = spec.t0_theory();
            let times = spec.sample_times();
            let mut batch = vec![];
            for (i, &t) in times.iter().enumerate() {
                let x = t / t0;
                let ncl = if x < 1.0 {
                    2000.0
                } else {
                    (2000.0 / (1.0 + 4.0 * (x - 1.0)).powi(2)).max(1.0)
                };
                let mbar = 2000.0 / ncl;
                let masses: Vec<(u32, u32)> = (1..=(mbar as u32 * 3).clamp(1, 60))
                    .map(|m| (m, (ncl / m as f64) as u32 + 1))
                    .collect();
                let gyr: Vec<(u32, f64)> = masses
                    .iter()
                    .filter(|m| m.0 >= 2)
                    .flat_map(|&(m, k)| (0..k.min(8)).map(move |_| (m, (m as f64).sqrt())))
                    .collect();
                batch.push(Write::Sample {
                    job_id: job.job.job_id.clone(),
                    row: SampleRow {
                        idx: i as i64,
                        t,
                        t_over_t0: x,
                        temperature: 45.0 * (1.0 - x.min(0.99)).powi(2),
                        t_trans: 1.0,
                        t_rot: 0.5,
                        t_int: 0.2,
                        f_trans: 3 * ncl as i64,
                        f_rot: 100,
                        f_int: 200,
                        n_clusters: ncl as i64,
                        mean_mass: mbar,
                        largest_mass: (3.0 * mbar) as i64,
                        largest_fraction: 3.0 * mbar / 2000.0,
                        spanning: x > 4.0,
                        box_long: Some(x > 3.0),
                        coordination: 1.5 * (1.0 - 1.0 / mbar),
                        coordination_largest: 2.0,
                        counters: [i as i64 * 10000, 1, 2, 3, 4, 5, 6, 7, 8],
                    },
                    distributions: vec![
                        (i as i64, "mass", serde_json::to_string(&masses).unwrap()),
                        (i as i64, "gyration", serde_json::to_string(&gyr).unwrap()),
                        (i as i64, "coordination", "[200,600,700,400,100]".into()),
                    ],
                });
            }
            let boxes: Vec<(f64, u64)> = (0..12)
                .map(|k| (2f64.powi(k), (4000.0 / 4f64.powi(k)).max(1.0) as u64))
                .collect();
            let partial: Vec<(u32, f64, f64, u32)> = (1..30)
                .map(|l| (l, (l * l) as f64, l as f64, 100))
                .collect();
            batch.push(Write::Done {
                job_id: job.job.job_id.clone(),
                worker: "w".into(),
                config_id: config_id.clone().into(),
                end_state: EndState {
                    next_sample: times.len() as i64,
                    t: *times.last().unwrap(),
                    state: vec![0; 64],
                },
                fits: vec![
                    fit("t0", t0 * 1.01),
                    fit("gamma", 0.4),
                    fit("d_f", 2.0),
                    fit("d_f_box", 1.9),
                    fit("d_f_box_above", 2.9),
                    fit("xi", 2.0),
                    fit("t_star", 0.8 * t0),
                    fit("t_c", 4.0 * t0),
                    fit("t_c_long", 3.5 * t0),
                    fit("l_co", 30.0),
                    fit("coordination_asymptotic", 5.0),
                ],
                distributions: vec![
                    (-1, "box_counts", serde_json::to_string(&boxes).unwrap()),
                    (
                        -1,
                        "partial_clusters",
                        serde_json::to_string(&partial).unwrap(),
                    ),
                    (
                        -1,
                        "d_f_by_sample",
                        serde_json::to_string(
                            &times
                                .iter()
                                .map(|t| (*t, Some(2.0), Some(0.1)))
                                .collect::<Vec<_>>(),
                        )
                        .unwrap(),
                    ),
                ],
                usage: Usage {
                    events: 1,
                    cpu_seconds: 1.0,
                    wall_seconds: 1.0,
                    threads: 1,
                },
            });
            store.apply(&batch).await.unwrap();
        }
    });
    let fill = t_fill.elapsed().as_secs_f64();
    let size = std::fs::metadata(&db).unwrap().len()
        + std::fs::metadata(format!("{}-wal", db.display())).map_or(0, |m| m.len());
    // Alternated: the report read at once (load, then write), and as `sweep report` builds
    // it, a chunk of points at a time.
    let (mut t_load, mut t_write, mut t_build) = (vec![], vec![], vec![]);
    for k in 0..3 {
        let out = dir.path().join(format!("built{k}"));
        let t = Instant::now();
        let built = rt.block_on(async {
            let store = sweep::store::open_read_only(&db).await.unwrap();
            sweep::report::build(&store, "bench", &out).await.unwrap()
        });
        t_build.push(t.elapsed().as_secs_f64());
        assert_eq!(built.done, 1000);
        assert!(built.written.empty.is_empty(), "{:?}", built.written.empty);
        let out = dir.path().join(format!("report{k}"));
        let t = Instant::now();
        let input = rt.block_on(async {
            let store = sweep::store::open_read_only(&db).await.unwrap();
            load(&store, "bench").await.unwrap()
        });
        t_load.push(t.elapsed().as_secs_f64());
        assert_eq!(input.jobs.len(), 1000);
        let t = Instant::now();
        let w = write(&input, &out).unwrap();
        t_write.push(t.elapsed().as_secs_f64());
        assert!(w.empty.is_empty(), "{:?}", w.empty);
    }
    let (l, w) = (median(t_load), median(t_write));
    println!(
        "filled a 1000-job store in {fill:.1} s ({:.0} MB)",
        size as f64 / 1e6
    );
    println!("| step | jobs | median (s) |");
    println!("|---|---|---|");
    println!("| read the campaign (samples, fits, distributions) | 1000 | {l:.3} |");
    println!("| figures (SVG, PNG, CSV) and index.html | 1000 | {w:.3} |");
    println!("| report total, read at once | 1000 | {:.3} |", l + w);
    println!(
        "| report total, read a chunk of points at a time (`sweep report`) | 1000 | {:.3} |",
        median(t_build)
    );
}

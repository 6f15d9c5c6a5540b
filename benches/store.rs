//! `cargo bench --bench store`: the store's throughput. Planning a 100000-job sweep file
//! (parse, expand, hash, insert into a fresh database); writing samples with their
//! distributions through `Store::apply` in batches like the run's writer; `sweep status`'s
//! query over 100000 jobs; claiming jobs one by one. Medians of 3 (5 for the fast ones).
mod common;
use common::median;

use std::time::Instant;
use sweep::campaign::parse;
use sweep::store::{CampaignRun, Provenance, SampleRow, Write, open, status};

fn text(seeds: u32) -> String {
    format!(
        "name = \"bench\"\n[grid]\nfilm = [\"thin\", \"thick\"]\n\
         phi = [0.001, 0.002, 0.004, 0.008, 0.016]\nn = [10000, 20000, 40000, 80000, 160000]\n\
         d_c = [1.01, 1.035, 1.07, 1.1]\nseed = {{ first = 1, count = {seeds} }}\n[run]\nt_end_t0 = 5\n"
    )
}

fn rows(c: &sweep::campaign::Campaign) -> Vec<sweep::store::JobRow> {
    let config_id = c.run.id();
    c.jobs
        .iter()
        .map(|j| sweep::exec::rows::job_row(j, &config_id))
        .collect()
}

fn sample(idx: i64) -> SampleRow {
    let x = idx as f64;
    SampleRow {
        idx,
        t: x,
        t_over_t0: x / 100.0,
        temperature: 45.0 / (1.0 + x),
        t_trans: 1.0,
        t_rot: 2.0,
        t_int: 3.0,
        f_trans: 3000,
        f_rot: 100,
        f_int: 200,
        n_clusters: 900,
        mean_mass: 1.5,
        largest_mass: 20,
        largest_fraction: 0.02,
        spanning: false,
        box_long: Some(false),
        coordination: 0.4,
        coordination_largest: 2.1,
        counters: [idx * 1000, 1, 2, 3, 4, 5, 6, 7, 8],
    }
}

fn main() {
    let rt = tokio::runtime::Runtime::new().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let prov = Provenance {
        file: "bench.toml".into(),
        file_text: text(500),
        sweep_version: "bench".into(),
        git_commit: None,
        host: "bench".into(),
    };
    println!("| step | size | median (s) | rate |");
    println!("|---|---|---|---|");
    // Planning 100000 jobs: 2 films x 5 phi x 5 n x 4 d_c x 500 seeds.
    let (mut t_parse, mut t_plan) = (vec![], vec![]);
    for k in 0..3 {
        let t = Instant::now();
        let c = parse("bench.toml", &text(500)).unwrap();
        let r = rows(&c);
        t_parse.push(t.elapsed().as_secs_f64());
        assert_eq!(r.len(), 100_000);
        let db = dir.path().join(format!("plan{k}.sqlite"));
        rt.block_on(async {
            let store = open(&db, true).await.unwrap();
            let t = Instant::now();
            let configs = vec![(c.run.id(), c.run.canonical())];
            let run = CampaignRun {
                config_id: c.run.id().into(),
                t_end_t0: c.run.t_end_t0,
                stop_temperature: c.run.stop_temperature,
                threads: 1,
            };
            let counts = store
                .plan("bench", None, &configs, &r, &run, &[], &prov)
                .await
                .unwrap();
            t_plan.push(t.elapsed().as_secs_f64());
            assert_eq!(counts.new, 100_000);
        });
    }
    let (p, q) = (median(t_parse), median(t_plan));
    println!(
        "| parse + expand + hash | 100000 jobs | {p:.3} | {:.0} jobs/s |",
        1e5 / p
    );
    println!(
        "| plan into SQLite | 100000 jobs | {q:.3} | {:.0} jobs/s |",
        1e5 / q
    );
    println!(
        "| planning total (`sweep plan`) | 100000 jobs | {:.3} | |",
        p + q
    );

    let db = dir.path().join("plan0.sqlite");
    rt.block_on(async {
        let store = open(&db, true).await.unwrap();
        // Status over 100000 jobs.
        let mut ts = vec![];
        for _ in 0..5 {
            let t = Instant::now();
            let s = status(&store, "bench").await.unwrap();
            ts.push(t.elapsed().as_secs_f64());
            assert!(!s.points.is_empty());
        }
        println!("| status query | 100000 jobs | {:.4} | |", median(ts));
        // Claims.
        let t = Instant::now();
        for _ in 0..200 {
            store
                .claim(Some("bench"), "w", &sweep::store::Place::default(), 0.0)
                .await
                .unwrap()
                .unwrap();
        }
        let c = t.elapsed().as_secs_f64();
        println!(
            "| claim one job | 200 claims of 100000 | {:.5} | {:.0} claims/s |",
            c / 200.0,
            200.0 / c
        );
        // Samples with distributions (JSON of 200 masses, 200 radii, 10 coordinations),
        // in batches of 100 writes as the writer drains its channel.
        let ids: Vec<String> = sweep::store::read_only_query(
            &store,
            "select job_id from jobs where state = 'running'",
        )
        .await
        .unwrap()
        .rows
        .into_iter()
        .map(|r| match &r[0] {
            sweep::store::Cell::Text(id) => id.clone(),
            c => panic!("a job id: {c:?}"),
        })
        .collect();
        let mass: String =
            serde_json::to_string(&(1..=200).map(|m| (m, 3 * m)).collect::<Vec<_>>()).unwrap();
        let gyr: String = serde_json::to_string(
            &(1..=200)
                .map(|m| (m, (m as f64).sqrt()))
                .collect::<Vec<_>>(),
        )
        .unwrap();
        let mut tw = vec![];
        for rep in 0..3 {
            let writes: Vec<Write> = ids
                .iter()
                .flat_map(|id| {
                    let (mass, gyr) = (mass.clone(), gyr.clone());
                    (0..20).map(move |i| {
                        let idx = rep * 20 + i;
                        Write::Sample {
                            job_id: id.clone().into(),
                            row: sample(idx),
                            distributions: vec![
                                (idx, "mass", mass.clone()),
                                (idx, "gyration", gyr.clone()),
                                (idx, "coordination", "[1,2,3,4,5,6,7,8,9,10]".into()),
                            ],
                        }
                    })
                })
                .collect();
            let t = Instant::now();
            for chunk in writes.chunks(100) {
                store.apply(chunk).await.unwrap();
            }
            tw.push(t.elapsed().as_secs_f64());
        }
        let n = (ids.len() * 20) as f64;
        let w = median(tw);
        println!(
            "| store samples (+3 distributions each) | {n} samples | {w:.3} | {:.0} samples/s |",
            n / w
        );
    });
}

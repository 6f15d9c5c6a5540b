//! The export's tests: a campaign of two jobs made by hand (one done, with samples, fits and
//! distributions of every shape; one pending), exported as CSV and as Parquet.

use super::*;
use crate::store::tests::{on_a_new_store, plan_jobs, row};
use crate::store::{EndState, FitRow, SampleRow, Usage, Write};
use std::collections::BTreeMap;

fn sample(idx: i64, t: f64) -> SampleRow {
    SampleRow {
        idx,
        t,
        t_over_t0: t / 500.0,
        temperature: 10.0 / (1.0 + idx as f64),
        t_trans: 1.5,
        t_rot: 0.25,
        t_int: 0.125,
        f_trans: 3,
        f_rot: 2,
        f_int: 1,
        n_clusters: 90 - idx,
        mean_mass: 1.0 + 0.1 * idx as f64,
        largest_mass: 3 + idx,
        largest_fraction: 0.03,
        spanning: idx == 2,
        // Not recorded in the first sample (a row stored before it was kept).
        box_long: (idx > 0).then_some(idx >= 1),
        coordination: 0.5,
        coordination_largest: 1.0 / 3.0,
        // events, then core collisions ... list exits.
        counters: [1000 * (idx + 1), 10, 11, 12, 13, 14, 15, 16, 17],
    }
}

fn fit(name: &'static str, value: f64, stderr: Option<f64>) -> FitRow {
    FitRow {
        name,
        value: Some(value),
        stderr,
        window: None,
        points: None,
        rms: None,
        reason: None,
    }
}

/// Campaign "k": job "a" (N = 100) done to 2 t0 = 1000 with three samples, and job "b"
/// (N = 200) pending. `mass` is job a's mass distribution at its first sample.
async fn fill(s: &Store, mass: &str) {
    plan_jobs(s, &[row("a", 100), row("b", 200)]).await;
    let samples = [(0, 100.0), (1, 200.0), (2, 1000.0)].map(|(i, t)| Write::Sample {
        job_id: "a".into(),
        row: sample(i, t),
        distributions: if i == 0 {
            vec![
                (0, "mass", mass.to_string()),
                (0, "coordination", "[4,2,1]".to_string()),
            ]
        } else if i == 2 {
            vec![(2, "box_counts", "[[0.5,10],[1.0,4]]".to_string())]
        } else {
            vec![]
        },
    });
    s.apply(&samples).await.unwrap();
    sqlx::query("UPDATE jobs SET state = 'running', claimed_by = 'w' WHERE job_id = 'a'")
        .execute(s.pool())
        .await
        .unwrap();
    s.apply(&[Write::Done {
        job_id: "a".into(),
        worker: "w".into(),
        config_id: "c".into(),
        end_state: EndState {
            next_sample: 3,
            t: 1000.0,
            state: vec![1, 2, 3],
        },
        fits: vec![fit("t0", 499.5, Some(0.5)), fit("t_c", 3.0, None)],
        distributions: vec![(-1, "d_f_by_sample", "[[100.0,2.0,null]]".to_string())],
        usage: Usage {
            events: 3000,
            cpu_seconds: 1.25,
            wall_seconds: 1.5,
            threads: 1,
        },
    }])
    .await
    .unwrap();
}

const MASS: &str = "[[1,5],[2,3]]";

fn csv(format: Format) -> Options {
    Options {
        format,
        ..Options::default()
    }
}

/// The folder's files, by name, with their text (CSV) or their size.
fn files(dir: &Path) -> BTreeMap<String, String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            let text = std::fs::read_to_string(&p).unwrap_or_default();
            (name, text)
        })
        .collect()
}

/// A CSV's rows as maps from column to field (fields hold no commas here).
fn rows(text: &str) -> Vec<BTreeMap<String, String>> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            let fields: Vec<&str> = l.split(',').collect();
            assert_eq!(fields.len(), header.len(), "{l}");
            header
                .iter()
                .zip(fields)
                .map(|(h, f)| (h.to_string(), f.to_string()))
                .collect()
        })
        .collect()
}

#[test]
fn the_tables_hold_the_campaign_row_for_row() {
    on_a_new_store(|s, path| async move {
        fill(&s, MASS).await;
        let out = path.parent().unwrap().join("out");
        let written = export(&s, "k", &out, &csv(Format::Csv)).await.unwrap();
        let names: Vec<(&str, u64)> = written.iter().map(|f| (f.table.name(), f.rows)).collect();
        assert_eq!(
            names,
            [
                ("jobs", 2),
                ("points", 1),
                ("samples", 3),
                ("distributions", 8)
            ]
        );
        let f = files(&out);
        assert_eq!(
            f.keys().collect::<Vec<_>>(),
            ["distributions.csv", "jobs.csv", "points.csv", "samples.csv"]
        );
        for w in &written {
            assert_eq!(w.bytes, std::fs::metadata(&w.path).unwrap().len());
        }

        let jobs = rows(&f["jobs.csv"]);
        let cols: Vec<&str> = Table::Jobs.columns().iter().map(|c| c.name).collect();
        assert_eq!(f["jobs.csv"].lines().next().unwrap(), cols.join(","));
        assert_eq!(
            (jobs[0]["job_id"].as_str(), jobs[1]["job_id"].as_str()),
            ("a", "b")
        );
        let a = &jobs[0];
        for (column, value) in [
            ("campaign", "k"),
            ("film", "thin"),
            ("phi", "0.02"),
            ("n", "100"),
            ("seed", "1"),
            ("t_end_t0", "2.0"),
            ("t_end", "1000.0"),
            ("stop_temperature", ""),
            ("config_id", "c"),
            ("state", "done"),
            ("events", "3000"),
            ("cpu_seconds", "1.25"),
            ("wall_seconds", "1.5"),
            ("threads", "1"),
            ("t0_theory", "500.0"),
            ("t0", "499.5"),
            ("t0_err", "0.5"),
            ("t_c", "3.0"),
            ("t_c_err", ""),
            ("gamma", ""),
        ] {
            assert_eq!(a[column], value, "job a, {column}");
        }
        assert_eq!(
            (jobs[1]["state"].as_str(), jobs[1]["t0"].as_str()),
            ("pending", "")
        );
        // The run config is its JSON text, quoted by CSV for its quotes.
        assert_eq!(a["config"], "\"{\"\"t_end_t0\"\":2.0}\"");

        let points = rows(&f["points.csv"]);
        assert_eq!(points.len(), 1);
        assert_eq!(
            (
                points[0]["n"].as_str(),
                points[0]["seeds"].as_str(),
                points[0]["t_c"].as_str()
            ),
            ("100", "1", "3.0")
        );
        assert_eq!(points[0]["t0_ratio"], "0.999");
        assert_eq!(points[0]["t_c_se"], "");

        // Only the done job's samples, in order, every observable as stored.
        let samples = rows(&f["samples.csv"]);
        let idx: Vec<&str> = samples.iter().map(|r| r["idx"].as_str()).collect();
        assert_eq!(idx, ["0", "1", "2"]);
        let last = &samples[2];
        for (column, value) in [
            ("job_id", "a"),
            ("t", "1000.0"),
            ("t_over_t0", "2.0"),
            ("spanning", "1"),
            ("box_long", "1"),
            ("coordination_largest", "0.3333333333333333"),
            ("events", "3000"),
            ("list_exits", "17"),
        ] {
            assert_eq!(last[column], value, "last sample, {column}");
        }

        // One row per entry: pairs as x, y; a list of numbers as position and value; the
        // job's own rows at idx -1 without a time; the final state's at the last sample.
        let d: Vec<String> = rows(&f["distributions.csv"])
            .iter()
            .map(|r| {
                ["idx", "t", "kind", "x", "y", "z", "w"]
                    .map(|c| r[c].as_str())
                    .join(" ")
            })
            .collect();
        assert_eq!(
            d,
            [
                "-1  d_f_by_sample 100.0 2.0  ",
                "0 100.0 coordination 0.0 4.0  ",
                "0 100.0 coordination 1.0 2.0  ",
                "0 100.0 coordination 2.0 1.0  ",
                "0 100.0 mass 1.0 5.0  ",
                "0 100.0 mass 2.0 3.0  ",
                "2 1000.0 box_counts 0.5 10.0  ",
                "2 1000.0 box_counts 1.0 4.0  ",
            ]
        );
    });
}

/// Every Parquet table reads back, cell for cell, as its CSV: the same rows, the same values
/// (to the bit: the CSV's reals read back exactly), the same missing values.
#[test]
fn parquet_reads_back_as_its_csv() {
    use ::parquet::file::reader::{FileReader, SerializedFileReader};
    use ::parquet::record::Field;
    on_a_new_store(|s, path| async move {
        fill(&s, MASS).await;
        let dir = path.parent().unwrap();
        export(&s, "k", &dir.join("csv"), &csv(Format::Csv))
            .await
            .unwrap();
        export(&s, "k", &dir.join("pq"), &Options::default())
            .await
            .unwrap();
        for t in Table::ALL {
            let text = std::fs::read_to_string(dir.join(format!("csv/{}.csv", t.name()))).unwrap();
            let want: Vec<String> = text.lines().skip(1).map(str::to_string).collect();
            let file = std::fs::File::open(dir.join(format!("pq/{}.parquet", t.name()))).unwrap();
            let reader = SerializedFileReader::new(file).unwrap();
            let meta = reader.metadata().file_metadata();
            let names: Vec<&str> = meta
                .schema_descr()
                .columns()
                .iter()
                .map(|c| c.name())
                .collect();
            let cols: Vec<&str> = t.columns().iter().map(|c| c.name).collect();
            assert_eq!(names, cols, "{}", t.name());
            let kv = meta.key_value_metadata().unwrap();
            assert!(
                kv.iter()
                    .any(|k| k.key == "sweep.campaign" && k.value.as_deref() == Some("k"))
            );
            let got: Vec<String> = reader
                .get_row_iter(None)
                .unwrap()
                .map(|r| {
                    r.unwrap()
                        .get_column_iter()
                        .map(|(_, f)| match f {
                            Field::Null => String::new(),
                            Field::Long(i) => i.to_string(),
                            Field::Double(x) => format!("{x:?}"),
                            Field::Str(s) => csv_field(s).into_owned(),
                            other => panic!("{other:?}"),
                        })
                        .collect::<Vec<_>>()
                        .join(",")
                })
                .collect();
            assert_eq!(got, want, "{}", t.name());
        }
    });
}

/// Rows past one row group go into the next: a table of 5 rows in groups of 2 is 3 groups,
/// and reads back whole, with its missing values where they were.
#[test]
fn parquet_row_groups_hold_every_row() {
    use ::parquet::file::reader::{FileReader, SerializedFileReader};
    use ::parquet::record::Field;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.parquet");
    let columns = Table::Distributions.columns();
    let file = std::fs::File::create(&path).unwrap();
    let mut sink = parquet::ParquetSink::new(file, &path, columns, "k", 2).unwrap();
    for i in 0..5 {
        let job = format!("j{i}");
        let row = [
            Value::Text(&job),
            Value::Integer(i),
            if i % 2 == 0 {
                Value::Null
            } else {
                Value::Real(i as f64)
            },
            Value::Text("mass"),
            Value::Real(0.5 * i as f64),
            Value::Real(1.0),
            Value::Null,
            if i == 4 {
                Value::Real(-1.0)
            } else {
                Value::Null
            },
        ];
        Sink::row(&mut sink, &row).unwrap();
    }
    Box::new(sink).finish().unwrap();
    let reader = SerializedFileReader::new(std::fs::File::open(&path).unwrap()).unwrap();
    assert_eq!(reader.metadata().num_row_groups(), 3);
    let rows: Vec<Vec<Field>> = reader
        .get_row_iter(None)
        .unwrap()
        .map(|r| {
            r.unwrap()
                .get_column_iter()
                .map(|(_, f)| f.clone())
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 5);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[0], Field::Str(format!("j{i}")));
        assert_eq!(r[1], Field::Long(i as i64));
        let t = if i % 2 == 0 {
            Field::Null
        } else {
            Field::Double(i as f64)
        };
        assert_eq!(r[2], t);
        assert_eq!(r[4], Field::Double(0.5 * i as f64));
        assert_eq!(r[6], Field::Null);
        let w = if i == 4 {
            Field::Double(-1.0)
        } else {
            Field::Null
        };
        assert_eq!(r[7], w);
    }
}

/// Rows given with their shared head once (a distribution's entries) make the same file, byte
/// for byte, as the same rows one at a time, with row groups that end inside a batch.
#[test]
fn parquet_rows_sharing_a_head_are_the_rows_one_at_a_time() {
    let dir = tempfile::tempdir().unwrap();
    let columns = Table::Distributions.columns();
    let batches: Vec<(String, i64, Option<f64>, Vec<Value<'static>>)> = vec![
        (
            "a".into(),
            0,
            Some(0.5),
            (0..7)
                .flat_map(|k| {
                    let x = Value::Real(k as f64);
                    let z = if k % 3 == 0 {
                        Value::Null
                    } else {
                        Value::Real(-(k as f64))
                    };
                    [x, Value::Real(1.0), z, Value::Null]
                })
                .collect(),
        ),
        (
            "a".into(),
            1,
            None,
            vec![Value::Real(2.0), Value::Real(3.0), Value::Null, Value::Null],
        ),
        (
            "b".into(),
            -1,
            Some(1.5),
            (0..5)
                .flat_map(|k| {
                    [
                        Value::Real(k as f64),
                        Value::Real(0.25),
                        Value::Real(4.0),
                        Value::Real(k as f64),
                    ]
                })
                .collect(),
        ),
    ];
    let write = |name: &str, shared: bool| -> Vec<u8> {
        let path = dir.path().join(name);
        let file = std::fs::File::create(&path).unwrap();
        let mut sink = parquet::ParquetSink::new(file, &path, columns, "k", 3).unwrap();
        for (job, idx, t, tails) in &batches {
            let head = [
                Value::Text(job),
                Value::Integer(*idx),
                t.map_or(Value::Null, Value::Real),
                Value::Text("mass"),
            ];
            if shared {
                sink.rows_sharing(&head, tails).unwrap();
            } else {
                for tail in tails.chunks(4) {
                    let row: Vec<Value<'_>> = head.iter().chain(tail).copied().collect();
                    Sink::row(&mut sink, &row).unwrap();
                }
            }
        }
        Box::new(sink).finish().unwrap();
        std::fs::read(&path).unwrap()
    };
    let (one, shared) = (write("one.parquet", false), write("shared.parquet", true));
    assert_eq!(one, shared);
    use ::parquet::file::reader::{FileReader, SerializedFileReader};
    let reader =
        SerializedFileReader::new(std::fs::File::open(dir.path().join("shared.parquet")).unwrap())
            .unwrap();
    // 13 rows in groups of 3.
    assert_eq!(reader.metadata().num_row_groups(), 5);
    assert_eq!(reader.metadata().file_metadata().num_rows(), 13);
}

/// A file that cannot be written (a full disk, here `/dev/full`) fails the encoder thread; the
/// sink then says why, naming the file, at its next row group or at its finish.
#[test]
fn a_failing_encoder_stops_the_sink_with_its_error() {
    let path = std::path::Path::new("/dev/full");
    let file = std::fs::OpenOptions::new().write(true).open(path).unwrap();
    let columns = Table::Distributions.columns();
    let mut sink = parquet::ParquetSink::new(file, path, columns, "k", 1000).unwrap();
    let mut failed = None;
    for i in 0..400_000 {
        let job = format!("job-{i}");
        let row = [
            Value::Text(&job),
            Value::Integer(i),
            Value::Real(i as f64 * 0.1234567),
            Value::Text("mass"),
            Value::Real(i as f64 * 1.234567),
            Value::Real(1.0 / (1 + i) as f64),
            Value::Null,
            Value::Null,
        ];
        if let Err(e) = Sink::row(&mut sink, &row) {
            failed = Some(e);
            break;
        }
    }
    let e = match failed {
        Some(e) => e,
        None => Box::new(sink).finish().unwrap_err(),
    };
    let text = e.to_string();
    assert!(
        text.starts_with("/dev/full: writing Parquet") && text.contains("No space"),
        "{text}"
    );
}

/// A value a column cannot hold (none in a REQUIRED column, text in a real one) is refused,
/// naming the column.
#[test]
fn parquet_refuses_what_a_column_cannot_hold() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.parquet");
    let file = std::fs::File::create(&path).unwrap();
    let columns = Table::Distributions.columns();
    let mut sink = parquet::ParquetSink::new(file, &path, columns, "k", 2).unwrap();
    let row = [Value::Null; 8];
    let e = Sink::row(&mut sink, &row).unwrap_err().to_string();
    assert!(
        e.contains("column job_id") && e.contains("t.parquet"),
        "{e}"
    );
    let row = [
        Value::Text("j"),
        Value::Integer(0),
        Value::Null,
        Value::Text("mass"),
        Value::Text("x"),
        Value::Null,
        Value::Null,
        Value::Null,
    ];
    let e = Sink::row(&mut sink, &row).unwrap_err().to_string();
    assert!(e.contains("column x (Real)"), "{e}");
}

/// A distribution that is not a list of entries of 1 to 4 numbers stops the export, naming
/// the job, the sample and the kind, and no file is written: not the tables before it, not a
/// partial file, and an earlier export's files stay as they were.
#[test]
fn a_bad_distribution_writes_nothing_and_names_where_it_is() {
    for (mass, says) in [
        ("[[]]", "entry 0 has 0 values"),
        ("[[1,2,3,4,5]]", "entry 0 has 5 values"),
        ("[[null,1]]", "the first a number"),
        ("{\"m\":1}", "not a list of entries"),
    ] {
        on_a_new_store(|s, path| async move {
            fill(&s, mass).await;
            let out = path.parent().unwrap().join("out");
            std::fs::create_dir_all(&out).unwrap();
            std::fs::write(out.join("jobs.csv"), "before").unwrap();
            let e = export(&s, "k", &out, &csv(Format::Csv)).await.unwrap_err();
            let text = e.to_string();
            assert!(
                text.contains("distribution 'mass' of job a at sample 0") && text.contains(says),
                "{text}"
            );
            let f = files(&out);
            assert_eq!(f.keys().collect::<Vec<_>>(), ["jobs.csv"], "{mass}");
            assert_eq!(f["jobs.csv"], "before");
        });
    }
}

#[test]
fn an_unknown_campaign_or_a_table_twice_is_refused_before_anything_is_made() {
    on_a_new_store(|s, path| async move {
        fill(&s, MASS).await;
        let out = path.parent().unwrap().join("out");
        let e = export(&s, "nope", &out, &Options::default())
            .await
            .unwrap_err();
        assert!(e.to_string().contains("nope"), "{e}");
        let twice = Options {
            format: Format::Csv,
            tables: vec![Table::Jobs, Table::Samples, Table::Jobs],
        };
        let e = export(&s, "k", &out, &twice).await.unwrap_err();
        assert_eq!(e.to_string(), "table jobs named twice");
        assert!(!out.exists());
        // A folder that is a file is named in the error.
        std::fs::write(&out, "").unwrap();
        let e = export(&s, "k", &out, &Options::default())
            .await
            .unwrap_err();
        assert!(e.to_string().contains(&out.display().to_string()), "{e}");
    });
}

#[test]
fn csv_fields_are_quoted_only_when_they_must_be() {
    assert_eq!(csv_field("plain"), "plain");
    assert!(matches!(csv_field("plain"), std::borrow::Cow::Borrowed(_)));
    assert_eq!(csv_field("a,b"), "\"a,b\"");
    assert_eq!(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
    assert_eq!(csv_field("two\nlines"), "\"two\nlines\"");
    assert_eq!(csv_field("cr\r"), "\"cr\r\"");
}

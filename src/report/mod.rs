//! `sweep report`: the paper's collapse curves from a campaign's stored results, averaged over
//! seeds, as figures (SVG, PNG), the CSV of what each plots, and one self-contained `index.html`
//! with the exponents per parameter point and the provenance.
//!
//! - [`load`] reads a campaign's rows from the store into an [`Input`] (the only SQL-facing part);
//! - [`data`] indexes them (samples by job, fits by name, [`points`] over seeds);
//! - [`figures`] builds every [`Figure`] of the paper, [`trends`] the exponents against each
//!   swept parameter, and [`table`] the exponent table (pure);
//! - [`figure`] draws one figure to SVG and PNG, [`picture`] one frame of the gas, [`html`] the
//!   page;
//! - [`write`] puts it all into a folder (the only part that touches files), and [`build`] does
//!   the whole report from a store.

pub mod curves;
mod data;
pub mod figure;
mod figures;
#[cfg(test)]
mod fixtures;
mod html;
mod load;
pub mod picture;
mod points;
mod table;
mod trends;
mod write;

pub use figure::{Axis, Figure, Heat, Marker, Scale, Series, Style};
pub use load::{DISTRIBUTIONS, FRAMES_PER_POINT, Input, load};
pub use points::{Point, points};
pub use table::{ExponentRow, Stat};
pub use write::{Written, write};

use crate::store::{JobState, StoredFit};
use data::Data;
use figures::Figures;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// Every figure of a report of `input`, in page order (pure: nothing drawn or written).
pub fn figures(input: &Input) -> Vec<Figure> {
    figures::figures_of(&data::Data::new(input))
}

/// What can stop a report from being written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Store(#[from] crate::store::StoreError),
    #[error("cannot write {}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot draw {figure}: {source}")]
    Draw {
        figure: String,
        #[source]
        source: figure::DrawError,
    },
    #[error("the report's drawing task failed: {0}")]
    Task(#[from] tokio::task::JoinError),
    #[error("job {job}: its stored frame cannot be read: {message}")]
    Frame { job: String, message: String },
}

impl ReportError {
    fn io(path: &Path, source: std::io::Error) -> ReportError {
        ReportError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// What [`build`] wrote and how long it took.
#[derive(Debug)]
pub struct Built {
    pub written: Written,
    /// Finished jobs in the report.
    pub done: usize,
    pub read_seconds: f64,
    pub total_seconds: f64,
    /// `out/index.html`.
    pub index: PathBuf,
    /// Frames left out because they failed their checksum.
    pub damaged: Vec<crate::store::Damage>,
}

/// Finished jobs whose rows are read together: the report holds the rows of about this many
/// jobs at a time (two chunks: one read while the other is gathered into the figures).
const CHUNK_JOBS: usize = 256;

/// A point of at most this many finished jobs is read whole and its values kept, so that its
/// figures are what they always were to the bit; a point of more is read [`CHUNK_JOBS`] jobs
/// at a time and folded in one pass ([`curves::Tally`]), so that the report's memory does not
/// grow with the seeds of a point.
const WHOLE_POINT_JOBS: usize = 1024;

/// What one read of rows covers.
#[derive(Clone, Debug, PartialEq)]
enum Piece {
    /// Consecutive whole points (indices into the campaign's points).
    Points(std::ops::Range<usize>),
    /// A run of one point's finished jobs (indices into its `done`).
    Part {
        point: usize,
        jobs: std::ops::Range<usize>,
    },
}

/// The reads of a report, in plan order: consecutive whole points of about `chunk_jobs`
/// finished jobs each (every point of at most `whole_point_jobs` finished jobs is in one,
/// finished jobs or not), and each point of more in parts of `chunk_jobs` of its jobs.
fn chunks(points: &[Point], chunk_jobs: usize, whole_point_jobs: usize) -> Vec<Piece> {
    let chunk_jobs = chunk_jobs.max(1);
    let mut out = vec![];
    let (mut start, mut jobs) = (0, 0);
    for (k, p) in points.iter().enumerate() {
        if p.done.len() > whole_point_jobs {
            if start < k {
                out.push(Piece::Points(start..k));
            }
            let n = p.done.len();
            for lo in (0..n).step_by(chunk_jobs) {
                out.push(Piece::Part {
                    point: k,
                    jobs: lo..(lo + chunk_jobs).min(n),
                });
            }
            (start, jobs) = (k + 1, 0);
            continue;
        }
        jobs += p.done.len();
        if jobs >= chunk_jobs {
            out.push(Piece::Points(start..k + 1));
            (start, jobs) = (k + 1, 0);
        }
    }
    if start < points.len() {
        out.push(Piece::Points(start..points.len()));
    }
    out
}

/// The fits of `jobs` among `fits` sorted by job.
fn fits_of<'a>(fits: &'a [StoredFit], jobs: &'a [String]) -> impl Iterator<Item = &'a StoredFit> {
    jobs.iter().flat_map(move |j| {
        let lo = fits.partition_point(|f| f.job_id.as_str() < j.as_str());
        fits[lo..].iter().take_while(move |f| f.job_id == *j)
    })
}

/// The whole report of `campaign` from an open store into the folder `out`. The rows are read
/// a chunk of points at a time and gathered into the figures as they come, so that what the
/// report holds grows with its points, not with its jobs' rows.
pub async fn build(
    store: &crate::store::Store,
    campaign: &str,
    out: &Path,
) -> Result<Built, ReportError> {
    build_in_chunks(store, campaign, out, CHUNK_JOBS, WHOLE_POINT_JOBS).await
}

/// [`build`], reading the rows of about `chunk_jobs` finished jobs at a time, and points of
/// more than `whole_point_jobs` in parts.
async fn build_in_chunks(
    store: &crate::store::Store,
    campaign: &str,
    out: &Path,
    chunk_jobs: usize,
    whole_point_jobs: usize,
) -> Result<Built, ReportError> {
    let t = Instant::now();
    let mut head = load::head(store, campaign).await?;
    head.fits
        .sort_by(|a, b| a.job_id.as_str().cmp(b.job_id.as_str()));
    let head = Arc::new(head);
    let mut read_seconds = t.elapsed().as_secs_f64();
    let all = Arc::new(points(&head.jobs));
    let mut gathering: Option<tokio::task::JoinHandle<Figures>> = None;
    let mut figures = Some(Figures::new());
    // The mass map is drawn of the first finished point: its reads take every mass.
    let first = all.iter().position(|p| !p.done.is_empty());
    for piece in chunks(&all, chunk_jobs, whole_point_jobs) {
        let (all_masses, jobs): (bool, Vec<String>) = match &piece {
            Piece::Points(r) => (
                first.is_some_and(|f| r.contains(&f)),
                all[r.clone()]
                    .iter()
                    .flat_map(|p| p.done.iter().cloned())
                    .collect(),
            ),
            Piece::Part { point, jobs } => (
                first == Some(*point),
                all[*point].done[jobs.clone()].to_vec(),
            ),
        };
        let r = Instant::now();
        let rows = load::rows(store, campaign, &jobs, all_masses).await?;
        read_seconds += r.elapsed().as_secs_f64();
        if let Some(g) = gathering.take() {
            figures = Some(g.await?);
        }
        let (mut figs, head, all) = (figures.take().unwrap(), head.clone(), all.clone());
        gathering = Some(tokio::task::spawn_blocking(move || {
            match piece {
                Piece::Points(r) => {
                    let fits = fits_of(&head.fits, &jobs);
                    let d = Data::of(
                        &head,
                        fits,
                        &rows.samples,
                        &rows.distributions,
                        all[r].to_vec(),
                    );
                    figs.add(&d);
                }
                Piece::Part { point, jobs: run } => {
                    let p = &all[point];
                    let last = run.end == p.done.len();
                    // The point's last part sees the fits of all its jobs, for their means.
                    let of = if last { &p.done[..] } else { &jobs[..] };
                    let fits = fits_of(&head.fits, of);
                    let d = Data::of(&head, fits, &rows.samples, &rows.distributions, vec![]);
                    figs.add_part(&d, p, &jobs, last);
                }
            }
            figs
        }));
    }
    if let Some(g) = gathering.take() {
        figures = Some(g.await?);
    }
    let figures = figures.unwrap();
    let done = head
        .jobs
        .iter()
        .filter(|j| j.state == JobState::Done)
        .count();
    let damaged = head.damaged.clone();
    let dir = out.to_path_buf();
    let written = tokio::task::spawn_blocking(move || {
        let none = Default::default();
        let all = Arc::unwrap_or_clone(all);
        let d = Data::of(&head, head.fits.iter(), &[], &none, all);
        let figs = figures.finish(&d);
        write::write_figures(&head, &d.points, figs, &table::table_of(&d), &dir)
    })
    .await??;
    Ok(Built {
        written,
        done,
        read_seconds,
        total_seconds: t.elapsed().as_secs_f64(),
        index: out.join("index.html"),
        damaged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::tests::{on_a_new_store, plan_jobs, row};
    use crate::store::{JobRow, Store, SyntheticShape};

    /// Campaign "k": a point of `seeds` seeds at each N of `ns`, planned and filled with
    /// synthetic results.
    async fn synthetic_points(s: &Store, ns: &[u32], seeds: u64) {
        let jobs: Vec<JobRow> = ns
            .iter()
            .flat_map(|&n| {
                (1..=seeds).map(move |seed| JobRow {
                    seed,
                    ..row(&format!("j{n}-{seed}"), n)
                })
            })
            .collect();
        plan_jobs(s, &jobs).await;
        s.fill_synthetic("k", &SyntheticShape::default())
            .await
            .unwrap();
    }

    /// The files of a report folder with one of the extensions `ext`, by name.
    fn report_files(d: &Path, ext: &[&str]) -> Vec<(String, Vec<u8>)> {
        let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| ext.iter().any(|e| x == *e)))
            .map(|p| {
                let name = p.file_name().unwrap().to_string_lossy().to_string();
                (name, std::fs::read(&p).unwrap())
            })
            .collect();
        v.sort();
        v
    }

    /// The report read a few points at a time is the report read at once, file by file: three
    /// points of three seeds, one job's last coordination histogram removed, in chunks of one
    /// job (a point each), two, four and all.
    #[test]
    fn a_report_read_in_chunks_is_the_report_read_at_once() {
        on_a_new_store(|s, _| async move {
            synthetic_points(&s, &[100, 200, 300], 3).await;
            let removed = sqlx::query(
                "DELETE FROM distributions WHERE job_id = 'j200-2' AND kind = 'coordination'
                 AND idx = (SELECT MAX(idx) FROM samples WHERE job_id = 'j200-2')",
            )
            .execute(s.pool())
            .await
            .unwrap();
            assert_eq!(removed.rows_affected(), 1);
            let dir = tempfile::tempdir().unwrap();
            let once = dir.path().join("once");
            let input = load(&s, "k").await.unwrap();
            write(&input, &once).unwrap();
            let files = |d: &Path| report_files(d, &["csv", "svg"]);
            let expected = files(&once);
            assert!(expected.len() > 30, "{} files", expected.len());
            let histogram = expected
                .iter()
                .find(|(n, _)| n == "coordination_histogram.csv")
                .unwrap();
            assert!(histogram.1.len() > 100, "the histogram has rows");
            for chunk in [1, 2, 4, 1000] {
                let out = dir.path().join(format!("chunk{chunk}"));
                let built = build_in_chunks(&s, "k", &out, chunk, WHOLE_POINT_JOBS)
                    .await
                    .unwrap();
                assert_eq!(built.done, 9);
                let got = files(&out);
                assert_eq!(got.len(), expected.len(), "chunks of {chunk}");
                for (a, b) in expected.iter().zip(&got) {
                    assert!(a == b, "chunks of {chunk}: {} differs", a.0);
                }
            }
        });
    }

    /// A point of more seeds than are read whole is folded in one pass, a few jobs at a time:
    /// its figures' values are those of the report read at once to rounding (the same rows,
    /// the same lines, every number within 1e-9 of the other), in parts of one job, two, and
    /// the whole point.
    #[test]
    fn a_point_of_many_seeds_folded_in_parts_draws_the_figures_read_at_once() {
        on_a_new_store(|s, _| async move {
            synthetic_points(&s, &[100, 200], 5).await;
            let dir = tempfile::tempdir().unwrap();
            let once = dir.path().join("once");
            write(&load(&s, "k").await.unwrap(), &once).unwrap();
            let csvs = |d: &Path| -> Vec<(String, String)> {
                report_files(d, &["csv"])
                    .into_iter()
                    .map(|(n, b)| (n, String::from_utf8(b).unwrap()))
                    .collect()
            };
            let expected = csvs(&once);
            assert!(expected.len() > 15, "{} files", expected.len());
            let close = |a: &str, b: &str| match (a.parse::<f64>(), b.parse::<f64>()) {
                (Ok(x), Ok(y)) => x == y || (x - y).abs() <= 1e-9 * x.abs().max(y.abs()),
                _ => a == b,
            };
            for part in [1, 2, 5] {
                let out = dir.path().join(format!("part{part}"));
                let built = build_in_chunks(&s, "k", &out, part, 4).await.unwrap();
                assert_eq!(built.done, 10);
                let got = csvs(&out);
                assert_eq!(got.len(), expected.len(), "parts of {part}");
                let mut numbers = 0;
                for ((name, a), (_, b)) in expected.iter().zip(&got) {
                    let (la, lb): (Vec<&str>, Vec<&str>) =
                        (a.lines().collect(), b.lines().collect());
                    assert_eq!(la.len(), lb.len(), "parts of {part}: {name}");
                    for (x, y) in la.iter().zip(&lb) {
                        let (fx, fy): (Vec<&str>, Vec<&str>) =
                            (x.split(',').collect(), y.split(',').collect());
                        assert_eq!(fx.len(), fy.len(), "parts of {part}: {name}: {x} / {y}");
                        for (u, v) in fx.iter().zip(&fy) {
                            assert!(close(u, v), "parts of {part}: {name}: {x} / {y}");
                            numbers += u.parse::<f64>().is_ok() as usize;
                        }
                    }
                }
                assert!(numbers > 1000, "{numbers} numbers compared");
            }
        });
    }

    /// Each point's frames are those of its first finished job that has any: found when that
    /// job is the first, the fourth among seven (asked with the next in one query), or not at
    /// all, and never a later job's while an earlier one has frames.
    #[test]
    fn a_point_draws_the_frames_of_its_first_job_that_has_some() {
        on_a_new_store(|s, _| async move {
            synthetic_points(&s, &[100, 200, 300], 7).await;
            let pts = points(&s.campaign_jobs("k").await.unwrap());
            let done = |n: usize| pts[n].done.clone();
            // Point 0: its first job; point 1: its fourth and sixth (the fourth is drawn);
            // point 2: none.
            let with = [done(0)[0].clone(), done(1)[3].clone(), done(1)[5].clone()];
            for job in &with {
                sqlx::query(
                    "INSERT INTO snapshots (job_id, idx, t, n, frame, crc32c)
                     SELECT job_id, idx, t, 1, x'00', NULL FROM samples WHERE job_id = ?1
                     AND idx >= 0",
                )
                .bind(job)
                .execute(s.pool())
                .await
                .unwrap();
            }
            let head = load::head(&s, "k").await.unwrap();
            let mut drawn: Vec<&str> = head.frames.iter().map(|f| f.0.as_str()).collect();
            drawn.dedup();
            assert_eq!(drawn, [with[0].as_str(), with[1].as_str()]);
            assert_eq!(head.frames.len(), 2 * FRAMES_PER_POINT);
        })
    }

    /// Points are cut into chunks of at least the given number of finished jobs, in order,
    /// never splitting a point and leaving none out.
    #[test]
    fn chunks_hold_whole_points_in_order() {
        use crate::report::fixtures::job;
        let mut jobs = vec![];
        for (k, n) in [3, 1, 0, 2, 5].into_iter().enumerate() {
            for seed in 0..n.max(1) {
                let mut j = job(&format!("{k}-{seed}"));
                j.n = 100 + k as i64;
                if n == 0 {
                    j.state = JobState::Pending;
                }
                jobs.push(j);
            }
        }
        let pts = points(&jobs);
        let sizes = |c: usize| -> Vec<Vec<usize>> {
            chunks(&pts, c, 100)
                .iter()
                .map(|ch| match ch {
                    Piece::Points(r) => pts[r.clone()].iter().map(|p| p.done.len()).collect(),
                    Piece::Part { .. } => panic!("no point has more than 100 jobs"),
                })
                .collect()
        };
        assert_eq!(sizes(1), [vec![3], vec![1], vec![0, 2], vec![5]]);
        assert_eq!(sizes(4), [vec![3, 1], vec![0, 2, 5]]);
        assert_eq!(sizes(100), [vec![3, 1, 0, 2, 5]]);
        // Points of more than 2 jobs come in parts of the chunk's size, between the others.
        use Piece::{Part, Points};
        assert_eq!(
            chunks(&pts, 2, 2),
            [
                Part {
                    point: 0,
                    jobs: 0..2
                },
                Part {
                    point: 0,
                    jobs: 2..3
                },
                Points(1..4),
                Part {
                    point: 4,
                    jobs: 0..2
                },
                Part {
                    point: 4,
                    jobs: 2..4
                },
                Part {
                    point: 4,
                    jobs: 4..5
                },
            ]
        );
        assert_eq!(chunks(&pts, 100, 2).len(), 3);
    }
}

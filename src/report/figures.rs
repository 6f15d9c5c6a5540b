//! The figures of the report, each built from the indexed input (pure: series, bands,
//! reference lines, a heat map). To add one: a function here returning a [`Figure`], listed in
//! [`figures_of`]; the page, PNG, SVG and CSV follow.

use super::curves::{Averages, log_bin, log_bin_centre};
use super::data::Data;
use super::figure::{Axis, Figure, Heat, Series, Style};
use super::points::Point;
use crate::analysis::fit::late_law_temperature;
use crate::analysis::schedule::SAME_TIME;
use crate::store::{JobState, SampleRow};
use std::collections::{BTreeMap, HashMap};

fn series_with_band(
    label: &str,
    rows: &[(f64, f64, Option<f64>)],
    style: Style,
    color: usize,
) -> Series {
    Series {
        band: rows
            .iter()
            .filter_map(|&(x, y, se)| se.map(|s| (x, y - s, y + s)))
            .collect(),
        ..Series::new(
            label,
            rows.iter().map(|&(x, y, _)| (x, y)).collect(),
            style,
            color,
        )
    }
}

/// Raw points drawn behind their means: at most this many per parameter point.
const RAW_CAP: usize = 2000;

/// Every k-th of `pts`, so that at most [`RAW_CAP`] are left (the same ones on every run).
fn thin_out(pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    let k = pts.len().div_ceil(RAW_CAP).max(1);
    pts.into_iter().step_by(k).collect()
}

/// A point's raw values as they come in. Kept whole, they are thinned out at the end as they
/// always were; folded (a point of many seeds), every `stride`-th is kept, and the stride
/// doubles whenever twice [`RAW_CAP`] are held, so that what is held stays bounded.
#[derive(Clone, Debug)]
struct Raw {
    keep: bool,
    pts: Vec<(f64, f64)>,
    stride: usize,
    seen: usize,
}

impl Raw {
    fn new(keep: bool) -> Raw {
        Raw {
            keep,
            pts: vec![],
            stride: 1,
            seen: 0,
        }
    }

    fn push(&mut self, q: (f64, f64)) {
        if self.keep {
            self.pts.push(q);
            return;
        }
        if self.seen % self.stride == 0 {
            self.pts.push(q);
            if self.pts.len() >= 2 * RAW_CAP {
                self.pts = self.pts.iter().copied().step_by(2).collect();
                self.stride *= 2;
            }
        }
        self.seen += 1;
    }

    /// At most [`RAW_CAP`] of the values, spread evenly over them.
    fn finish(self) -> Vec<(f64, f64)> {
        thin_out(self.pts)
    }
}

/// Raw values of a point, pale behind the means, out of the legend.
fn faint(label: &str, pts: Vec<(f64, f64)>, p: &Point) -> Series {
    Series {
        faint: true,
        marker: super::trends::marker(&p.film),
        ..Series::new(format!("{label} (raw)"), pts, Style::Points, p.color)
    }
}

/// Takes in one raw value of a binned figure: the raw values, and the log bins of positive x.
fn bin_raw(fold: &mut Fold, q: (f64, f64)) {
    fold.raw.push(q);
    if q.0 > 0.0 {
        fold.bins.push(log_bin(q.0), q.0, q.1);
    }
}

/// Log-binned means of (x, y) with the standard error of each bin's mean (bins of three values
/// or more), drawn as the point's line, over the raw values (thinned out) drawn faint: what
/// [`bin_raw`] took in.
fn binned_with_raw(label: &str, fold: Fold, p: &Point) -> [Series; 2] {
    let rows = fold.bins.rows_of(3);
    [
        faint(label, fold.raw.finish(), p),
        series_with_band(label, &rows, p.style(), p.color),
    ]
}

/// A reference power law y = a x^slope through (x0, y0), over [x_lo, x_hi].
fn slope_line(label: &str, slope: f64, x0: f64, y0: f64, x_lo: f64, x_hi: f64) -> Series {
    let pts = (0..=20)
        .map(|k| {
            let x = x_lo * (x_hi / x_lo).powf(k as f64 / 20.0);
            (x, y0 * (x / x0).powf(slope))
        })
        .collect();
    Series::new(label, pts, Style::Reference, 0)
}

/// What a figure gathers as the points come in, one after another in plan order: its series,
/// the first point's anchor of a reference line, the films seen, a heat map's cells.
#[derive(Default)]
pub(super) struct Acc {
    series: Vec<Series>,
    anchor: Option<[f64; 4]>,
    films: std::collections::HashSet<String>,
    heat: Option<(Vec<Cell>, String)>,
}

/// A heat map's cell: (x_lo, x_hi, y_lo, y_hi, value).
type Cell = (f64, f64, f64, f64, f64);

/// What a figure gathers of one point as its finished jobs come in: means by key (a sample,
/// a layer, a box size; one set per part of the energy partition), log bins and raw values,
/// and the mass map's sums. Each keeps its values for a point of few seeds, or folds them in
/// one pass for a point of many ([`super::curves::Tally`]).
#[derive(Clone, Debug)]
pub(super) struct Fold {
    avg: [Averages<i64>; 3],
    bins: Averages<i32>,
    raw: Raw,
    /// The mass map: (idx, bin) -> N_m summed over seeds, t/t0 of each idx, the seeds that
    /// reached it.
    sum: BTreeMap<(i64, i32), f64>,
    times: BTreeMap<i64, f64>,
    reached: BTreeMap<i64, usize>,
}

impl Fold {
    pub(super) fn new(keep: bool) -> Fold {
        Fold {
            avg: std::array::from_fn(|_| Averages::new(keep)),
            bins: Averages::new(keep),
            raw: Raw::new(keep),
            sum: BTreeMap::new(),
            times: BTreeMap::new(),
            reached: BTreeMap::new(),
        }
    }
}

/// In which order a figure takes in a point's jobs: their plan order (what the samples are
/// averaged in), or their ids' (the store's order of the distributions).
#[derive(Clone, Copy, PartialEq, Debug)]
enum Order {
    Plan,
    Id,
}

/// A figure built point by point and, within a point, job by job: `job` takes in one finished
/// job's rows (in the data) into the point's fold, `point` turns the fold into the point's
/// series once its last job is in, `finish` makes the figure once every point is in. Both see
/// the figure's gathering so far, to skip a point the figure will not draw. A figure is the
/// same whether its points come in all at once or a few at a time, and whether a point's jobs
/// come at once or a few at a time.
pub(super) struct Plot {
    order: Order,
    job: fn(&Data, &Point, &str, &Acc, &mut Fold),
    point: fn(&Data, &Point, Fold, &mut Acc),
    finish: fn(Acc) -> Figure,
}

/// A run of a point's finished jobs in each order a figure takes them in, sorted once for
/// every figure.
struct Run<'a> {
    plan: Vec<&'a String>,
    by_id: Vec<&'a String>,
}

impl<'a> Run<'a> {
    /// `plan`, a run of a point's finished jobs in plan order.
    fn new(plan: &'a [String]) -> Run<'a> {
        let plan: Vec<&String> = plan.iter().collect();
        let mut by_id = plan.clone();
        by_id.sort();
        Run { plan, by_id }
    }
}

impl Plot {
    /// Takes the jobs of `run` (finished jobs of `p`) into `fold`, in the plot's order.
    fn take(&self, d: &Data, p: &Point, run: &Run, acc: &Acc, fold: &mut Fold) {
        let jobs = match self.order {
            Order::Plan => &run.plan,
            Order::Id => &run.by_id,
        };
        for j in jobs {
            (self.job)(d, p, j, acc, fold);
        }
    }

    /// Every job of a point whose rows are all in `d` (`run`: all of them), kept, into the
    /// figure.
    fn whole_point(&self, d: &Data, p: &Point, run: &Run, acc: &mut Acc) {
        let mut fold = Fold::new(true);
        self.take(d, p, run, acc, &mut fold);
        (self.point)(d, p, fold, acc);
    }
}

/// A plot over every point of `d` at once.
#[cfg(test)]
fn whole(plot: &Plot, d: &Data) -> Figure {
    let mut acc = Acc::default();
    for p in &d.points {
        plot.whole_point(d, p, &Run::new(&p.done), &mut acc);
    }
    (plot.finish)(acc)
}

/// Takes a per-sample quantity of job `j` into the fold's first means, by sample index: its
/// mean over a point's seeds at each sample.
fn by_sample(d: &Data, j: &str, fold: &mut Fold, f: impl Fn(&SampleRow) -> f64) {
    for s in d.samples(j) {
        fold.avg[0].push(s.idx, s.t_over_t0, f(s));
    }
}

const COOLING: Plot = Plot {
    order: Order::Plan,
    job: |d, p, j, _, fold| by_sample(d, j, fold, |s| s.temperature / p.temperature0),
    point: |_, p, fold, acc| {
        let rows = fold.avg[0].rows();
        acc.series
            .push(series_with_band(&p.label, &rows, p.style(), p.color));
    },
    finish: |acc| {
        let mut series = acc.series;
        let closed: Vec<(f64, f64)> = (0..=60)
            .map(|k| {
                let x = 0.01 * 99f64.powf(k as f64 / 60.0);
                (x, (1.0 - x).powi(2))
            })
            .collect();
        series.push(Series::new("T0 (1 - t/t0)^2", closed, Style::Reference, 0));
        Figure {
            name: "cooling".into(),
            title: "Cooling: T/T0 against t/t0".into(),
            caption: "Mean over seeds (bands: standard error) of every parameter point, with the closed form \
                      T0 (1 - t/t0)^2 (t0 = t0_theory). Up to t0 all curves should collapse onto it."
                .into(),
            x: Axis::log("t / t0"),
            y: Axis::log("T / T0"),
            series,
            heat: None,
            footer: String::new(),
        }
    },
};

const COOLING_FILMS: Plot = Plot {
    order: Order::Plan,
    job: |d, p, j, _, fold| by_sample(d, j, fold, |s| s.temperature / p.temperature0),
    point: |_, p, fold, acc| {
        let rows: Vec<_> = fold.avg[0]
            .rows()
            .into_iter()
            .filter(|r| r.0 <= 2.0)
            .collect();
        acc.series
            .push(series_with_band(&p.label, &rows, p.style(), p.color));
    },
    finish: |acc| {
        let mut series = acc.series;
        let closed = (0..=40)
            .map(|k| k as f64 / 40.0)
            .map(|x| (x, (1.0 - x).powi(2).max(1e-6)))
            .collect();
        series.push(Series::new("T0 (1 - t/t0)^2", closed, Style::Reference, 0));
        Figure {
            name: "cooling_films".into(),
            title: "Thick against thin film around t0".into(),
            caption: "T/T0 on a linear time axis up to 2 t0: thin film solid, thick film dashed, one colour per \
                      (phi, N, d_c). The thick film cools slightly slower than the closed form (MODEL.md: 2.5 to 4 %)."
                .into(),
            x: Axis::lin("t / t0"),
            y: Axis::log("T / T0"),
            series,
            heat: None,
            footer: String::new(),
        }
    },
};

/// T(t) of the late law from (t1, T1) on a log-spaced grid up to t2 (the closed form the fit
/// uses, [`crate::analysis::fit::late_law_temperature`]).
fn late_law(gamma: f64, t1: f64, temp1: f64, t2: f64) -> Vec<(f64, f64)> {
    let steps = 400;
    (0..=steps)
        .map(|k| {
            let t = t1 * (t2 / t1).powf(k as f64 / steps as f64);
            (t, late_law_temperature(temp1, gamma, t - t1))
        })
        .collect()
}

const LATE_COOLING: Plot = Plot {
    order: Order::Plan,
    job: |d, _, j, _, fold| {
        for s in d.samples(j).iter().filter(|s| s.temperature < 2.0) {
            fold.avg[0].push(s.idx, s.t, s.temperature);
        }
    },
    point: |d, p, fold, acc| {
        let rows = fold.avg[0].rows();
        if rows.is_empty() {
            return;
        }
        acc.series
            .push(series_with_band(&p.label, &rows, p.style(), p.color));
        // From where the fits' windows start (the earliest over seeds): the first sample with
        // T <= gamma_max_temperature, or t_c with `gamma_from_t_c`.
        let from = p
            .done
            .iter()
            .filter_map(|j| d.fits.get(&(j.as_str(), "gamma")).and_then(|f| f.window_lo))
            .reduce(f64::min);
        let first = match from {
            Some(t1) => rows.iter().find(|r| r.0 >= t1 * (1.0 - 1e-12)),
            None => rows.iter().find(|r| r.1 <= 0.5),
        };
        if let (Some((g, _, _)), Some(first)) = (d.fit_mean(p, "gamma"), first) {
            let last = rows.last().unwrap().0;
            if last > first.0 {
                acc.series.push(Series::new(
                    format!("gamma fit, {}: gamma = {g:.3}", p.film),
                    late_law(g, first.0, first.1, last),
                    Style::Reference,
                    p.color,
                ));
            }
        }
    },
    finish: |acc| {
        Figure {
        name: "late_cooling".into(),
        title: "Late cooling: T against t with the gamma fit".into(),
        caption: "T below 2 dE against time (units of the model), mean over seeds; black dashed: \
                  dT/dt = -gamma exp(-dE/T) integrated with the mean fitted gamma from the start of the fit's window \
                  (the first sample with T <= 0.5 by default, t_c with gamma_from_t_c)."
            .into(),
        x: Axis::log("t"),
        y: Axis::log("T / dE"),
        series: acc.series,
        heat: None,
        footer: String::new(),
    }
    },
};

/// The parts of the energy partition: (name, temperature of the part, its degrees of freedom).
type Part = (&'static str, fn(&SampleRow) -> f64, fn(&SampleRow) -> f64);
const PARTS: [Part; 3] = [
    ("trans", |s| s.t_trans, |s| s.f_trans as f64),
    ("rot", |s| s.t_rot, |s| s.f_rot as f64),
    ("int", |s| s.t_int, |s| s.f_int as f64),
];

/// Takes job `j` into the energy partition (`dof` false: each part's temperature) or its
/// degrees of freedom, one set of means per part, for the first finished point of each film.
fn partition_job(d: &Data, p: &Point, j: &str, acc: &Acc, fold: &mut Fold, dof: bool) {
    if acc.films.contains(&p.film) {
        return;
    }
    let n = p.n as f64;
    for s in d.samples(j) {
        for (k, (_, temp, f)) in PARTS.iter().enumerate() {
            let y = if dof {
                f(s) / (3.0 * n)
            } else {
                temp(s) / p.temperature0
            };
            fold.avg[k].push(s.idx, s.t_over_t0, y);
        }
    }
}

/// The partition's series of the first finished point of each film.
fn partition_point(p: &Point, fold: Fold, acc: &mut Acc) {
    if p.done.is_empty() || !acc.films.insert(p.film.clone()) {
        return;
    }
    let style = p.style();
    for (k, (name, _, _)) in PARTS.iter().enumerate() {
        acc.series.push(series_with_band(
            &format!("{name}, {}", p.label),
            &fold.avg[k].rows(),
            style,
            k,
        ));
    }
}

const ENERGY_PARTITION: Plot = Plot {
    order: Order::Plan,
    job: |d, p, j, acc, fold| partition_job(d, p, j, acc, fold, false),
    point: |_, p, fold, acc| partition_point(p, fold, acc),
    finish: |acc| {
        Figure {
        name: "energy_partition".into(),
        title: "Energy partition: T_trans, T_rot, T_int".into(),
        caption: "Temperatures of cluster translation, rotation and internal motion over T0, the first point \
                  of each film (solid thin, dashed thick), mean over seeds."
            .into(),
        x: Axis::log("t / t0"),
        y: Axis::log("T_part / T0"),
        series: acc.series,
        heat: None,
        footer: String::new(),
    }
    },
};

const DEGREES_OF_FREEDOM: Plot = Plot {
    order: Order::Plan,
    job: |d, p, j, acc, fold| partition_job(d, p, j, acc, fold, true),
    point: |_, p, fold, acc| partition_point(p, fold, acc),
    finish: |acc| {
        Figure {
        name: "degrees_of_freedom".into(),
        title: "Degrees of freedom of the energy partition".into(),
        caption: "Fractions f/(3N) of translational (3 per cluster), rotational (2 per dimer, 3 per larger \
                  cluster) and internal degrees of freedom, the first point of each film, mean over seeds."
            .into(),
        x: Axis::log("t / t0"),
        y: Axis::lin("f / 3N"),
        series: acc.series,
        heat: None,
        footer: String::new(),
    }
    },
};

fn parse<T: serde::de::DeserializeOwned>(s: &str) -> Option<T> {
    serde_json::from_str(s).ok()
}

/// N_m(t) of the first finished point.
const MASS_MAP: Plot = Plot {
    order: Order::Plan,
    job: |d, _, j, acc, fold| {
        if acc.heat.is_some() {
            return;
        }
        // (idx, bin) -> sum of N_m over seeds (whole counts: exact in any order); t/t0 of each
        // idx, and the seeds that reached it (a job ended by its stopping rule has fewer
        // samples than its siblings).
        for s in d.samples(j) {
            fold.times.insert(s.idx, s.t_over_t0);
            *fold.reached.entry(s.idx).or_default() += 1;
        }
        for (idx, data) in d.dists_of_job("mass", j) {
            for (m, count) in parse::<Vec<(u32, u32)>>(data).unwrap_or_default() {
                *fold.sum.entry((*idx, log_bin(m as f64))).or_default() += count as f64;
            }
        }
    },
    point: |_, p, fold, acc| {
        if acc.heat.is_some() || p.done.is_empty() {
            return;
        }
        let mut cells = vec![];
        let Fold {
            sum,
            times,
            reached,
            ..
        } = fold;
        let t: Vec<(i64, f64)> = times.into_iter().collect();
        for (k, &(idx, tt)) in t.iter().enumerate() {
            let lo = if k > 0 {
                (t[k - 1].1 * tt).sqrt()
            } else {
                tt / 1.05
            };
            let hi = if k + 1 < t.len() {
                (t[k + 1].1 * tt).sqrt()
            } else {
                tt * 1.05
            };
            let seeds = reached[&idx] as f64;
            for (&(_, b), &v) in sum.range((idx, i32::MIN)..=(idx, i32::MAX)) {
                let (m0, m1) = (2f64.powf(b as f64 / 2.0), 2f64.powf((b + 1) as f64 / 2.0));
                cells.push((lo, hi, m0, m1, v / seeds));
            }
        }
        let caption = format!(
            "Clusters per mass bin (bins a factor sqrt 2 wide), mean over the {} seeds of {} (at each time, over the seeds that reached it); colour: log10 of the count.",
            p.done.len(),
            p.label
        );
        acc.heat = Some((cells, caption));
    },
    finish: |acc| {
        let (cells, caption) = acc
            .heat
            .unwrap_or_else(|| (vec![], "No finished job yet.".to_string()));
        Figure {
            name: "mass_map".into(),
            title: "Mass distribution N_m(t)".into(),
            caption,
            x: Axis::log("t / t0"),
            y: Axis::log("cluster mass m"),
            series: vec![],
            heat: Some(Heat {
                cells,
                value_label: "clusters in bin".into(),
            }),
            footer: String::new(),
        }
    },
};

/// The series of `acc` and a reference power law of `slope` from the anchor's first row over
/// its x range (at least a factor 2).
fn with_guide(acc: Acc, label: &str, slope: f64) -> Vec<Series> {
    let mut series = acc.series;
    if let Some([x0, y0, x1, _]) = acc.anchor {
        series.push(slope_line(label, slope, x0, y0, x0, x1.max(2.0 * x0)));
    }
    series
}

/// The first point's anchor of a reference line: its first row, and its last row's x.
fn anchor_at_first_row(acc: &mut Acc, rows: &[(f64, f64, Option<f64>)]) {
    if acc.anchor.is_none()
        && let (Some(first), Some(last)) = (rows.first(), rows.last())
    {
        acc.anchor = Some([first.0, first.1, last.0, 0.0]);
    }
}

const GYRATION: Plot = Plot {
    order: Order::Id,
    job: |d, _, j, _, fold| {
        let t_c = d.fit(j, "t_c").unwrap_or(f64::INFINITY);
        let times: HashMap<i64, f64> = d.samples(j).iter().map(|s| (s.idx, s.t)).collect();
        for (idx, data) in d.dists_of_job("gyration", j) {
            if times.get(idx).is_none_or(|&t| t >= t_c) {
                continue;
            }
            for (m, rg) in parse::<Vec<(u32, f64)>>(data).unwrap_or_default() {
                fold.bins.push(log_bin(m as f64), m as f64, rg);
                fold.raw.push((m as f64, rg));
            }
        }
    },
    point: |_, p, fold, acc| {
        let rows: Vec<(f64, f64, Option<f64>)> = fold
            .bins
            .ys()
            .filter(|(_, v)| v.len() >= 3)
            .filter_map(|(&b, v)| v.mean_se().map(|(m, se)| (log_bin_centre(b), m, se)))
            .collect();
        anchor_at_first_row(acc, &rows);
        acc.series.push(faint(&p.label, fold.raw.finish(), p));
        acc.series
            .push(series_with_band(&p.label, &rows, p.style(), p.color));
    },
    finish: |acc| {
        let series = with_guide(acc, "slope 1/2 (D_f = 2)", 0.5);
        Figure {
            name: "gyration".into(),
            title: "Radius of gyration against cluster mass".into(),
            caption: format!(
                "r_g of every cluster in t0 <= t < t_c, pooled over samples and seeds: means in log bins of m a factor \
                 sqrt 2 wide with the standard error of each bin's mean as a band (bins of three clusters or more), the \
                 raw values faint behind ({RAW_CAP} at most per point, every k-th); the reference slope 1/2 is D_f = 2. \
                 Compare the paper's Fig. 13, which grows partial clusters of the largest one."
            ),
            x: Axis::log("m"),
            y: Axis::log("r_g"),
            series,
            heat: None,
            footer: String::new(),
        }
    },
};

const D_F_TIME: Plot = Plot {
    order: Order::Id,
    job: |d, p, j, _, fold| {
        for (_, data) in d.dists_of_job("d_f_by_sample", j) {
            let rows = parse::<Vec<(f64, Option<f64>, Option<f64>)>>(data).unwrap_or_default();
            // A job shared with a campaign that runs it further has rows past this campaign's
            // end: they are not this campaign's.
            for (t, v, _) in rows {
                if let Some(v) = v
                    && t / p.t0_theory <= p.t_end_t0 * (1.0 + SAME_TIME)
                {
                    let key = (t / p.t0_theory * 1e6).round() as i64;
                    fold.avg[0].push(key, t / p.t0_theory, v);
                }
            }
        }
    },
    point: |_, p, fold, acc| {
        let rows = fold.avg[0].rows();
        acc.series
            .push(series_with_band(&p.label, &rows, p.style(), p.color));
    },
    finish: |acc| {
        Figure {
        name: "d_f_time".into(),
        title: "D_f(t) from the clusters of each sample".into(),
        caption: "The gyration fit r_g ~ m^(1/D_f) on each sample alone, t0 < t < t_c, mean over seeds (paper: about 2)."
            .into(),
        x: Axis::log("t / t0"),
        y: Axis::lin("D_f"),
        series: acc.series,
        heat: None,
        footer: String::new(),
    }
    },
};

const MASS_COLLAPSE: Plot = Plot {
    order: Order::Id,
    job: |d, p, j, _, fold| {
        let mbar: HashMap<i64, (f64, f64)> = d
            .samples(j)
            .iter()
            .map(|s| (s.idx, (s.mean_mass, s.t_over_t0)))
            .collect();
        for (idx, data) in d.dists_of_job("mass", j) {
            let Some(&(mb, tt)) = mbar.get(idx) else {
                continue;
            };
            if !(tt > 1.0 && tt < 2.0) {
                continue;
            }
            for (m, count) in parse::<Vec<(u32, u32)>>(data).unwrap_or_default() {
                if m >= 2 {
                    let m = m as f64;
                    bin_raw(fold, (m / mb, count as f64 * m * m / p.n as f64));
                }
            }
        }
    },
    point: |_, p, fold, acc| acc.series.extend(binned_with_raw(&p.label, fold, p)),
    finish: |acc| Figure {
        name: "mass_collapse".into(),
        title: "Scaling of the mass distribution: N_m m^2 against m / m_bar".into(),
        caption: format!(
            "N_m m^2 / N against m / m_bar over every sample in t0 < t < 2 t0 of every seed (m = 1 left out): \
             means in log bins a factor sqrt 2 wide, with the standard error of each bin's mean as a band \
             (bins of three values or more); the raw values faint behind ({RAW_CAP} at most per point, every k-th). \
             The scaling form N_m = m^-2 f(m / m_bar) makes the points collapse onto one curve."
        ),
        x: Axis::log("m / m_bar"),
        y: Axis::log("N_m m^2 / N"),
        series: acc.series,
        heat: None,
        footer: String::new(),
    },
};

const N_CLUSTERS: Plot = Plot {
    order: Order::Plan,
    job: |d, p, j, _, fold| by_sample(d, j, fold, |s| s.n_clusters as f64 / p.n as f64),
    point: |d, p, fold, acc| {
        let Some((t_star, _, _)) = d.fit_mean(p, "t_star") else {
            return;
        };
        let rows: Vec<_> = fold.avg[0]
            .rows()
            .into_iter()
            .filter_map(|(x, y, se)| {
                let dt = x - t_star / p.t0_theory;
                (dt > 0.0 && x >= 1.0).then_some((dt, y, se))
            })
            .collect();
        anchor_at_first_row(acc, &rows);
        acc.series
            .push(series_with_band(&p.label, &rows, p.style(), p.color));
    },
    finish: |acc| {
        let series = with_guide(acc, "slope -2 (xi = 2)", -2.0);
        Figure {
            name: "n_clusters".into(),
            title: "Cluster growth: n_cl against t - t*".into(),
            caption: "Number of clusters per particle from t0 on, against (t - t*)/t0 with the point's mean fitted t*, \
                      mean over seeds; the paper's law n_cl ~ (t - t*)^-xi with xi = 2."
                .into(),
            x: Axis::log("(t - t*) / t0"),
            y: Axis::log("n_cl / N"),
            series,
            heat: None,
            footer: String::new(),
        }
    },
};

/// The rows of job `j`'s final distribution of `kind` (stored at idx < 0), each that parses.
fn final_rows<T: serde::de::DeserializeOwned>(d: &Data, j: &str, kind: &str) -> Vec<Vec<T>> {
    d.dists_of_job(kind, j)
        .iter()
        .filter(|(idx, _)| *idx < 0)
        .filter_map(|(_, data)| parse::<Vec<T>>(data))
        .collect()
}

const PARTIAL: Plot = Plot {
    order: Order::Id,
    job: |d, _, j, _, fold| {
        let rows = final_rows::<(u32, f64, f64, u32)>(d, j, "partial_clusters");
        for (layer, m, rg, _) in rows.into_iter().flatten().filter(|r| r.1 >= 2.0) {
            fold.avg[0].push(layer as i64, m, rg);
        }
    },
    point: |_, p, fold, acc| {
        let rows = fold.avg[0].rows();
        anchor_at_first_row(acc, &rows);
        acc.series
            .push(series_with_band(&p.label, &rows, p.style(), p.color));
    },
    finish: |acc| {
        let series = with_guide(acc, "slope 1/2 (D_f = 2)", 0.5);
        Figure {
            name: "partial_clusters".into(),
            title: "Partial clusters of the largest cluster".into(),
            caption: "Breadth-first growth through neighbours from 100 random members of the final largest cluster: mean \
                      mass and radius of gyration per layer, mean over seeds."
                .into(),
            x: Axis::log("m(i)"),
            y: Axis::log("r_g(i)"),
            series,
            heat: None,
            footer: String::new(),
        }
    },
};

/// Takes job `j`'s box counts in, by box size.
fn boxes_job(d: &Data, j: &str, fold: &mut Fold) {
    for v in final_rows::<(f64, u64)>(d, j, "box_counts") {
        for (k, (l, n)) in v.into_iter().enumerate() {
            fold.avg[0].push(k as i64, l, n as f64);
        }
    }
}

/// The box counts of a point, rescaled by its volume fraction with `collapse`; the anchor of the
/// guides is the first point's middle row and its range of sizes.
fn boxes_point(p: &Point, fold: Fold, acc: &mut Acc, collapse: bool) {
    let rows = fold.avg[0].rows();
    let rows: Vec<_> = if collapse {
        rows.into_iter()
            .map(|(l, n, se)| {
                (
                    l * p.phi,
                    n / (p.phi * p.phi),
                    se.map(|s| s / (p.phi * p.phi)),
                )
            })
            .collect()
    } else {
        rows
    };
    if acc.anchor.is_none() && rows.len() > 2 {
        let mid = rows[rows.len() / 2];
        acc.anchor = Some([mid.0, mid.1, rows[0].0, rows.last().unwrap().0]);
    }
    acc.series
        .push(series_with_band(&p.label, &rows, p.style(), p.color));
}

/// The box counting guides, slopes -2 and -3 through the anchor.
fn box_guides(acc: Acc) -> Vec<Series> {
    let mut series = acc.series;
    if let Some([x0, y0, lo, hi]) = acc.anchor {
        series.push(slope_line(
            "slope -2",
            -2.0,
            x0,
            y0,
            lo.max(x0 / 8.0),
            hi.min(x0 * 8.0),
        ));
        series.push(slope_line("slope -3", -3.0, x0, y0, x0, hi.min(x0 * 8.0)));
    }
    series
}

const BOX_COUNTING: Plot = Plot {
    order: Order::Id,
    job: |d, _, j, _, fold| boxes_job(d, j, fold),
    point: |_, p, fold, acc| boxes_point(p, fold, acc, false),
    finish: |acc| {
        Figure {
        name: "box_counting".into(),
        title: "Box counting of the final largest cluster".into(),
        caption: "Boxes of side L_box needed to cover the particle centres of the final largest cluster, mean over \
                  seeds; slope -D_f: about -2 on intermediate scales, -3 above the crossover L_co."
            .into(),
        x: Axis::log("L_box"),
        y: Axis::log("N_box"),
        series: box_guides(acc),
        heat: None,
        footer: String::new(),
    }
    },
};

const BOX_COLLAPSE: Plot = Plot {
    order: Order::Id,
    job: |d, _, j, _, fold| boxes_job(d, j, fold),
    point: |_, p, fold, acc| boxes_point(p, fold, acc, true),
    finish: |acc| Figure {
        name: "box_collapse".into(),
        title: "Box counting collapse: N_box phi^-2 against L_box phi".into(),
        caption: "The box counts of every point rescaled by its volume fraction.".into(),
        x: Axis::log("L_box phi"),
        y: Axis::log("N_box phi^-2"),
        series: box_guides(acc),
        heat: None,
        footer: String::new(),
    },
};

const COORDINATION: Plot = Plot {
    order: Order::Plan,
    job: |d, _, j, _, fold| by_sample(d, j, fold, |s| s.coordination),
    point: |_, p, fold, acc| {
        let rows = fold.avg[0].rows();
        acc.series
            .push(series_with_band(&p.label, &rows, p.style(), p.color));
    },
    finish: |acc| {
        Figure {
        name: "coordination".into(),
        title: "Mean coordination number against time".into(),
        caption: "Neighbours per particle (bonded pairs with relative kinetic energy below dE), mean over seeds.".into(),
        x: Axis::log("t / t0"),
        y: Axis::lin("coordination"),
        series: acc.series,
        heat: None,
        footer: String::new(),
    }
    },
};

const COORDINATION_HISTOGRAM: Plot = Plot {
    // In job order, so that the sums run in one order on every run (bit-identical CSVs).
    order: Order::Id,
    job: |d, _, j, _, fold| {
        // The job's last sample (the last read of its latest index).
        let mut last: Option<(i64, &str)> = None;
        for &(idx, data) in d.dists_of_job("coordination", j) {
            if last.is_none_or(|(l, _)| idx >= l) {
                last = Some((idx, data));
            }
        }
        let Some((_, data)) = last else {
            return;
        };
        let h: Vec<u32> = parse(data).unwrap_or_default();
        let total: f64 = h.iter().map(|&c| c as f64).sum::<f64>().max(1.0);
        for (k, c) in h.into_iter().enumerate() {
            fold.avg[0].push(k as i64, k as f64, c as f64 / total);
        }
    },
    point: |_, p, fold, acc| {
        let rows = fold.avg[0].rows();
        acc.series
            .push(series_with_band(&p.label, &rows, p.style(), p.color));
    },
    finish: |acc| Figure {
        name: "coordination_histogram".into(),
        title: "Coordination histogram at the end of the run".into(),
        caption:
            "Fraction of particles with k neighbours at each job's last sample, mean over seeds."
                .into(),
        x: Axis::lin("neighbours k"),
        y: Axis::lin("fraction of particles"),
        series: acc.series,
        heat: None,
        footer: String::new(),
    },
};

/// The asymptotic coordination per point against d_c: fits only, so it is drawn from every
/// point at once.
fn asymptotic(d: &Data) -> Figure {
    let mut by_film: BTreeMap<String, Vec<(f64, f64, Option<f64>)>> = BTreeMap::new();
    for p in &d.points {
        if let Some((m, se, _)) = d.fit_mean(p, "coordination_asymptotic") {
            by_film
                .entry(p.film.clone())
                .or_default()
                .push((p.d_c, m, se));
        }
    }
    let mut series: Vec<Series> = by_film
        .into_iter()
        .enumerate()
        .map(|(k, (film, mut rows))| {
            rows.sort_by(|a, b| a.0.total_cmp(&b.0));
            series_with_band(&format!("{film} film"), &rows, Style::Points, k)
        })
        .collect();
    let has = series.iter().any(|s| !s.points.is_empty());
    if has {
        series.push(Series::new(
            "isostatic limit 6 (thin film, d_c -> d)",
            vec![(1.0, 6.0), (1.08, 6.0)],
            Style::Reference,
            0,
        ));
    }
    Figure {
        name: "asymptotic_coordination".into(),
        title: "Asymptotic coordination against d_c".into(),
        caption: "Mean coordination at the first sample with T < 0.06 dE, per parameter point (mean over seeds); the \
                  thin film tends to 6 as d_c -> d. Empty when no job got that cold."
            .into(),
        x: Axis::lin("d_c / d"),
        y: Axis::lin("coordination"),
        series,
        heat: None,
        footer: String::new(),
    }
}

/// The figure of the paper each figure reproduces, named at the end of its caption.
const PAPER_FIGURES: [(&str, &str); 16] = [
    ("cooling", "The paper's Fig. 3 (its inset)."),
    ("cooling_films", "The paper's Fig. 4."),
    ("mass_collapse", "The paper's Fig. 11."),
    ("late_cooling", "The paper's Fig. 5."),
    ("energy_partition", "The paper's Fig. 6 (bottom)."),
    ("degrees_of_freedom", "The paper's Fig. 6 (top)."),
    ("mass_map", "The paper's Fig. 9."),
    (
        "d_f_time",
        "Not in the paper: its fit of D_f, sample by sample.",
    ),
    ("n_clusters", "The paper's Fig. 12 (inset)."),
    ("partial_clusters", "The paper's Fig. 13."),
    ("box_counting", "The paper's Fig. 15 (top)."),
    ("box_collapse", "The paper's Fig. 16."),
    (
        "coordination",
        "Compare the paper's Figs. 18 and 19, which follow the largest cluster.",
    ),
    ("coordination_histogram", "The paper's Fig. 17."),
    ("asymptotic_coordination", "The paper's Fig. 19 (right)."),
    ("trend", "Not in the paper: the sweep's own figure."),
];

/// The figures drawn from the points' rows, in page order (the asymptotic coordination, from
/// fits alone, follows them).
const PLOTS: [&Plot; 15] = [
    &COOLING,
    &COOLING_FILMS,
    &LATE_COOLING,
    &ENERGY_PARTITION,
    &DEGREES_OF_FREEDOM,
    &MASS_MAP,
    &GYRATION,
    &D_F_TIME,
    &MASS_COLLAPSE,
    &N_CLUSTERS,
    &PARTIAL,
    &BOX_COUNTING,
    &BOX_COLLAPSE,
    &COORDINATION,
    &COORDINATION_HISTOGRAM,
];

/// Every figure of a report, gathered as the points come in: [`Figures::add`] the points of
/// each chunk of rows in plan order, or [`Figures::add_part`] a point of many seeds a run of
/// its jobs at a time, then [`Figures::finish`].
pub(super) struct Figures {
    accs: Vec<Acc>,
    /// The folds of the point taken in part by part, until its last part is in.
    open: Option<Vec<Fold>>,
}

impl Figures {
    pub(super) fn new() -> Figures {
        Figures {
            accs: PLOTS.iter().map(|_| Acc::default()).collect(),
            open: None,
        }
    }

    /// Takes in every point of `d`, with all its rows, each value kept.
    pub(super) fn add(&mut self, d: &Data) {
        assert!(self.open.is_none(), "a point is taken in part by part");
        for p in &d.points {
            let run = Run::new(&p.done);
            for (plot, acc) in PLOTS.iter().zip(&mut self.accs) {
                plot.whole_point(d, p, &run, acc);
            }
        }
    }

    /// Takes in `jobs`, the next run of finished jobs of `p` in plan order, with their rows in
    /// `d`, folded in one pass (the point's first run opens its folds); `last` closes the point
    /// into the figures. What is held between runs does not grow with the point's jobs.
    pub(super) fn add_part(&mut self, d: &Data, p: &Point, jobs: &[String], last: bool) {
        let mut folds = self
            .open
            .take()
            .unwrap_or_else(|| PLOTS.iter().map(|_| Fold::new(false)).collect());
        let run = Run::new(jobs);
        for ((plot, acc), fold) in PLOTS.iter().zip(&self.accs).zip(&mut folds) {
            plot.take(d, p, &run, acc, fold);
        }
        if last {
            for ((plot, acc), fold) in PLOTS.iter().zip(&mut self.accs).zip(folds) {
                (plot.point)(d, p, fold, acc);
            }
        } else {
            self.open = Some(folds);
        }
    }

    /// Every figure of the report, in page order, each caption ending with the paper's figure
    /// it reproduces; `all` holds every point of the campaign and its fits (its rows are not
    /// read).
    pub(super) fn finish(self, all: &Data) -> Vec<Figure> {
        let mut figs: Vec<Figure> = PLOTS
            .iter()
            .zip(self.accs)
            .map(|(plot, acc)| (plot.finish)(acc))
            .collect();
        figs.push(asymptotic(all));
        figs.extend(super::trends::trend_figures(all));
        let footer = footer(all);
        for f in &mut figs {
            f.footer = footer.clone();
            let key = if f.name.starts_with("trend_") {
                "trend"
            } else {
                f.name.as_str()
            };
            if let Some((_, note)) = PAPER_FIGURES.iter().find(|(n, _)| *n == key) {
                f.caption = format!("{} {note}", f.caption);
            }
        }
        figs
    }
}

/// Every figure of the report from one data holding every point's rows.
pub(super) fn figures_of(d: &Data) -> Vec<Figure> {
    let mut figs = Figures::new();
    figs.add(d);
    figs.finish(d)
}

/// What every figure carries: the command that drew it, the build, and the date of the newest
/// result in it (the same store gives the same figure).
fn footer(d: &Data) -> String {
    let newest = d
        .input
        .jobs
        .iter()
        .filter(|j| j.state == JobState::Done)
        .filter_map(|j| j.finished_at.as_deref())
        .max()
        .map_or("no result yet".to_string(), |t| {
            format!("results to {}", &t[..t.len().min(10)])
        });
    format!(
        "sweep report --campaign {}\nsweep {}, commit {}\n{newest}",
        d.input.campaign,
        env!("CARGO_PKG_VERSION"),
        option_env!("SWEEP_GIT_COMMIT").unwrap_or("unknown"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::fixtures::*;

    /// A fold that keeps its values, holding `pts` as a binned figure takes them in.
    fn kept(pts: Vec<(f64, f64)>) -> Fold {
        let mut fold = Fold::new(true);
        for q in pts {
            bin_raw(&mut fold, q);
        }
        fold
    }

    /// Two seeds of one point, one of them stopped after its first sample: the map's second
    /// time is the mean over the one seed that reached it, not half of it. Each time is a
    /// column between the geometric midpoints to its neighbours.
    #[test]
    fn the_mass_map_averages_each_time_over_the_seeds_that_reached_it() {
        let mut input = input_of(vec![job("a"), job("b")]);
        input.samples = vec![
            ("a".into(), sample(0, 2.0)),
            ("a".into(), sample(1, 3.0)),
            ("b".into(), sample(0, 2.0)),
        ];
        input.distributions.insert(
            "mass",
            vec![
                ("a".into(), 0, "[[1, 10], [4, 2]]".into()),
                ("a".into(), 1, "[[1, 6], [4, 3]]".into()),
                ("b".into(), 0, "[[1, 20], [4, 4]]".into()),
            ],
        );
        let data = Data::new(&input);
        let heat = whole(&MASS_MAP, &data).heat.unwrap();
        let at = |t: f64, m: f64| -> f64 {
            heat.cells
                .iter()
                .find(|c| c.0 <= t && t < c.1 && c.2 <= m && m < c.3)
                .map(|c| c.4)
                .unwrap_or_else(|| panic!("no cell at t {t}, m {m}: {:?}", heat.cells))
        };
        assert_eq!(at(2.0, 1.0), 15.0, "(10 + 20) / 2 seeds");
        assert_eq!(at(2.0, 4.0), 3.0, "(2 + 4) / 2 seeds");
        assert_eq!(at(3.0, 1.0), 6.0, "one seed reached 3 t0");
        assert_eq!(at(3.0, 4.0), 3.0);
        assert_eq!(heat.cells.len(), 4);
        // Mass bins a factor sqrt 2 wide: mass 4 is in [4, 4 sqrt 2).
        let bins: std::collections::BTreeSet<(u64, u64)> = heat
            .cells
            .iter()
            .map(|c| (c.2.to_bits(), c.3.to_bits()))
            .collect();
        let bin = |a: f64, b: f64| (a.to_bits(), b.to_bits());
        assert_eq!(
            bins,
            [bin(1.0, 2f64.sqrt()), bin(4.0, 2f64.powf(2.5))].into(),
            "{:?}",
            heat.cells
        );
        // Each time's column reaches halfway (geometrically) to its neighbours, and 5 % past
        // the first and the last time.
        let mid = 6f64.sqrt();
        let mut columns: Vec<(f64, f64)> = heat.cells.iter().map(|c| (c.0, c.1)).collect();
        columns.dedup();
        assert_eq!(columns, [(2.0 / 1.05, mid), (mid, 3.0 * 1.05)]);
    }

    /// The energy partition's two figures, by hand: each part's temperature over T0, and its
    /// share f / (3N) of the degrees of freedom, as means over the seeds.
    #[test]
    fn the_partition_is_each_parts_temperature_over_t0_and_its_share_of_3n() {
        let mut b = job("b");
        b.seed = 2;
        let mut input = input_of(vec![job("a"), b]);
        // N = 100, so 3N = 300 degrees of freedom; T0 = 45.
        let part = |f: [i64; 3], t_trans: f64| {
            let mut s = sample(0, 1.0);
            (s.f_trans, s.f_rot, s.f_int) = (f[0], f[1], f[2]);
            (s.t_trans, s.t_rot, s.t_int) = (t_trans, 2.0 * t_trans, 3.0 * t_trans);
            s
        };
        input.samples = vec![
            ("a".into(), part([30, 60, 210], 9.0)),
            ("b".into(), part([90, 120, 90], 27.0)),
        ];
        let data = Data::new(&input);
        let at = |f: &Figure, part: &str| {
            let s = f
                .series
                .iter()
                .find(|s| s.label.starts_with(part))
                .unwrap_or_else(|| panic!("no series {part} in {}", f.name));
            assert_eq!(s.points.len(), 1, "{}", s.label);
            assert_eq!(s.points[0].0, 1.0);
            s.points[0].1
        };
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        let dof = whole(&DEGREES_OF_FREEDOM, &data);
        // ((30 + 90) / 2) / 300, ((60 + 120) / 2) / 300, ((210 + 90) / 2) / 300
        for (part, share) in [("trans,", 0.2), ("rot,", 0.3), ("int,", 0.5)] {
            assert!(close(at(&dof, part), share), "{part} {}", at(&dof, part));
        }
        let temp = whole(&ENERGY_PARTITION, &data);
        // ((9 + 27) / 2) / 45 = 0.4, and twice and three times that.
        for (part, ratio) in [("trans,", 0.4), ("rot,", 0.8), ("int,", 1.2)] {
            assert!(close(at(&temp, part), ratio), "{part} {}", at(&temp, part));
        }
    }

    /// The first reference (guide or closed form) of a figure.
    fn reference(f: &Figure) -> &Series {
        f.series
            .iter()
            .find(|s| s.style == Style::Reference)
            .expect("a reference series")
    }

    /// The series of means of a figure (neither faint nor a guide).
    fn means_of(f: &Figure) -> &Series {
        f.series
            .iter()
            .find(|s| !s.faint && s.style != Style::Reference)
            .expect("the means")
    }

    /// The gyration figure pools the clusters of the samples before t_c only: the sample at t_c
    /// and those after it are left out.
    #[test]
    fn the_gyration_figure_takes_the_clusters_before_t_c() {
        let mut input = input_of(vec![job("a")]);
        // t0_theory is 100: samples at t = 100, 150 and 200, and t_c = 150.
        input.samples = vec![
            ("a".into(), sample(0, 1.0)),
            ("a".into(), sample(1, 1.5)),
            ("a".into(), sample(2, 2.0)),
        ];
        input.fits = vec![stored_fit("a", "t_c", 150.0)];
        input.distributions.insert(
            "gyration",
            vec![
                ("a".into(), 0, "[[2, 1.0], [2, 1.2], [2, 1.4]]".into()),
                ("a".into(), 1, "[[2, 5.0], [2, 5.0], [2, 5.0]]".into()),
                ("a".into(), 2, "[[2, 7.0], [2, 7.0], [2, 7.0]]".into()),
            ],
        );
        let f = whole(&GYRATION, &Data::new(&input));
        let means = means_of(&f);
        assert_eq!(means.points.len(), 1, "{:?}", means.points);
        assert!(
            (means.points[0].1 - 1.2).abs() < 1e-12,
            "the mean of the sample before t_c: {:?}",
            means.points
        );
    }

    /// The gyration figure's guide of slope 1/2 goes through the first mean and spans the
    /// means, or a factor 2 in mass when they sit in one bin.
    #[test]
    fn the_gyration_guide_spans_at_least_a_factor_two() {
        let mut input = input_of(vec![job("a")]);
        input.samples = vec![("a".into(), sample(0, 1.0))];
        input.distributions.insert(
            "gyration",
            vec![("a".into(), 0, "[[8, 2.0], [8, 2.0], [8, 2.0]]".into())],
        );
        let f = whole(&GYRATION, &Data::new(&input));
        let means = means_of(&f);
        assert_eq!(means.points.len(), 1, "{:?}", means.points);
        let (m, r) = means.points[0];
        let guide = reference(&f);
        let (first, last) = (guide.points[0], *guide.points.last().unwrap());
        assert!(
            (first.0 - m).abs() < 1e-12 && (first.1 - r).abs() < 1e-12,
            "{first:?}"
        );
        assert!(
            (last.0 / m - 2.0).abs() < 1e-12,
            "the guide ends at m = {}",
            last.0
        );
        assert!((last.1 / r - 2f64.sqrt()).abs() < 1e-12, "{last:?}");
    }

    /// The cluster count's figure: N_c / N against (t - t*) / t0, from t0 on, with t* the mean
    /// fit over the seeds.
    #[test]
    fn the_cluster_count_is_drawn_against_the_time_after_t_star() {
        let mut input = input_of(vec![job("a")]);
        // t0_theory is 100 and t* = 50, so (t - t*) / t0 = t / t0 - 0.5; the sample before t0
        // is left out.
        let count = |idx, t_over_t0, n_clusters| {
            let mut s = sample(idx, t_over_t0);
            s.n_clusters = n_clusters;
            s
        };
        input.samples = vec![
            ("a".into(), count(0, 0.8, 80)),
            ("a".into(), count(1, 1.0, 50)),
            ("a".into(), count(2, 2.0, 20)),
        ];
        input.fits = vec![stored_fit("a", "t_star", 50.0)];
        let f = whole(&N_CLUSTERS, &Data::new(&input));
        assert_eq!(f.series[0].points, [(0.5, 0.5), (1.5, 0.2)]);
        // The guide of slope -2 from the first point to the last: 0.5 / 3^2 at 1.5.
        let guide = reference(&f);
        let last = *guide.points.last().unwrap();
        assert_eq!(guide.points[0], (0.5, 0.5));
        assert!(
            (last.0 - 1.5).abs() < 1e-12 && (last.1 - 0.5 / 9.0).abs() < 1e-12,
            "{last:?}"
        );
        // With t* = 2 t0, the sample at t* itself is left out too: t - t* = 0 has no place on
        // the log axis.
        input.fits = vec![stored_fit("a", "t_star", 200.0)];
        let f = whole(&N_CLUSTERS, &Data::new(&input));
        assert!(f.series[0].points.is_empty(), "{:?}", f.series[0].points);
    }

    /// Jobs that differ only in restitution, boundary or end are separate points, not pooled.
    #[test]
    fn points_keep_apart_what_differs_but_the_seed() {
        let mut b = job("b");
        b.restitution = 0.95;
        let mut c = job("c");
        c.boundary = "periodic".into();
        let mut d = job("d");
        d.t_end_t0 = 3.0;
        let mut e = job("e");
        e.seed = 2;
        let pts = crate::report::points(&[job("a"), b, c, d, e]);
        assert_eq!(pts.len(), 4);
        assert_eq!(pts[0].done, ["a", "e"], "seeds pool");
        assert!(pts[1].label.contains("e 0.95"), "{}", pts[1].label);
        assert!(pts[2].label.contains("periodic"), "{}", pts[2].label);
        assert!(pts[3].label.contains("to 3 t0"), "{}", pts[3].label);
    }

    /// The cooling figure's closed form is T0 (1 - t/t0)^2 at 41 even steps of t/t0 from 0 to 1
    /// (floored at 1e-6 for the log axis).
    #[test]
    fn the_cooling_figure_draws_the_closed_form_over_one_t0() {
        let mut input = input_of(vec![job("a")]);
        input.samples = vec![("a".into(), sample(0, 0.5)), ("a".into(), sample(1, 1.0))];
        let f = whole(&COOLING_FILMS, &Data::new(&input));
        let closed = reference(&f);
        assert_eq!(closed.points.len(), 41);
        for (k, &(x, y)) in closed.points.iter().enumerate() {
            assert_eq!(x, k as f64 / 40.0);
            assert_eq!(y, ((1.0 - x) * (1.0 - x)).max(1e-6), "at t/t0 = {x}");
        }
        assert_eq!(closed.points[40], (1.0, 1e-6));
        // The cooling figure's means: T / T0, here 9 / 45; its closed form (1 - t/t0)^2 over
        // 61 times spaced evenly in log from 0.01 to 0.99 t0.
        input.samples[0].1.temperature = 9.0;
        input.samples[1].1.temperature = 9.0;
        let f = whole(&COOLING, &Data::new(&input));
        assert_eq!(means_of(&f).points, [(0.5, 0.2), (1.0, 0.2)]);
        let closed = reference(&f);
        assert_eq!(closed.points.len(), 61);
        for (k, &(x, y)) in closed.points.iter().enumerate() {
            let want = 0.01 * 99f64.powf(k as f64 / 60.0);
            assert!((x / want - 1.0).abs() < 1e-12, "time {k}: {x}, not {want}");
            assert!((y - (1.0 - x).powi(2)).abs() < 1e-12, "at {x}: {y}");
        }
    }

    /// Raw points are thinned to every k-th, the first kept, at most RAW_CAP left.
    #[test]
    fn raw_points_are_thinned_to_every_kth() {
        let pts = |n: usize| {
            (0..n)
                .map(|k| (k as f64, 2.0 * k as f64))
                .collect::<Vec<_>>()
        };
        assert_eq!(thin_out(pts(10)), pts(10));
        assert_eq!(thin_out(pts(RAW_CAP)), pts(RAW_CAP));
        let thin = thin_out(pts(3 * RAW_CAP - 1));
        assert_eq!(thin.len(), RAW_CAP);
        assert_eq!(thin[..3], [(0.0, 0.0), (3.0, 6.0), (6.0, 12.0)]);
        assert!(thin_out(vec![]).is_empty());
    }

    /// Raw values folded (a point of many seeds) are held at most twice the cap at any time
    /// and come out at most the cap, evenly spread from the first; kept, they are thinned out
    /// as they always were.
    #[test]
    fn folded_raw_values_stay_bounded_and_evenly_spread() {
        for total in [10, RAW_CAP, 2 * RAW_CAP + 1, 100_003] {
            let (mut kept, mut folded) = (Raw::new(true), Raw::new(false));
            for k in 0..total {
                let q = (k as f64, 0.0);
                kept.push(q);
                folded.push(q);
                assert!(
                    folded.pts.len() < 2 * RAW_CAP,
                    "{total}: {}",
                    folded.pts.len()
                );
            }
            let all: Vec<(f64, f64)> = (0..total).map(|k| (k as f64, 0.0)).collect();
            assert_eq!(kept.finish(), thin_out(all), "{total}");
            let out = folded.finish();
            assert!(
                out.len() <= RAW_CAP && out.len() >= RAW_CAP.min(total) / 2,
                "{total}"
            );
            assert_eq!(out[0].0, 0.0);
            let step = out[1].0 - out[0].0;
            assert!(out.windows(2).all(|w| w[1].0 - w[0].0 == step), "{total}");
        }
    }

    /// Behind the binned means the raw values are drawn faint, in the film's marker, and the
    /// means are not.
    #[test]
    fn raw_values_are_drawn_faint_in_the_films_marker() {
        let mut thick = job("a");
        thick.film = "thick".into();
        let p = &crate::report::points(&[thick])[0];
        let pts: Vec<(f64, f64)> = (1..=30).map(|k| (k as f64, 1.0)).collect();
        let [raw, means] = binned_with_raw("m", kept(pts), p);
        assert!(raw.faint && !means.faint);
        assert_eq!(raw.label, "m (raw)");
        assert_eq!(raw.marker, super::super::figure::Marker::Triangle);
        assert_ne!(raw.marker, Series::new("", vec![], Style::Points, 0).marker);
    }

    /// The box-counting guides go through the middle row of the first point's counts that
    /// has more than two (here the second point's: the first has two): the slope -3 line
    /// starts there and the slope -2 line passes through it.
    #[test]
    fn the_box_counting_guides_are_anchored_at_the_middle_count() {
        let mut z = job("z");
        z.phi = 0.039;
        let mut input = input_of(vec![z, job("a")]);
        input.distributions.insert(
            "box_counts",
            vec![
                ("z".into(), -1, "[[1, 500], [2, 120]]".into()),
                (
                    "a".into(),
                    -1,
                    "[[1, 1000], [2, 250], [4, 60], [8, 15], [16, 4]]".into(),
                ),
            ],
        );
        let f = whole(&BOX_COUNTING, &Data::new(&input));
        let guide = |label: &str| {
            f.series
                .iter()
                .find(|s| s.label == label)
                .unwrap_or_else(|| panic!("the {label} line"))
        };
        assert_eq!(guide("slope -3").points[0], (4.0, 60.0));
        for &(x, y) in &guide("slope -2").points {
            assert!(
                (y * (x / 4.0).powi(2) - 60.0).abs() < 1e-9,
                "({x}, {y}) is off the slope -2 line through (4, 60)"
            );
        }
    }
    /// Each caption ends with the figure of the paper it reproduces, or says that it is not
    /// in the paper.
    #[test]
    fn each_caption_names_the_papers_figure() {
        let mut b = job("b");
        b.phi = 0.039;
        let mut input = input_of(vec![job("a"), b]);
        input.fits = vec![stored_fit("a", "t0", 100.0), stored_fit("b", "t0", 90.0)];
        let figures = figures_of(&Data::new(&input));
        let caption = |name: &str| {
            let f = figures.iter().find(|f| f.name == name).unwrap();
            f.caption.clone()
        };
        for (name, end) in [
            ("cooling", " The paper's Fig. 3 (its inset)."),
            ("cooling_films", " The paper's Fig. 4."),
            ("mass_map", " The paper's Fig. 9."),
            ("trend_t0_phi", " Not in the paper: the sweep's own figure."),
        ] {
            let c = caption(name);
            assert!(c.ends_with(end), "{name}: {c}");
            assert_eq!(
                c.matches("paper's Fig").count(),
                end.matches("Fig").count(),
                "{c}"
            );
        }
    }

    /// The late-cooling figure's reference line is the late law dT/dt = -gamma exp(-1/T) (T in
    /// units of dE) with the mean fitted gamma, from the first sample of the fit's window to
    /// the last sample. The slope is checked between neighbouring points of the line, not by
    /// the closed form the code integrates.
    #[test]
    fn the_late_cooling_guide_follows_the_late_law_from_the_window() {
        let mut input = input_of(vec![job("a")]);
        input.samples = [(0, 1.0, 1.0), (1, 2.0, 0.5), (2, 4.0, 0.3)]
            .into_iter()
            .map(|(idx, t_over_t0, temperature)| {
                let mut s = sample(idx, t_over_t0);
                s.temperature = temperature;
                ("a".to_string(), s)
            })
            .collect();
        let mut gamma = stored_fit("a", "gamma", 0.01);
        gamma.window_lo = Some(200.0);
        input.fits = vec![gamma];
        let f = whole(&LATE_COOLING, &Data::new(&input));
        let line = reference(&f);
        assert_eq!(
            line.points[0],
            (200.0, 0.5),
            "from the window's first sample"
        );
        assert_eq!(line.points.last().unwrap().0, 400.0, "to the last sample");
        for w in line.points.windows(2).step_by(50) {
            let ((t1, a), (t2, b)) = (w[0], w[1]);
            let slope = (b - a) / (t2 - t1);
            let law = -0.01 * (-2.0 / (a + b)).exp();
            assert!(
                (slope / law - 1.0).abs() < 1e-3,
                "at t = {t1}: slope {slope}, the law {law}"
            );
        }
        // Without a window, from the first sample with T <= 0.5.
        input.fits[0].window_lo = None;
        let f = whole(&LATE_COOLING, &Data::new(&input));
        let from = reference(&f).points[0];
        assert_eq!(from, (200.0, 0.5), "from the first sample at T <= 0.5");
        // A window that starts at the last sample leaves nothing to draw: no line, no legend.
        input.fits[0].window_lo = Some(400.0);
        let f = whole(&LATE_COOLING, &Data::new(&input));
        assert!(
            f.series.iter().all(|s| s.style != Style::Reference),
            "{:?}",
            f.series.iter().map(|s| &s.label).collect::<Vec<_>>()
        );
    }
    /// The mass collapse takes the samples strictly inside (t0, 2 t0) and plots N_m m^2 / N
    /// against m / m_bar, without the free particles.
    #[test]
    fn the_mass_collapse_rescales_the_samples_between_t0_and_2t0() {
        let mut input = input_of(vec![job("a")]);
        // N = 100; m_bar is 2 at every sample.
        input.samples = [(0, 1.0), (1, 1.5), (2, 2.0)]
            .into_iter()
            .map(|(idx, t)| ("a".to_string(), sample(idx, t)))
            .collect();
        input.distributions.insert(
            "mass",
            vec![
                ("a".into(), 0, "[[1, 50], [2, 9]]".into()),
                ("a".into(), 1, "[[1, 40], [2, 10], [4, 5]]".into()),
                ("a".into(), 2, "[[1, 30], [8, 1]]".into()),
            ],
        );
        let f = whole(&MASS_COLLAPSE, &Data::new(&input));
        let raw = f.series.iter().find(|s| s.faint).expect("the raw values");
        // m = 2: 10 * 4 / 100; m = 4: 5 * 16 / 100.
        assert_eq!(raw.points, [(1.0, 0.4), (2.0, 0.8)]);
    }

    /// The partial-cluster guide (slope 1/2) starts at the first point's first layer, not at a
    /// later point's.
    #[test]
    fn the_partial_cluster_guide_starts_at_the_first_points_first_layer() {
        let mut b = job("b");
        b.phi = 0.039;
        let mut input = input_of(vec![job("a"), b]);
        input.distributions.insert(
            "partial_clusters",
            vec![
                (
                    "a".into(),
                    -1,
                    "[[1, 3.0, 1.5, 9], [2, 12.0, 3.0, 9]]".into(),
                ),
                (
                    "b".into(),
                    -1,
                    "[[1, 5.0, 2.0, 9], [2, 20.0, 4.0, 9]]".into(),
                ),
            ],
        );
        let f = whole(&PARTIAL, &Data::new(&input));
        let guide = reference(&f);
        assert_eq!(guide.points[0], (3.0, 1.5));
        let (x, y) = *guide.points.last().unwrap();
        assert_eq!(x, 12.0, "to the first point's last layer");
        assert!((y - 3.0).abs() < 1e-12, "y = 1.5 (x / 3)^(1/2): {y}");
    }
    /// Every figure's footer: the command that draws it, the build, and the day of the newest
    /// finished result (a job not done does not count), or that there is none yet.
    #[test]
    fn the_footer_names_the_command_the_build_and_the_newest_result() {
        let finished = |id: &str, state: JobState, at: &str| {
            let mut j = job(id);
            j.state = state;
            j.finished_at = Some(at.into());
            j
        };
        let input = input_of(vec![
            finished("a", JobState::Done, "2026-12-20T10:00:00.000Z"),
            finished("b", JobState::Done, "2026-12-19T23:00:00.000Z"),
            finished("c", JobState::Running, "2026-12-21T08:00:00.000Z"),
        ]);
        let text = footer(&Data::new(&input));
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3, "{text}");
        assert_eq!(lines[0], "sweep report --campaign c");
        let build = format!("sweep {}, commit ", env!("CARGO_PKG_VERSION"));
        assert!(lines[1].starts_with(&build), "{text}");
        assert_eq!(lines[2], "results to 2026-12-20");
        let nothing = input_of(
            vec![job("a")]
                .into_iter()
                .map(|mut j| {
                    j.state = JobState::Pending;
                    j
                })
                .collect(),
        );
        assert!(footer(&Data::new(&nothing)).ends_with("\nno result yet"));
    }

    /// Late cooling plots the samples below T = 2 dE only: one at exactly 2 is left out.
    #[test]
    fn late_cooling_plots_only_the_samples_below_two_de() {
        let mut input = input_of(vec![job("a")]);
        let at = |idx, t_over_t0, temperature| {
            let mut s = sample(idx, t_over_t0);
            s.temperature = temperature;
            ("a".to_string(), s)
        };
        input.samples = vec![
            at(0, 1.0, 3.0),
            at(1, 2.0, 2.0),
            at(2, 3.0, 1.0),
            at(3, 4.0, 0.5),
        ];
        let f = whole(&LATE_COOLING, &Data::new(&input));
        let means = means_of(&f);
        assert_eq!(means.points, [(300.0, 1.0), (400.0, 0.5)]);
    }

    /// The partial clusters' guide of slope 1/2 starts at the first mean and spans the means,
    /// or a factor 2 in mass when they span less.
    #[test]
    fn the_partial_clusters_guide_spans_at_least_a_factor_two() {
        let mut input = input_of(vec![job("a")]);
        input.samples = vec![("a".into(), sample(0, 1.0))];
        // (layer, mean mass, radius of gyration, members): masses 3 and 4.
        input.distributions.insert(
            "partial_clusters",
            vec![
                (
                    "a".into(),
                    -1,
                    "[[0, 3.0, 1.0, 100], [1, 4.0, 1.5, 100]]".into(),
                ),
                // A row of a sample (index 0 and up) is not the job's: left out.
                ("a".into(), 0, "[[0, 30.0, 10.0, 100]]".into()),
            ],
        );
        let f = whole(&PARTIAL, &Data::new(&input));
        let guide = reference(&f);
        let (first, last) = (guide.points[0], *guide.points.last().unwrap());
        assert_eq!(first, (3.0, 1.0));
        assert!(
            (last.0 - 6.0).abs() < 1e-12,
            "the guide ends at m = {}",
            last.0
        );
        assert!((last.1 - 2f64.sqrt()).abs() < 1e-12, "{last:?}");
    }

    /// The box counts' guide of slope -2 goes through the middle size's mean and spans the
    /// sizes, but at most a factor 8 either side of the middle.
    #[test]
    fn the_box_count_guide_spans_the_sizes_up_to_a_factor_eight_from_the_middle() {
        let mut input = input_of(vec![job("a")]);
        input.samples = vec![("a".into(), sample(0, 1.0))];
        // Box sizes 1, 2, 4, ..., 256: the middle (the fifth) is 16, with 1000 boxes.
        let counts: Vec<String> = (0..9)
            .map(|k| format!("[{}, {}]", 1 << k, 256_000 >> (2 * k).min(16)))
            .collect();
        input.distributions.insert(
            "box_counts",
            vec![("a".into(), -1, format!("[{}]", counts.join(", ")))],
        );
        let f = whole(&BOX_COUNTING, &Data::new(&input));
        let guide = f
            .series
            .iter()
            .find(|s| s.label == "slope -2")
            .expect("the guide of slope -2");
        let (first, last) = (guide.points[0], *guide.points.last().unwrap());
        assert!((first.0 - 2.0).abs() < 1e-12, "from L = {}", first.0);
        assert!((last.0 - 128.0).abs() < 1e-12, "to L = {}", last.0);
        // Through (16, 1000): 1000 * 8^2 at L = 2.
        assert!((first.1 / 64_000.0 - 1.0).abs() < 1e-12, "{first:?}");
        // The guide of slope -3 from the middle size to 8 times it: 1000 / 8^3 at L = 128.
        let steep = f
            .series
            .iter()
            .find(|s| s.label == "slope -3")
            .expect("the guide of slope -3");
        let (first, last) = (steep.points[0], *steep.points.last().unwrap());
        assert_eq!(first, (16.0, 1000.0));
        assert!((last.0 - 128.0).abs() < 1e-12 && (last.1 - 1000.0 / 512.0).abs() < 1e-9);
        // The collapse: L phi against N_box phi^-2 (phi = 0.0195).
        let f = whole(&BOX_COLLAPSE, &Data::new(&input));
        let (l, n) = means_of(&f).points[0];
        assert!((l / 0.0195 - 1.0).abs() < 1e-12, "L phi = {l}");
        assert!(
            (n * 0.0195 * 0.0195 / 256_000.0 - 1.0).abs() < 1e-12,
            "N phi^-2 = {n}"
        );
    }

    /// Every campaign gets the sixteen figures of the paper, in the paper's order, then its
    /// trends.
    #[test]
    fn the_report_draws_the_papers_sixteen_figures_then_the_trends() {
        let figures = figures_of(&Data::new(&input_of(vec![job("a")])));
        let names: Vec<&str> = figures.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(
            names[..16],
            [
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
            ]
        );
        assert!(
            names[16..].iter().all(|n| n.starts_with("trend_")),
            "{names:?}"
        );
    }

    /// D_f(t) keeps the rows up to the campaign's end (t_end_t0 = 2): rows past it belong to a
    /// campaign that ran the job further.
    #[test]
    fn d_f_over_time_stops_at_the_campaigns_end() {
        let mut input = input_of(vec![job("a")]);
        input.samples = vec![("a".into(), sample(0, 1.0))];
        // t0_theory is 100: rows at t / t0 = 1, 2 and 3.
        input.distributions.insert(
            "d_f_by_sample",
            vec![(
                "a".into(),
                -1,
                "[[100.0, 1.9, 0.1], [200.0, 2.0, 0.1], [300.0, 2.1, 0.1]]".into(),
            )],
        );
        let f = whole(&D_F_TIME, &Data::new(&input));
        assert_eq!(means_of(&f).points, [(1.0, 1.9), (2.0, 2.0)]);
        // Times are told apart to 10^-6 t0: 1 and 1.2 are two points.
        input.distributions.insert(
            "d_f_by_sample",
            vec![(
                "a".into(),
                -1,
                "[[100.0, 1.9, 0.1], [120.0, 2.0, 0.1]]".into(),
            )],
        );
        let f = whole(&D_F_TIME, &Data::new(&input));
        assert_eq!(means_of(&f).points, [(1.0, 1.9), (1.2, 2.0)]);
    }

    /// Raw values are binned in x by factors sqrt 2, each bin of three values or more drawn
    /// as its mean; values at x <= 0 (off a log axis) are left out of the bins.
    #[test]
    fn raw_values_are_binned_in_log_x_from_three_values_up() {
        let p = &crate::report::points(&[job("a")])[0];
        // 1, 1.1 and 1.2 share the bin [1, sqrt 2); 3 is alone in its bin; the three at 0 are
        // left out.
        let pts = vec![
            (1.0, 2.0),
            (1.1, 4.0),
            (1.2, 6.0),
            (3.0, 1.0),
            (0.0, 100.0),
            (0.0, 100.0),
            (0.0, 100.0),
        ];
        let [raw, line] = binned_with_raw("a", kept(pts), p);
        assert!(raw.faint);
        assert_eq!(line.points.len(), 1, "{:?}", line.points);
        let (x, y) = line.points[0];
        assert!(
            (x - 1.1).abs() < 1e-12 && (y - 4.0).abs() < 1e-12,
            "{x}, {y}"
        );
    }

    /// A series' band is its mean plus and minus its standard error, where it has one.
    #[test]
    fn a_band_is_the_mean_plus_and_minus_its_standard_error() {
        let rows = [(1.0, 2.0, Some(0.5)), (2.0, 3.0, None)];
        let s = series_with_band("a", &rows, Style::Line, 0);
        assert_eq!(s.points, [(1.0, 2.0), (2.0, 3.0)]);
        assert_eq!(s.band, [(1.0, 1.5, 2.5)]);
    }

    /// The box collapse divides the standard errors by phi^2 too: its band is the box
    /// counts' band rescaled.
    #[test]
    fn the_box_collapse_rescales_the_standard_errors() {
        let mut b = job("b");
        b.seed = 2;
        let mut input = input_of(vec![job("a"), b]);
        input.samples = vec![("a".into(), sample(0, 1.0)), ("b".into(), sample(0, 1.0))];
        input.distributions.insert(
            "box_counts",
            vec![
                ("a".into(), -1, "[[1, 1000], [2, 250], [4, 60]]".into()),
                ("b".into(), -1, "[[1, 1400], [2, 350], [4, 90]]".into()),
            ],
        );
        let data = Data::new(&input);
        let (raw, collapsed) = (whole(&BOX_COUNTING, &data), whole(&BOX_COLLAPSE, &data));
        let (raw, collapsed) = (means_of(&raw), means_of(&collapsed));
        assert_eq!(raw.band.len(), 3);
        assert_eq!(collapsed.band.len(), 3);
        let phi2 = 0.0195 * 0.0195;
        for (r, c) in raw.band.iter().zip(&collapsed.band) {
            let (wr, wc) = (r.2 - r.1, c.2 - c.1);
            assert!(
                wr > 0.0 && (wc * phi2 / wr - 1.0).abs() < 1e-9,
                "{r:?} {c:?}"
            );
        }
    }

    /// The coordination histogram is each job's last sample's.
    #[test]
    fn the_coordination_histogram_is_the_last_samples() {
        let mut input = input_of(vec![job("a")]);
        input.samples = vec![("a".into(), sample(0, 1.0)), ("a".into(), sample(1, 2.0))];
        input.distributions.insert(
            "coordination",
            vec![
                ("a".into(), 1, "[1, 3]".into()),
                ("a".into(), 0, "[4, 0]".into()),
            ],
        );
        let f = whole(&COORDINATION_HISTOGRAM, &Data::new(&input));
        assert_eq!(means_of(&f).points, [(0.0, 0.25), (1.0, 0.75)]);
    }

    /// The energy partition shows one point per film, the first with a finished job: a
    /// thin point not yet run is passed over for the next thin one, and a second finished thin
    /// point is left out.
    #[test]
    fn the_partition_shows_the_first_finished_point_of_each_film() {
        let mut pending = job("p");
        pending.state = JobState::Pending;
        pending.phi = 0.01;
        let mut b = job("b");
        b.phi = 0.039;
        let mut input = input_of(vec![pending, job("a"), b]);
        input.samples = vec![("a".into(), sample(0, 1.0)), ("b".into(), sample(0, 1.0))];
        let f = whole(&DEGREES_OF_FREEDOM, &Data::new(&input));
        let labels: Vec<&str> = f.series.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(labels.len(), 3, "{labels:?}");
        assert!(
            labels.iter().all(|l| l.contains("phi 1.95 %")),
            "{labels:?}"
        );
    }

    /// The asymptotic coordination against d_c per film, with the isostatic limit 6 drawn
    /// once there is a value, and not before.
    #[test]
    fn the_asymptotic_coordination_draws_the_isostatic_limit_beside_values() {
        let mut input = input_of(vec![job("a")]);
        let limit = |f: &Figure| f.series.iter().any(|s| s.style == Style::Reference);
        assert!(!limit(&asymptotic(&Data::new(&input))));
        input.fits = vec![stored_fit("a", "coordination_asymptotic", 5.5)];
        let f = asymptotic(&Data::new(&input));
        assert!(limit(&f));
        assert_eq!(means_of(&f).points, [(1.07, 5.5)]);
    }

    /// The cooling figure of the films: T / T0 up to 2 t0.
    #[test]
    fn the_films_cooling_figure_plots_t_over_t0_up_to_two_t0() {
        let mut input = input_of(vec![job("a")]);
        input.samples = [(0, 1.0), (1, 2.0), (2, 3.0)]
            .into_iter()
            .map(|(idx, t)| {
                let mut s = sample(idx, t);
                s.temperature = 9.0;
                ("a".to_string(), s)
            })
            .collect();
        let f = whole(&COOLING_FILMS, &Data::new(&input));
        assert_eq!(means_of(&f).points, [(1.0, 0.2), (2.0, 0.2)]);
    }
}

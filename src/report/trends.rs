//! The sweep's own figures: every fitted exponent against every parameter the campaign varies
//! (phi, N, d_c, film, T0, restitution, boundary), one marker per parameter point with the
//! standard error over its seeds as error bars, and the theory's or the paper's value. Pure.

use super::data::Data;
use super::figure::{Axis, Figure, Marker, Series, Style};
use super::points::{Point, percent};
use crate::analysis::fit::fit_size_limit;
use std::collections::BTreeMap;

/// A swept parameter: its name in file names, its axis label, how to read it off a point, and
/// whether it is drawn on a log axis (N, T0, phi: over a factor 5 or more).
struct Param {
    name: &'static str,
    label: &'static str,
    log: bool,
    value: fn(&Point) -> Value,
}

#[derive(Clone, Debug, PartialEq, PartialOrd)]
enum Value {
    Num(f64),
    Name(String),
}

impl Value {
    fn text(&self, param: &Param) -> String {
        match self {
            Value::Num(v) if param.name == "phi" => percent(*v),
            Value::Num(v) => format!("{v}"),
            Value::Name(s) => s.clone(),
        }
    }
}

const PARAMS: [Param; 7] = [
    Param {
        name: "phi",
        label: "volume fraction phi",
        log: true,
        value: |p| Value::Num(p.phi),
    },
    Param {
        name: "n",
        label: "particles N",
        log: true,
        value: |p| Value::Num(p.n as f64),
    },
    Param {
        name: "d_c",
        label: "rupture distance d_c / d",
        log: false,
        value: |p| Value::Num(p.d_c),
    },
    Param {
        name: "film",
        label: "film model",
        log: false,
        value: |p| Value::Name(p.film.clone()),
    },
    Param {
        name: "temperature0",
        label: "initial temperature T0 / dE",
        log: true,
        value: |p| Value::Num(p.temperature0),
    },
    Param {
        name: "restitution",
        label: "restitution e",
        log: false,
        value: |p| Value::Num(p.restitution),
    },
    Param {
        name: "boundary",
        label: "boundary",
        log: false,
        value: |p| Value::Name(p.boundary.clone()),
    },
];

/// A fitted quantity: its stored fit, the divisor that makes it dimensionless, its label and
/// the value the data should show (with where that value comes from).
struct Exponent {
    name: &'static str,
    fit: &'static str,
    label: &'static str,
    scale: fn(&Point) -> f64,
    expected: &'static [f64],
    source: &'static str,
}

const EXPONENTS: [Exponent; 9] = [
    Exponent {
        name: "t0",
        fit: "t0",
        label: "t0 / t0_theory",
        scale: |p| p.t0_theory,
        expected: &[1.0],
        source: "the closed form: t0 / t0_theory = 1",
    },
    Exponent {
        name: "gamma",
        fit: "gamma",
        label: "gamma",
        scale: |_| 1.0,
        expected: &[],
        source: "",
    },
    Exponent {
        name: "d_f",
        fit: "d_f",
        label: "D_f (gyration)",
        scale: |_| 1.0,
        expected: &[1.92, 2.03],
        source: "the paper's range of D_f, 1.92 to 2.03",
    },
    Exponent {
        name: "d_f_box",
        fit: "d_f_box",
        label: "D_f (box counting)",
        scale: |_| 1.0,
        expected: &[1.92, 2.03],
        source: "the paper's range of D_f, 1.92 to 2.03",
    },
    Exponent {
        name: "xi",
        fit: "xi",
        label: "xi",
        scale: |_| 1.0,
        expected: &[2.0],
        source: "the paper's growth exponent xi = 2",
    },
    Exponent {
        name: "t_star",
        fit: "t_star",
        label: "t* / t0",
        scale: |p| p.t0_theory,
        expected: &[],
        source: "",
    },
    Exponent {
        name: "t_c",
        fit: "t_c",
        label: "t_c / t0",
        scale: |p| p.t0_theory,
        expected: &[],
        source: "",
    },
    Exponent {
        name: "t_c_long",
        fit: "t_c_long",
        label: "t_c (box-long) / t0",
        scale: |p| p.t0_theory,
        expected: &[],
        source: "",
    },
    Exponent {
        name: "coordination",
        fit: "coordination_asymptotic",
        label: "asymptotic coordination",
        scale: |_| 1.0,
        expected: &[6.0],
        source: "the isostatic value 6 (thin film, d_c -> d)",
    },
];

/// The marker of a film: thin circles, thick triangles.
pub(super) fn marker(film: &str) -> Marker {
    match super::points::film_of(film) {
        Some(crate::sim::Film::Thick) => Marker::Triangle,
        _ => Marker::Circle,
    }
}

/// Every exponent against every swept parameter, in the order of [`PARAMS`] then
/// [`EXPONENTS`]; nothing when the campaign varies nothing but the seed.
pub(super) fn trend_figures(d: &Data) -> Vec<Figure> {
    let swept: Vec<&Param> = PARAMS
        .iter()
        .filter(|a| {
            let v: Vec<Value> = d.points.iter().map(|p| (a.value)(p)).collect();
            v.iter().any(|x| *x != v[0])
        })
        .collect();
    let mut out = vec![];
    for axis in &swept {
        for e in &EXPONENTS {
            out.push(trend(d, axis, &swept, e));
        }
    }
    out
}

fn trend(d: &Data, axis: &Param, swept: &[&Param], e: &Exponent) -> Figure {
    // Categories in first-seen order (plan order).
    let mut names: Vec<String> = vec![];
    for p in &d.points {
        if let Value::Name(s) = (axis.value)(p)
            && !names.contains(&s)
        {
            names.push(s);
        }
    }
    let x_of = |p: &Point| match (axis.value)(p) {
        Value::Num(v) => v,
        Value::Name(s) => names.iter().position(|n| *n == s).unwrap_or(0) as f64,
    };
    // One series per combination of the other swept parameters.
    let others: Vec<&&Param> = swept.iter().filter(|o| o.name != axis.name).collect();
    // label -> (order of first appearance, (x, mean, se) rows, film)
    type Group = (usize, Vec<(f64, f64, Option<f64>)>, String);
    let mut groups: BTreeMap<String, Group> = BTreeMap::new();
    let mut seeds: Vec<usize> = vec![];
    for p in &d.points {
        let v: Vec<f64> = p
            .done
            .iter()
            .filter_map(|j| d.fit(j, e.fit))
            .map(|x| x / (e.scale)(p))
            .collect();
        let Some((m, se)) = super::curves::mean_se(&v) else {
            continue;
        };
        seeds.push(v.len());
        let label = others
            .iter()
            .map(|o| {
                format!(
                    "{} {}",
                    o.name.replace("temperature0", "T0"),
                    (o.value)(p).text(o)
                )
            })
            .collect::<Vec<_>>()
            .join(", ");
        let label = if label.is_empty() {
            "mean over seeds".to_string()
        } else {
            label
        };
        let next = groups.len();
        let g = groups
            .entry(label)
            .or_insert_with(|| (next, vec![], p.film.clone()));
        g.1.push((x_of(p), m, se));
    }
    // Each series' (x, mean, se) of its points with two or more seeds, by its colour.
    let mut with_errors: BTreeMap<usize, Vec<(f64, f64, f64)>> = BTreeMap::new();
    let mut series: Vec<Series> = groups
        .into_iter()
        .map(|(label, (k, mut rows, film))| {
            rows.sort_by(|a, b| a.0.total_cmp(&b.0));
            with_errors.insert(
                k,
                rows.iter()
                    .filter_map(|&(x, y, se)| se.map(|s| (x, y, s)))
                    .collect(),
            );
            Series {
                band: rows
                    .iter()
                    .filter_map(|&(x, y, se)| se.map(|s| (x, y - s, y + s)))
                    .collect(),
                marker: if axis.name == "film" {
                    Marker::Circle
                } else {
                    marker(&film)
                },
                ..Series::new(
                    label,
                    rows.iter().map(|r| (r.0, r.1)).collect(),
                    Style::Points,
                    k,
                )
            }
        })
        .collect();
    // Order the legend as the points were planned; side by side where they share an x.
    series.sort_by_key(|s| s.color);
    let limits = if axis.name == "n" {
        size_limits(&mut series, &with_errors)
    } else {
        String::new()
    };
    let n = series.len() as f64;
    for (k, s) in series.iter_mut().enumerate() {
        s.dodge = 0.015 * (k as f64 - (n - 1.0) / 2.0);
    }
    let xs: Vec<f64> = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .collect();
    if !xs.is_empty() {
        let (lo, hi) = xs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let (lo, hi) = if axis.log && lo > 0.0 {
            (lo / 10.0, hi * 10.0)
        } else {
            (lo - 1.0 - (hi - lo), hi + 1.0 + (hi - lo))
        };
        for (k, &v) in e.expected.iter().enumerate() {
            let label = if k == 0 { e.source } else { "" };
            series.push(Series::new(
                label,
                vec![(lo, v), (hi, v)],
                Style::Expected,
                0,
            ));
        }
    }
    let seeds_text = match (seeds.iter().min(), seeds.iter().max()) {
        (Some(a), Some(b)) if a == b => format!("{a} seeds per point"),
        (Some(a), Some(b)) => format!("{a} to {b} seeds per point"),
        _ => "no fitted job yet".to_string(),
    };
    let against = if axis.name == "n" {
        format!(
            " Finite-size convergence: the values should settle as N grows (log N axis). Dashed: \
             y = a + b N^(-1/3) fitted to the sizes with two or more seeds, weighted by their \
             standard errors, with a, the value at N -> infinity, in the legend (MODEL.md, \
             \"Extrapolation in N\").{limits}"
        )
    } else {
        String::new()
    };
    let x = if axis.name == "film" || axis.name == "boundary" {
        Axis::categories(axis.label, names)
    } else if axis.log {
        Axis::log(axis.label)
    } else {
        Axis::lin(axis.label)
    };
    Figure {
        name: format!("trend_{}_{}", e.name, axis.name),
        title: format!("{} against {}", e.label, axis.label),
        caption: format!(
            "{} of every parameter point, mean over its seeds with the standard error as error bars \
             ({seeds_text}), drawn side by side where they share a value; markers: thin film circles, thick film \
             triangles.{}{against}",
            e.label,
            if e.source.is_empty() {
                String::new()
            } else {
                format!(" Black dashed: {}.", e.source)
            },
        ),
        x,
        y: Axis::lin(e.label),
        series,
        heat: None,
        footer: String::new(),
    }
}

/// Adds to a trend against N, for each series of points, the fit of y = a + b N^(-1/3)
/// ([`fit_size_limit`]) drawn dashed in the series' colour from its least N to 10 times its
/// largest, a and its error in the label. Returns what the caption says of the series that
/// allow none.
fn size_limits(
    series: &mut Vec<Series>,
    with_errors: &BTreeMap<usize, Vec<(f64, f64, f64)>>,
) -> String {
    let mut fits = vec![];
    let mut none = vec![];
    for s in series.iter().filter(|s| s.style == Style::Points) {
        let rows = with_errors.get(&s.color).map_or(&[][..], Vec::as_slice);
        match fit_size_limit(rows) {
            Ok(f) => {
                let (lo, hi) = s.points.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
                    (a.min(p.0), b.max(p.0))
                });
                let curve = (0..=40)
                    .map(|k| {
                        let n = lo * (10.0 * hi / lo).powf(k as f64 / 40.0);
                        (n, f.value + f.slope * n.powf(-1.0 / 3.0))
                    })
                    .collect();
                let label = format!(
                    "{}: N -> inf {} +- {} (chi2/dof {:.2})",
                    s.label,
                    significant(f.value, f.stderr),
                    significant(f.stderr, f.stderr),
                    f.chi2_dof
                );
                fits.push(Series::new(label, curve, Style::Dashed, s.color));
            }
            Err(_) => none.push(format!("{} ({} sizes)", s.label, rows.len())),
        }
    }
    series.extend(fits);
    if none.is_empty() {
        String::new()
    } else {
        format!(
            " No extrapolation where fewer than three sizes have two or more seeds: {}.",
            none.join(", ")
        )
    }
}

/// `x` to the decimal place of the second significant digit of its error `err`.
fn significant(x: f64, err: f64) -> String {
    let digits = if err > 0.0 && err.is_finite() {
        (1.0 - err.log10().floor()).clamp(0.0, 8.0) as usize
    } else {
        3
    };
    format!("{x:.digits$}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::fixtures::*;
    use crate::report::load::Input;

    /// A trend figure's point is the mean of its seeds' fits with their standard error as its
    /// error bar: t0 of 100 and 110 over t0_theory = 100 is 1.05 +- 0.05.
    #[test]
    fn a_trend_point_carries_the_standard_error_of_its_seeds() {
        let mut jobs = vec![];
        for (k, phi) in [(0, 0.0195), (2, 0.03)] {
            for seed in [1, 2] {
                let mut j = job(&format!("j{}", k + seed));
                (j.phi, j.seed) = (phi, seed as i64);
                jobs.push(j);
            }
        }
        let fit = |job: &str, value: f64| stored_fit(job, "t0", value);
        let input = Input {
            campaign: "c".into(),
            jobs,
            fits: vec![
                fit("j1", 100.0),
                fit("j2", 110.0),
                fit("j3", 95.0),
                fit("j4", 105.0),
            ],
            ..Input::default()
        };
        let data = Data::new(&input);
        let figures = super::super::trends::trend_figures(&data);
        let f = figures
            .iter()
            .find(|f| f.name.contains("t0") && f.name.contains("phi"))
            .expect("t0 against phi");
        let s = &f.series[0];
        let near = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert_eq!(s.points.len(), 2);
        assert!(
            near(s.points[0].1, 1.05) && near(s.points[1].1, 1.0),
            "{:?}",
            s.points
        );
        assert_eq!(s.band.len(), 2, "one error bar per point");
        let (x, lo, hi) = s.band[0];
        assert!(
            near(x, 0.0195) && near(lo, 1.0) && near(hi, 1.1),
            "{:?}",
            s.band
        );
        let (x, lo, hi) = s.band[1];
        assert!(
            near(x, 0.03) && near(lo, 0.95) && near(hi, 1.05),
            "{:?}",
            s.band
        );
    }

    /// The expected value's line crosses the whole plot on a linear axis, even where one point
    /// alone has a fit and the axis is drawn around that one value.
    #[test]
    fn the_expected_value_spans_the_whole_linear_axis() {
        let mut b = job("b");
        b.d_c = 1.05;
        let mut input = input_of(vec![job("a"), b]);
        input.fits = vec![stored_fit("a", "t0", 100.0)];
        let figures = super::super::trends::trend_figures(&Data::new(&input));
        let f = trend(&figures, "trend_t0_d_c");
        let (line, (first, last)) = expected_line(f);
        let (x, _) = f.scales();
        assert!(!x.log);
        assert!(first.is_finite() && last.is_finite(), "{first} to {last}");
        assert!(
            first <= x.lo && last >= x.hi,
            "the line from {first} to {last}, the axis from {} to {}",
            x.lo,
            x.hi
        );
        assert!(line.points.iter().all(|p| p.1 == 1.0), "{:?}", line.points);
    }

    /// Three sizes of two seeds each whose xi means follow 2 + 8 N^(-1/3) exactly get a dashed
    /// extrapolation in their colour, labelled with the limit 2 and its error, drawn from the
    /// least N to 10 times the largest. Two sizes allow none, and the caption says so.
    #[test]
    fn a_trend_against_n_extrapolates_to_infinite_n_when_three_sizes_allow() {
        let figure = |sizes: &[f64]| {
            let (mut jobs, mut fits) = (vec![], vec![]);
            for &n in sizes {
                let mean = 2.0 + 8.0 * n.powf(-1.0 / 3.0);
                for (seed, dy) in [(1, -0.1), (2, 0.1)] {
                    let id = format!("n{n}s{seed}");
                    let mut j = job(&id);
                    (j.n, j.seed) = (n as i64, seed);
                    fits.push(stored_fit(&id, "xi", mean + dy));
                    jobs.push(j);
                }
            }
            let input = Input {
                campaign: "c".into(),
                jobs,
                fits,
                ..Input::default()
            };
            trend(&trend_figures(&Data::new(&input)), "trend_xi_n").clone()
        };
        let f = figure(&[1000.0, 8000.0, 64000.0]);
        let dashed: Vec<&Series> = f
            .series
            .iter()
            .filter(|s| s.style == Style::Dashed)
            .collect();
        assert_eq!(dashed.len(), 1, "{:?}", f.series);
        let points = f.series.iter().find(|s| s.style == Style::Points).unwrap();
        assert_eq!(dashed[0].color, points.color);
        // se of each mean 0.1; the weighted fit's error of a is sqrt(0.015) = 0.12.
        assert!(
            dashed[0]
                .label
                .ends_with("N -> inf 2.00 +- 0.12 (chi2/dof 0.00)"),
            "{}",
            dashed[0].label
        );
        let (first, last) = (dashed[0].points[0], *dashed[0].points.last().unwrap());
        assert!((first.0 - 1000.0).abs() < 1e-9 && (last.0 - 640000.0).abs() < 1e-6);
        assert!((first.1 - 2.8).abs() < 1e-9, "{first:?}");
        assert!(!f.caption.contains("No extrapolation"), "{}", f.caption);

        let f = figure(&[1000.0, 8000.0]);
        assert!(f.series.iter().all(|s| s.style != Style::Dashed));
        assert!(
            f.caption.contains(
                "No extrapolation where fewer than three sizes have two or more \
                                seeds: mean over seeds (2 sizes)."
            ),
            "{}",
            f.caption
        );
    }

    /// The trend figures of t0 for two points that differ in film and phi.
    fn thin_and_thick_trends() -> Vec<Figure> {
        let mut b = job("b");
        b.film = "thick".into();
        b.phi = 0.039;
        b.n = 1000;
        let mut input = input_of(vec![job("a"), b]);
        input.fits = vec![stored_fit("a", "t0", 100.0), stored_fit("b", "t0", 90.0)];
        super::super::trends::trend_figures(&Data::new(&input))
    }

    /// The expected value's line of a figure, and the x where it starts and ends.
    fn expected_line(f: &Figure) -> (&Series, (f64, f64)) {
        let line = f
            .series
            .iter()
            .find(|s| s.style == Style::Expected)
            .expect("the expected value's line");
        let ends = (line.points[0].0, line.points.last().unwrap().0);
        (line, ends)
    }

    fn trend<'a>(figures: &'a [Figure], name: &str) -> &'a Figure {
        figures
            .iter()
            .find(|f| f.name == name)
            .unwrap_or_else(|| panic!("no figure {name}"))
    }

    /// A trend marks the thick film's points with triangles and the thin film's with circles,
    /// except against the film itself, where the axis says which is which.
    #[test]
    fn trend_markers_tell_the_films_apart() {
        let figures = thin_and_thick_trends();
        let markers = |name: &str| -> Vec<Marker> {
            trend(&figures, name)
                .series
                .iter()
                .filter(|s| s.style == Style::Points)
                .map(|s| s.marker)
                .collect()
        };
        assert_eq!(markers("trend_t0_phi"), [Marker::Circle, Marker::Triangle]);
        assert_eq!(markers("trend_t0_film"), [Marker::Circle, Marker::Circle]);
    }

    /// On a log axis (N from 100 to 1000) the expected value's line spans the whole plot too.
    #[test]
    fn the_expected_value_spans_the_whole_log_axis() {
        let figures = thin_and_thick_trends();
        let f = trend(&figures, "trend_t0_n");
        let (_, (first, last)) = expected_line(f);
        let (x, _) = f.scales();
        assert!(x.log);
        // From a positive x: a line from x = 0 has no place on a log axis.
        assert!(first > 0.0 && last.is_finite(), "{first} to {last}");
        assert!(
            first.log10() <= x.lo && last.log10() >= x.hi,
            "the line from {first} to {last}, the axis from 10^{} to 10^{}",
            x.lo,
            x.hi
        );
    }

    /// Only the trend against N says what finite-size convergence looks like.
    #[test]
    fn only_the_trend_against_n_speaks_of_finite_size_convergence() {
        let figures = thin_and_thick_trends();
        for f in figures.iter().filter(|f| f.name.starts_with("trend_t0_")) {
            assert_eq!(
                f.caption.contains("Finite-size convergence"),
                f.name == "trend_t0_n",
                "{}: {}",
                f.name,
                f.caption
            );
        }
        // And the figure against N is among them.
        trend(&figures, "trend_t0_n");
    }

    /// A trend's caption says how many seeds each point has: one number where all agree, the
    /// range where they differ, and that nothing is fitted yet where nothing is.
    #[test]
    fn a_trend_caption_gives_the_seeds_per_point() {
        let mut jobs = vec![];
        for (k, d_c) in [1.05, 1.07].into_iter().enumerate() {
            for seed in 1..=2 {
                let mut j = job(&format!("{k}{seed}"));
                (j.d_c, j.seed) = (d_c, seed);
                jobs.push(j);
            }
        }
        let caption = |fitted: &[&str]| {
            let mut input = input_of(jobs.clone());
            input.fits = fitted.iter().map(|j| stored_fit(j, "t0", 100.0)).collect();
            let figures = super::super::trends::trend_figures(&Data::new(&input));
            let f = figures.iter().find(|f| f.name == "trend_t0_d_c").unwrap();
            f.caption.clone()
        };
        assert!(caption(&["01", "02", "11", "12"]).contains("(2 seeds per point)"));
        assert!(caption(&["01", "11", "12"]).contains("(1 to 2 seeds per point)"));
        assert!(caption(&[]).contains("(no fitted job yet)"));
    }

    /// Series of a trend that share an x are dodged side by side about it, centred: for two
    /// series, 0.75 % of the axis to either side (1.5 % apart).
    #[test]
    fn trend_series_are_dodged_about_their_x() {
        let mut jobs = vec![];
        for (k, d_c) in [1.05, 1.07].into_iter().enumerate() {
            for film in ["thin", "thick"] {
                let mut j = job(&format!("{film}{k}"));
                (j.d_c, j.film) = (d_c, film.into());
                jobs.push(j);
            }
        }
        let mut input = input_of(jobs);
        input.fits = ["thin0", "thin1", "thick0", "thick1"]
            .iter()
            .map(|j| stored_fit(j, "t0", 100.0))
            .collect();
        let figures = super::super::trends::trend_figures(&Data::new(&input));
        let f = figures.iter().find(|f| f.name == "trend_t0_d_c").unwrap();
        let dodges: Vec<f64> = f
            .series
            .iter()
            .filter(|s| s.style != Style::Expected)
            .map(|s| s.dodge)
            .collect();
        assert_eq!(dodges, [-0.0075, 0.0075]);
    }

    /// The expected value's line crosses a linear axis wider than 1 too (d_c from 1.05 to
    /// 2.5, both fitted).
    #[test]
    fn the_expected_value_spans_a_wide_linear_axis() {
        let mut b = job("b");
        b.d_c = 2.5;
        let mut a = job("a");
        a.d_c = 1.05;
        let mut input = input_of(vec![a, b]);
        input.fits = vec![stored_fit("a", "t0", 100.0), stored_fit("b", "t0", 90.0)];
        let figures = super::super::trends::trend_figures(&Data::new(&input));
        let f = trend(&figures, "trend_t0_d_c");
        let (_, (first, last)) = expected_line(f);
        let (x, _) = f.scales();
        assert!(!x.log);
        assert!(
            first <= x.lo && last >= x.hi,
            "the line from {first} to {last}, the axis from {} to {}",
            x.lo,
            x.hi
        );
    }

    /// The expected value's line reaches the edges of a linear axis whose values span more
    /// than a factor 19: restitution 0.04 to 1, an axis from 0.04 - 0.05 x 0.96 = -0.008 to
    /// 1.048. (A tenth of the smallest value, as on a log axis, would start at 0.004.)
    #[test]
    fn the_expected_value_spans_a_linear_axis_from_near_zero() {
        let mut a = job("a");
        a.restitution = 0.04;
        let mut input = input_of(vec![a, job("b")]);
        input.fits = vec![stored_fit("a", "t0", 100.0), stored_fit("b", "t0", 90.0)];
        let figures = super::super::trends::trend_figures(&Data::new(&input));
        let f = trend(&figures, "trend_t0_restitution");
        let (_, (first, last)) = expected_line(f);
        let (x, _) = f.scales();
        assert!(
            !x.log && (x.lo + 0.008).abs() < 1e-12,
            "the axis from {}",
            x.lo
        );
        assert!(
            first <= x.lo && last >= x.hi,
            "the line from {first} to {last}, the axis from {} to {}",
            x.lo,
            x.hi
        );
    }

    /// A range of expected values is one legend entry: its first line carries where the
    /// values come from, the others no label.
    #[test]
    fn an_expected_range_is_one_legend_entry() {
        let mut b = job("b");
        b.d_c = 1.05;
        let mut input = input_of(vec![job("a"), b]);
        input.fits = vec![stored_fit("a", "d_f", 1.9), stored_fit("b", "d_f", 2.0)];
        let figures = super::super::trends::trend_figures(&Data::new(&input));
        let lines: Vec<(&str, f64)> = trend(&figures, "trend_d_f_d_c")
            .series
            .iter()
            .filter(|s| s.style == Style::Expected)
            .map(|s| (s.label.as_str(), s.points[0].1))
            .collect();
        assert_eq!(
            lines,
            [("the paper's range of D_f, 1.92 to 2.03", 1.92), ("", 2.03)]
        );
    }

    /// Trends against the film or the boundary are drawn on a categorical axis named by
    /// the values, in plan order, each point at its category's place; the others on a
    /// numeric one.
    #[test]
    fn trends_against_the_film_or_the_boundary_name_their_categories() {
        let figures = thin_and_thick_trends();
        let f = trend(&figures, "trend_t0_film");
        assert_eq!(f.x.categories, ["thin", "thick"]);
        // Thin (t0 100 of 100) at 0, thick (90 of 100) at 1.
        let mut xy: Vec<(f64, f64)> = f
            .series
            .iter()
            .filter(|s| s.style == Style::Points)
            .flat_map(|s| s.points.clone())
            .collect();
        xy.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert_eq!(xy, [(0.0, 1.0), (1.0, 0.9)]);
        assert!(trend(&figures, "trend_t0_phi").x.categories.is_empty());
        let mut b = job("b");
        b.boundary = "periodic".into();
        let mut input = input_of(vec![job("a"), b]);
        input.fits = vec![stored_fit("a", "t0", 100.0), stored_fit("b", "t0", 90.0)];
        let figures = super::super::trends::trend_figures(&Data::new(&input));
        assert_eq!(
            trend(&figures, "trend_t0_boundary").x.categories,
            ["walls", "periodic"]
        );
    }

    /// On the film's categorical axis (0 and 1) the expected value's line has finite ends too.
    #[test]
    fn the_expected_value_spans_a_categorical_axis() {
        let figures = thin_and_thick_trends();
        let f = trend(&figures, "trend_t0_film");
        let (_, (first, last)) = expected_line(f);
        let (x, _) = f.scales();
        assert!(first.is_finite() && last.is_finite(), "{first} to {last}");
        assert!(first <= x.lo && last >= x.hi, "{first} to {last}");
    }

    /// A trend's series are labelled by the other swept parameters: phi in percent, the
    /// others as numbers.
    #[test]
    fn trend_series_are_labelled_by_the_other_parameters() {
        let mut b = job("b");
        b.phi = 0.039;
        b.d_c = 1.05;
        let mut input = input_of(vec![job("a"), b]);
        input.fits = vec![stored_fit("a", "t0", 100.0), stored_fit("b", "t0", 90.0)];
        let figures = super::super::trends::trend_figures(&Data::new(&input));
        let labels = |name: &str| -> Vec<String> {
            trend(&figures, name)
                .series
                .iter()
                .filter(|s| s.style == Style::Points)
                .map(|s| s.label.clone())
                .collect()
        };
        assert_eq!(labels("trend_t0_phi"), ["d_c 1.07", "d_c 1.05"]);
        assert_eq!(labels("trend_t0_d_c"), ["phi 1.95 %", "phi 3.9 %"]);
    }
}

//! The sweep's own figures: every fitted exponent against every parameter the campaign varies
//! (phi, N, d_c, film, T0, restitution, boundary), one marker per parameter point with the
//! standard error over its seeds as error bars, and the theory's or the paper's value. Pure.

use super::data::Data;
use super::figure::{Axis, Figure, Marker, Series, Style};
use super::points::{Point, percent};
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

const EXPONENTS: [Exponent; 8] = [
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
    if film == "thick" {
        Marker::Triangle
    } else {
        Marker::Circle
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
    let mut series: Vec<Series> = groups
        .into_iter()
        .map(|(label, (k, mut rows, film))| {
            rows.sort_by(|a, b| a.0.total_cmp(&b.0));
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
        " Finite-size convergence: the values should settle as N grows (log N axis)."
    } else {
        ""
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

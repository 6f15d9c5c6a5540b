//! The figure's tests: axes, ticks, legend, colours, clipping and the drawn pixels.

use super::clip::*;
use super::draw::*;
use super::scale::*;
use super::*;
use plotters::prelude::*;

/// Series colours cycle through the nine of the palette: seven colours, then two greys, all
/// different, none black (kept for references and expected values) or white.
#[test]
fn the_palette_is_nine_distinct_colours_in_a_cycle() {
    let all: Vec<RGBColor> = (0..9).map(color).collect();
    for (i, a) in all.iter().enumerate() {
        assert!(*a != BLACK && *a != WHITE, "colour {i}: {a:?}");
        for b in &all[i + 1..] {
            assert!(a != b, "colour {i} repeats: {a:?}");
        }
    }
    assert_eq!(color(9), color(0));
    assert_eq!(
        color(0),
        RGBColor(0, 114, 178),
        "Okabe and Ito's blue first"
    );
    let grey = |c: &RGBColor| c.0 == c.1 && c.1 == c.2;
    assert_eq!(all.iter().filter(|c| grey(c)).count(), 2);
    assert!(all[7..].iter().all(grey), "the greys last");
}

/// A figure is empty, and left out of the report, when it has no data to draw: references
/// and expected values alone do not count, a data point does, and so does a heat map with
/// a cell.
#[test]
fn a_figure_of_references_alone_is_empty() {
    let mut f = fig();
    assert!(!f.is_empty());
    f.series
        .retain(|s| matches!(s.style, Style::Reference | Style::Expected));
    f.series.push(Series::new(
        "guide",
        vec![(1.0, 1.0), (2.0, 4.0)],
        Style::Reference,
        0,
    ));
    f.series.push(Series::new("empty", vec![], Style::Line, 1));
    assert!(f.is_empty());
    f.heat = Some(Heat {
        cells: vec![],
        value_label: "count".into(),
    });
    assert!(f.is_empty(), "a heat map without cells");
    f.heat
        .as_mut()
        .unwrap()
        .cells
        .push((1.0, 2.0, 1.0, 2.0, 3.0));
    assert!(!f.is_empty(), "a heat map with a cell");
}

fn fig() -> Figure {
    Figure {
        name: "t".into(),
        title: "T against t".into(),
        caption: String::new(),
        x: Axis::log("t / t0"),
        y: Axis::log("T / T0"),
        series: vec![
            Series {
                band: vec![(0.1, 0.7, 0.9), (1.0, 0.05, 0.07)],
                ..Series::new(
                    "phi = 1.95 %",
                    vec![(0.1, 0.8), (1.0, 0.06), (-1.0, 3.0)],
                    Style::Line,
                    0,
                )
            },
            Series::new(
                "closed form",
                vec![(0.1, 0.81), (0.5, 0.25)],
                Style::Reference,
                0,
            ),
        ],
        heat: None,
        footer: "sweep report --campaign c\nsweep 0.1.0, commit abc\nresults to 2026-12-15".into(),
    }
}

#[test]
fn svg_png_pdf_and_csv() {
    let f = fig();
    let svg = f.svg().unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("T against t") && svg.contains("<polyline"));
    assert!(svg.contains("sweep report --campaign c") && svg.contains("results to 2026-12-15"));
    let bytes = f.png().unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let pdf = Figure::pdf(&svg).unwrap();
    assert!(pdf.starts_with(b"%PDF-"));
    // Text kept as text: an embedded font and its glyph map, not outlines only.
    let s = String::from_utf8_lossy(&pdf);
    assert!(
        s.contains("/FontFile2") && s.contains("/ToUnicode"),
        "no embedded font"
    );
    let csv = f.csv();
    assert!(
        csv.starts_with("series,t / t0,T / T0,y_low,y_high\n"),
        "{csv}"
    );
    assert!(csv.contains("phi = 1.95 %,0.1,0.8,0.7,0.9\n"), "{csv}");
    assert!(csv.contains("closed form,0.5,0.25,,\n"), "{csv}");
    assert!(!f.is_empty());
}

/// A series label with a comma, a quote or either half of a line break is quoted in the CSV,
/// its quotes doubled; a plain label is not.
#[test]
fn csv_labels_are_quoted_when_they_must_be() {
    for (label, written) in [
        ("plain", "plain"),
        ("a, b", "\"a, b\""),
        ("say \"hi\"", "\"say \"\"hi\"\"\""),
        ("two\nlines", "\"two\nlines\""),
        ("cr\r", "\"cr\r\""),
    ] {
        let mut f = fig();
        f.series[0].label = label.into();
        let csv = f.csv();
        assert!(
            csv.contains(&format!("\n{written},0.1,0.8,0.7,0.9\n")),
            "{label:?}: {csv}"
        );
    }
}

/// The value of a tick label: plain decimals, `10ⁿ` or `m×10ⁿ`.
fn value_of(label: &str) -> f64 {
    let (m, e) = match label.split_once("10") {
        Some((m, e)) if e.chars().all(|c| "⁻⁰¹²³⁴⁵⁶⁷⁸⁹".contains(c)) && !e.is_empty() =>
        {
            let e: String = e
                .chars()
                .map(|c| match c {
                    '⁻' => '-',
                    c => char::from_digit(
                        "⁰¹²³⁴⁵⁶⁷⁸⁹".chars().position(|d| d == c).unwrap() as u32,
                        10,
                    )
                    .unwrap(),
                })
                .collect();
            let m = m.trim_end_matches('×');
            (
                if m.is_empty() {
                    1.0
                } else {
                    m.parse().unwrap()
                },
                e.parse::<i32>().unwrap(),
            )
        }
        _ => return label.parse().unwrap_or_else(|_| panic!("label {label:?}")),
    };
    m * 10f64.powi(e)
}

/// 1, 2 or 5 times a power of ten.
fn one_two_five(v: f64) -> bool {
    let e = v.abs().log10().floor();
    let m = v.abs() / 10f64.powf(e);
    [1.0, 2.0, 5.0, 10.0].iter().any(|k| (m - k).abs() < 1e-9)
}

#[test]
fn log_axes_label_decades_and_mark_two_to_nine() {
    let (t, minor) = log_ticks(-2.3, 1.2);
    let labels: Vec<&str> = t.iter().map(|t| t.1.as_str()).collect();
    assert_eq!(labels, ["0.01", "0.1", "1", "10"]);
    assert_eq!(
        minor.len(),
        8 * 3 + 3 + 1,
        "2..9 of each decade in view: {minor:?}"
    );
    assert!(minor.iter().any(|v| (v - 2f64.log10()).abs() < 1e-12));
    // Under two decades: 1, 2 and 5 of each.
    let (t, _) = log_ticks(0.1, 0.9);
    let labels: Vec<&str> = t.iter().map(|t| t.1.as_str()).collect();
    assert_eq!(labels, ["2", "5"]);
    // Far from 1: powers.
    let (t, _) = log_ticks(-9.2, -5.5);
    let labels: Vec<&str> = t.iter().map(|t| t.1.as_str()).collect();
    assert_eq!(labels, ["10⁻⁹", "10⁻⁸", "10⁻⁷", "10⁻⁶"]);
    let (t, _) = log_ticks(5.1, 5.9);
    assert_eq!(t[0].1, "2×10⁵");
    // Twenty decades: every third labelled.
    let (t, minor) = log_ticks(-19.0, 0.5);
    assert!(t.len() <= 8 && t.len() >= 5, "{t:?}");
    assert_eq!(t.len() + minor.len(), 20);
    for (lo, hi) in [
        (-19.0, 0.5),
        (-2.3, 1.2),
        (0.1, 0.9),
        (-9.2, -5.5),
        (5.1, 5.9),
        (3.0, 3.7),
    ] {
        let (t, _) = log_ticks(lo, hi);
        assert!(t.len() >= 2, "{lo}..{hi}: {t:?}");
        for (pos, label) in &t {
            let v = value_of(label);
            assert!(one_two_five(v), "{label}");
            assert!((v.log10() - pos).abs() < 1e-9, "{label} at {pos}");
        }
    }
}

#[test]
fn linear_axes_step_by_one_two_or_five() {
    let labels = |lo, hi| -> Vec<String> { lin_ticks(lo, hi).into_iter().map(|t| t.1).collect() };
    assert_eq!(labels(0.0, 1.0), ["0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
    assert_eq!(labels(-0.3, 7.2), ["0", "1", "2", "3", "4", "5", "6", "7"]);
    assert_eq!(
        labels(1.93, 2.07),
        ["1.94", "1.96", "1.98", "2.00", "2.02", "2.04", "2.06"]
    );
    assert_eq!(
        labels(0.0, 1.0e7),
        ["0", "2×10⁶", "4×10⁶", "6×10⁶", "8×10⁶", "10×10⁶"]
    );
    assert_eq!(labels(0.0, 24.0), ["0", "5", "10", "15", "20"]);
    assert!(labels(1.0, 1.0).is_empty());
    // A span of exactly 8 steps of 1 (or 2) is ticked at each step.
    assert_eq!(
        labels(0.0, 8.0),
        ["0", "1", "2", "3", "4", "5", "6", "7", "8"]
    );
    assert_eq!(
        labels(0.0, 16.0),
        ["0", "2", "4", "6", "8", "10", "12", "14", "16"]
    );
    // Steps of 10^-4 are written out in decimals; below them, as a mantissa and a power.
    assert_eq!(labels(0.0, 1.2e-3)[1], "0.0002");
    assert_eq!(labels(0.0, 1.2e-4)[1], "2×10⁻⁵");
}

/// A band whose mean minus its error is below zero (the energy partition's rotational
/// temperature before any dimer forms) stays in the log decade of its mean: the axis spans
/// the data, not 19 decades.
#[test]
fn ranges_follow_the_data_and_not_the_bands() {
    let mut f = fig();
    f.series[0].band = vec![(0.1, -0.2, 1.8), (1.0, 1e-19, 0.12)];
    f.series.push(Series::new(
        "far reference",
        vec![(1e-6, 1e-12), (1e3, 1e9)],
        Style::Reference,
        0,
    ));
    let (sx, sy) = f.scales();
    assert!(sx.log && sy.log);
    // Data: x 0.1 .. 1, y 0.06 .. 0.8, with 5 % margins in log10.
    let span = 0.8f64.log10() - 0.06f64.log10();
    assert!(
        (sy.lo - (0.06f64.log10() - 0.05 * span)).abs() < 1e-12,
        "{sy:?}"
    );
    assert!((sy.hi - (0.8f64.log10() + 0.05 * span)).abs() < 1e-12);
    assert!((sx.data_share() - 1.0 / 1.1).abs() < 1e-12);
    // A band about y with error s spans y exp(+-s/y) on a log axis.
    let (l, h) = sy.band(0.05, 0.07).unwrap();
    let c = 0.06f64.log10();
    assert!((h - c - (1.0f64 / 6.0) / std::f64::consts::LN_10).abs() < 1e-12);
    assert!((c - l - (h - c)).abs() < 1e-12);
    let (l, _) = sy.band(-0.2, 1.8).unwrap();
    assert!(l.is_finite() && l > -2.0);
    // Still drawable.
    f.svg().unwrap();
}

#[test]
fn a_log_axis_over_less_than_a_factor_five_is_drawn_linear() {
    let mut f = fig();
    f.series.truncate(1);
    f.series[0].points = vec![(0.1, 0.8), (1.0, 0.5)];
    let (sx, sy) = f.scales();
    assert!(sx.log, "a factor 10 in x");
    assert!(!sy.log, "a factor 1.6 in y");
    // A 0 (which a log axis cannot show) does not make the factor: still linear.
    let mut z = f.clone();
    z.series[0].points.push((0.5, 0.0));
    assert!(!z.scales().1.log, "0.5 to 0.8 and a 0 in y");
    assert_eq!(
        sy.ticks.iter().map(|t| t.1.as_str()).collect::<Vec<_>>(),
        ["0.50", "0.55", "0.60", "0.65", "0.70", "0.75", "0.80"]
    );
}

/// The colour map at its five stops and between them, worked out by hand: halfway from
/// (68, 1, 84) to (59, 82, 139) is (63.5, 41.5, 111.5), rounded away from zero.
#[test]
fn viridis_by_hand() {
    let rgb = |f: f64| {
        let c = viridis(f);
        (c.0, c.1, c.2)
    };
    assert_eq!(rgb(0.0), (68, 1, 84));
    assert_eq!(rgb(0.25), (59, 82, 139));
    assert_eq!(rgb(0.5), (33, 145, 140));
    assert_eq!(rgb(0.75), (94, 201, 98));
    assert_eq!(rgb(1.0), (253, 231, 37));
    assert_eq!(rgb(0.125), (64, 42, 112));
    assert_eq!(rgb(0.875), (174, 216, 68));
    assert_eq!(rgb(-1.0), rgb(0.0), "clamped below");
    assert_eq!(rgb(7.0), rgb(1.0), "clamped above");
}

/// A point is inside a rectangle (edges included) only when both coordinates are.
#[test]
fn inside_needs_both_coordinates() {
    let r = (0.0, 1.0, 10.0, 20.0);
    assert!(inside((0.5, 15.0), r));
    assert!(inside((0.0, 10.0), r) && inside((1.0, 20.0), r), "edges");
    for p in [
        (2.0, 15.0),
        (-1.0, 15.0),
        (0.5, 25.0),
        (0.5, 5.0),
        (2.0, 25.0),
    ] {
        assert!(!inside(p, r), "{p:?}");
    }
}

#[test]
fn categories_sit_at_integers() {
    let mut f = fig();
    f.x = Axis::categories("film", vec!["thin".into(), "thick".into()]);
    f.series = vec![Series::new(
        "D_f",
        vec![(0.0, 2.0), (1.0, 1.9)],
        Style::Points,
        0,
    )];
    let (sx, _) = f.scales();
    assert_eq!((sx.lo, sx.hi), (-0.5, 1.5));
    assert_eq!(
        sx.ticks,
        [(0.0, "thin".to_string()), (1.0, "thick".to_string())]
    );
    assert!(f.csv().starts_with("series,film (thin thick),"));
}

#[test]
fn legend_labels_wrap_at_spaces() {
    assert_eq!(
        wrap("thin, phi 1.95 %, d_c 1.07, N 2000", 20, 2),
        ["thin, phi 1.95 %,", "d_c 1.07, N 2000"]
    );
    assert_eq!(wrap("short", 20, 2), ["short"]);
    let w = wrap("a b c d e f g h i j k l m n o p q r s t u v w x y z", 6, 2);
    assert_eq!(w, ["a b c", "d e f…"]);
    assert_eq!(wrap("averyveryverylongword", 8, 2), ["averyve…"]);
    // Words that fill a line exactly stay on it.
    assert_eq!(wrap("abc defg hi", 8, 2), ["abc defg", "hi"]);
}

#[test]
fn lines_and_polygons_are_cut_to_the_plot() {
    let r = (0.0, 1.0, 0.0, 1.0);
    let pieces = clip_polyline(
        &[(-1.0, 0.5), (0.5, 0.5), (0.5, 2.0), (0.7, 0.5), (0.9, 0.5)],
        r,
    );
    assert_eq!(pieces.len(), 2, "{pieces:?}");
    assert_eq!(pieces[0], [(0.0, 0.5), (0.5, 0.5), (0.5, 1.0)]);
    assert!((pieces[1][0].0 - (0.5 + 0.2 * 2.0 / 3.0)).abs() < 1e-12);
    assert_eq!(pieces[1][1..], [(0.7, 0.5), (0.9, 0.5)]);
    assert!(clip_polyline(&[(2.0, 2.0), (3.0, 3.0)], r).is_empty());
    // A segment parallel to an edge: dropped outside it, kept lying on it.
    assert!(clip_polyline(&[(0.2, 2.0), (0.8, 2.0)], r).is_empty());
    assert_eq!(
        clip_polyline(&[(0.2, 1.0), (0.8, 1.0)], r),
        [vec![(0.2, 1.0), (0.8, 1.0)]]
    );
    // A single point is kept where it is inside, and only there.
    assert_eq!(clip_polyline(&[(0.5, 0.5)], r), [vec![(0.5, 0.5)]]);
    assert!(clip_polyline(&[(2.0, 2.0)], r).is_empty());
    // A rectangle away from the origin: each edge's distance is measured from that edge.
    assert_eq!(
        clip_polyline(&[(1.0, 2.0), (5.0, 2.0)], (2.0, 4.0, 1.0, 3.0)),
        [vec![(2.0, 2.0), (4.0, 2.0)]]
    );
    assert_eq!(
        clip_polyline(&[(3.0, 0.0), (3.0, 5.0)], (2.0, 4.0, 1.0, 3.0)),
        [vec![(3.0, 1.0), (3.0, 3.0)]]
    );
    let area = |p: &[(f64, f64)]| {
        let twice: f64 = (0..p.len())
            .map(|k| {
                let (a, b) = (p[k], p[(k + 1) % p.len()]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum();
        twice.abs() / 2.0
    };
    let p = clip_polygon(&[(-1.0, -1.0), (2.0, -1.0), (2.0, 0.5), (-1.0, 0.5)], r);
    assert!((area(&p) - 0.5).abs() < 1e-12, "{p:?}");
    assert!(clip_polygon(&[(2.0, 2.0), (3.0, 2.0), (3.0, 3.0)], r).is_empty());
    // Slanted edges, cut by hand. The triangle (0, 1), (2, 3), (2, 1) right of x = 1: its
    // long edge crosses at (1, 2), leaving a trapezoid of sides 1 and 2 and width 1.
    let p = clip_polygon(&[(0.0, 1.0), (2.0, 3.0), (2.0, 1.0)], (1.0, 5.0, 0.0, 5.0));
    assert!((area(&p) - 1.5).abs() < 1e-12, "{p:?}");
    assert!(p.contains(&(1.0, 2.0)) && p.contains(&(1.0, 1.0)), "{p:?}");
    // The triangle (1, 0), (3, 2), (3, 0) above y = 1: the crossing is (2, 1), leaving a
    // right triangle of legs 1.
    let p = clip_polygon(&[(1.0, 0.0), (3.0, 2.0), (3.0, 0.0)], (0.0, 5.0, 1.0, 5.0));
    assert!((area(&p) - 0.5).abs() < 1e-12, "{p:?}");
    assert!(p.contains(&(2.0, 1.0)) && p.contains(&(3.0, 1.0)), "{p:?}");
    // The same triangle moved up by 1, above y = 2: the crossing (2, 2).
    let p = clip_polygon(&[(1.0, 1.0), (3.0, 3.0), (3.0, 1.0)], (0.0, 5.0, 2.0, 5.0));
    assert!((area(&p) - 0.5).abs() < 1e-12, "{p:?}");
    assert!(p.contains(&(2.0, 2.0)) && p.contains(&(3.0, 2.0)), "{p:?}");
    // And moved right by 1, right of x = 2: the crossing (2, 2) of the long edge.
    let p = clip_polygon(&[(1.0, 1.0), (3.0, 3.0), (3.0, 1.0)], (2.0, 5.0, 0.0, 5.0));
    assert!((area(&p) - 1.5).abs() < 1e-12, "{p:?}");
    assert!(p.contains(&(2.0, 2.0)) && p.contains(&(2.0, 1.0)), "{p:?}");
}

/// The text elements of an SVG: (x, y, text), in drawing order.
fn texts(svg: &str) -> Vec<(i32, i32, String)> {
    let attr = |tag: &str, name: &str| -> i32 {
        let key = format!(" {name}=\"");
        let at = tag
            .find(&key)
            .unwrap_or_else(|| panic!("no {name} in {tag}"))
            + key.len();
        tag[at..].split('"').next().unwrap().parse().unwrap()
    };
    svg.split("<text")
        .skip(1)
        .map(|t| {
            let (tag, rest) = t.split_once('>').unwrap();
            let body = rest.split("</text>").next().unwrap();
            (
                attr(tag, "x"),
                attr(tag, "y"),
                body.trim().replace("&amp;", "&"),
            )
        })
        .collect()
}

/// A linear axis stays linear over any factor; one value gets 10 % of itself either side
/// (1 either side of zero), a range 5 % of its span.
#[test]
fn linear_axes_stay_linear_and_their_margins_are_five_and_ten_percent() {
    let mut f = fig();
    f.x = Axis::lin("x");
    f.y = Axis::lin("y");
    f.series.truncate(1);
    f.series[0].band.clear();
    f.series[0].points = vec![(1.0, 5.0), (100.0, 5.0)];
    let (sx, sy) = f.scales();
    assert!(!sx.log && !sy.log, "a factor 100 on a linear axis");
    assert!((sx.lo - (1.0 - 0.05 * 99.0)).abs() < 1e-12, "{sx:?}");
    assert!((sx.hi - (100.0 + 0.05 * 99.0)).abs() < 1e-12, "{sx:?}");
    assert!(
        (sy.lo - 4.5).abs() < 1e-12 && (sy.hi - 5.5).abs() < 1e-12,
        "{sy:?}"
    );
    f.series[0].points = vec![(1.0, -20.0), (100.0, -20.0)];
    let (_, sy) = f.scales();
    assert!(
        (sy.lo + 22.0).abs() < 1e-12 && (sy.hi + 18.0).abs() < 1e-12,
        "{sy:?}"
    );
    f.series[0].points = vec![(1.0, 0.0), (100.0, 0.0)];
    let (_, sy) = f.scales();
    assert_eq!((sy.lo, sy.hi), (-1.0, 1.0));
}

/// A point's error bar is one more line in the SVG where its band has height, and none
/// where it has not.
#[test]
fn error_bars_are_drawn_where_the_band_has_height() {
    let lines = |band: Vec<(f64, f64, f64)>| {
        let mut f = fig();
        f.x = Axis::lin("x");
        f.y = Axis::lin("y");
        f.series = vec![Series {
            band,
            ..Series::new(
                "data",
                vec![(1.0, 1.0), (2.0, 2.0), (3.0, 1.5)],
                Style::Points,
                0,
            )
        }];
        f.svg().unwrap().matches("<polyline").count()
    };
    let none = lines(vec![]);
    assert_eq!(
        lines(vec![(1.0, 0.9, 1.1), (2.0, 1.8, 2.2), (3.0, 1.5, 1.5)]),
        none + 2,
        "two bars with height, one without"
    );
    assert_eq!(lines(vec![(1.0, 1.0, 1.0)]), none);
}

/// The test figure with a heat map of two cells, of mass `bottom` and `top`.
fn with_heat(bottom: f64, top: f64) -> Figure {
    let mut f = fig();
    f.heat = Some(Heat {
        cells: vec![(0.1, 0.5, 0.1, 0.5, bottom), (0.5, 1.0, 0.5, 0.8, top)],
        value_label: "mass".into(),
    });
    f
}

/// The heat map's colour bar is ticked in decades over a factor 1000 and in plain steps
/// over a factor 2.
#[test]
fn a_heat_bar_is_ticked_in_decades_only_over_a_wide_range() {
    let labels_from = |bottom: f64, top: f64| {
        let f = with_heat(bottom, top);
        // The colour bar's labels: to the right of the bar, in the panel.
        let svg = f.svg().unwrap();
        let plot = (Figure::SIZE.0 - Figure::PANEL) as i32;
        texts(&svg)
            .into_iter()
            .filter(|t| t.0 == plot + 34 + 8)
            .map(|t| t.2)
            .collect::<Vec<_>>()
    };
    let labels = |top: f64| labels_from(1.0, top);
    assert_eq!(labels(1000.0), ["1", "10", "100", "1000"]);
    let narrow = labels(2.0);
    assert!(narrow.len() >= 4, "{narrow:?}");
    let values: Vec<f64> = narrow.iter().map(|l| value_of(l)).collect();
    assert!(values.iter().all(|v| (1.0..=2.0).contains(v)), "{narrow:?}");
    assert!(values.windows(2).all(|w| w[1] > w[0]), "{narrow:?}");
    // The choice follows the factor (the span of the logarithms), not where it sits.
    let high = labels_from(1000.0, 2000.0);
    assert!(high.len() >= 4, "{high:?}");
    let values: Vec<f64> = high.iter().map(|l| value_of(l)).collect();
    assert!(
        values.iter().all(|v| (1000.0..=2000.0).contains(v)),
        "{high:?}"
    );
}

/// A figure of a heat map of mass alone, without series.
fn heat_only(cells: Vec<(f64, f64, f64, f64, f64)>) -> Figure {
    let mut f = fig();
    f.series.clear();
    f.heat = Some(Heat {
        cells,
        value_label: "mass".into(),
    });
    f
}

/// The figure drawn onto a pixel buffer (RGB, row by row).
fn pixels(f: &Figure) -> Vec<u8> {
    let (w, h) = Figure::SIZE;
    let mut buf = vec![0u8; (3 * w * h) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        f.draw(root).unwrap();
    }
    buf
}

/// How many pixels of colour `c` a drawn figure has in the columns `xs`.
fn count_in(buf: &[u8], xs: std::ops::Range<i32>, c: RGBColor) -> usize {
    (0..Figure::SIZE.1 as i32)
        .flat_map(|y| xs.clone().map(move |x| (x, y)))
        .filter(|&(x, y)| pixel(buf, x, y) == c)
        .count()
}

fn pixel(buf: &[u8], x: i32, y: i32) -> RGBColor {
    let k = 3 * (y as usize * Figure::SIZE.0 as usize + x as usize);
    RGBColor(buf[k], buf[k + 1], buf[k + 2])
}

/// A heat map without series: two cells of mass 5 and 50, each a decade square, and two
/// of mass 0 the same size beside them. The empty cells stay blank, so the lowest colour
/// covers as many pixels of the plot as the highest; drawn, the empty cells would take the
/// lowest colour (log10 0 is below the scale) and triple its pixels.
#[test]
fn heat_map_cells_of_mass_zero_are_not_drawn() {
    let buf = pixels(&heat_only(vec![
        (1.0, 10.0, 1.0, 10.0, 5.0),
        (10.0, 100.0, 10.0, 100.0, 50.0),
        (1.0, 10.0, 10.0, 100.0, 0.0),
        (10.0, 100.0, 1.0, 10.0, 0.0),
    ]));
    let plot = (Figure::SIZE.0 - Figure::PANEL) as i32;
    let count = |c: RGBColor| count_in(&buf, 0..plot, c);
    let (low, high) = (count(viridis(0.0)), count(viridis(1.0)));
    assert!(high > 10_000, "the cell of mass 50 covers {high} pixels");
    assert!(
        (low as f64 / high as f64 - 1.0).abs() < 0.1,
        "{low} pixels of the lowest colour, {high} of the highest"
    );
}

/// The colour bar is filled from its foot to its top, each row in the colour of its
/// height: the lowest value's at the foot, the highest's at the top, no row blank.
#[test]
fn the_colour_bar_is_filled_from_the_lowest_colour_to_the_highest() {
    let f = with_heat(1.0, 100.0);
    let buf = pixels(&f);
    // The bar: 20 pixels wide from 14 into the panel, 200 high from 58 down to 258.
    let x = (Figure::SIZE.0 - Figure::PANEL) as i32 + 24;
    let off = |a: RGBColor, b: RGBColor| {
        (a.0 as i32 - b.0 as i32).abs()
            + (a.1 as i32 - b.1 as i32).abs()
            + (a.2 as i32 - b.2 as i32).abs()
    };
    for y in 59..258 {
        let (c, want) = (pixel(&buf, x, y), viridis((258 - y) as f64 / 200.0));
        // A row's colour changes by at most 5 (in the sum of its three parts) a pixel.
        assert!(
            off(c, want) <= 16,
            "row {y} of the bar is {c:?}, not {want:?}"
        );
    }
    // Above the bar's frame, at 58, the panel stays white.
    assert_eq!(pixel(&buf, x, 57), WHITE, "the row above the bar");
}

/// The legend lists the labelled series that are not faint: an unlabelled series (a
/// guide without a name) and a faint one (a single seed behind its mean) are left out,
/// even when the faint one has a label.
#[test]
fn the_legend_lists_labelled_series_that_are_not_faint() {
    let mut f = fig();
    let pts = vec![(0.1, 0.5), (1.0, 0.1)];
    f.series = vec![
        Series::new("mean", pts.clone(), Style::Line, 0),
        Series::new("", pts.clone(), Style::Line, 1),
        Series {
            faint: true,
            ..Series::new("seed 1", pts.clone(), Style::Line, 2)
        },
        Series {
            faint: true,
            ..Series::new("", pts, Style::Line, 3)
        },
    ];
    let labels: Vec<&str> = f.legend().iter().map(|s| s.label.as_str()).collect();
    assert_eq!(labels, ["mean"]);
}

/// With a colour bar, the legend starts below it (30 pixels below its foot at 258).
#[test]
fn the_legend_follows_the_colour_bar() {
    let f = with_heat(1.0, 100.0);
    let svg = f.svg().unwrap();
    let label = f.legend()[0].label.clone();
    let at: Vec<i32> = texts(&svg)
        .into_iter()
        .filter(|t| t.2 == label)
        .map(|t| t.1)
        .collect();
    assert_eq!(at.len(), 1, "{label:?} drawn at {at:?}");
    assert!(
        (258 + 30..258 + 50).contains(&at[0]),
        "{label:?} at y = {}",
        at[0]
    );
}

/// Legend entries of two lines each stop where the next would run into the footer, and the
/// line that says how many are left fits above it too.
#[test]
fn the_legend_stops_above_the_footer_and_counts_the_rest() {
    let mut f = fig();
    // Four lines of footer: the entries' room then ends 13 pixels into the 34 of an entry.
    f.footer.push_str("\nsweep.sqlite");
    let label = "a label long enough to wrap onto a second line of the legend";
    f.series = (0..40)
        .map(|k| {
            Series::new(
                format!("{k} {label}"),
                vec![(0.1, 0.5), (1.0, 0.1)],
                Style::Line,
                k,
            )
        })
        .collect();
    let t = texts(&f.svg().unwrap());
    let plot = (Figure::SIZE.0 - Figure::PANEL) as i32;
    let entries: Vec<&(i32, i32, String)> = t.iter().filter(|t| t.0 == plot + 40).collect();
    assert!(
        entries.len() >= 4 && entries.len().is_multiple_of(2),
        "{entries:?}"
    );
    let shown = entries.len() / 2;
    let more = t
        .iter()
        .find(|t| t.2.starts_with("and ") && t.2.ends_with(" more (see the CSV)"))
        .expect("the line that counts the entries left");
    assert_eq!(more.2, format!("and {} more (see the CSV)", 40 - shown));
    let foot_top = Figure::SIZE.1 as i32 - 8 - 12 * 4;
    let last = entries.last().unwrap();
    assert!(more.1 >= last.1 + 15, "{more:?} under {last:?}");
    assert!(
        more.1 + 19 <= foot_top - 6,
        "{more:?} runs into the footer at {foot_top}"
    );
}

/// Exponents of ten are written with superscript digits, a minus only below zero.
#[test]
fn powers_of_ten_are_written_in_superscript() {
    assert_eq!(superscript(0), "⁰");
    assert_eq!(superscript(12), "¹²");
    assert_eq!(superscript(-3), "⁻³");
}

/// A line of exactly the width is kept whole; one character more is cut with an ellipsis.
#[test]
fn a_legend_line_of_exactly_the_width_is_not_cut() {
    assert_eq!(wrap("abcdefgh", 8, 2), ["abcdefgh"]);
    assert_eq!(wrap("abcdefghi", 8, 2), ["abcdefg…"]);
}

/// Each cell takes the colour of where its log value sits in the log range: over 1 to 100,
/// a cell of mass 10 takes the middle colour, over as many pixels as its decade square.
#[test]
fn a_heat_cell_is_coloured_by_its_log_value_in_the_log_range() {
    let buf = pixels(&heat_only(vec![
        (1.0, 10.0, 1.0, 10.0, 1.0),
        (10.0, 100.0, 10.0, 100.0, 100.0),
        (1.0, 10.0, 10.0, 100.0, 10.0),
    ]));
    let plot = (Figure::SIZE.0 - Figure::PANEL) as i32;
    let count = |c: RGBColor| count_in(&buf, 0..plot, c);
    let (low, mid, high) = (
        count(viridis(0.0)),
        count(viridis(0.5)),
        count(viridis(1.0)),
    );
    assert!(high > 10_000, "the cell of mass 100 covers {high} pixels");
    for (name, n) in [("lowest", low), ("middle", mid)] {
        assert!(
            (n as f64 / high as f64 - 1.0).abs() < 0.1,
            "{n} pixels of the {name} colour, {high} of the highest"
        );
    }
}

/// A circle, a triangle and a square, one point each at x = 0.1, 0.3 and 0.9 (colours 1,
/// 2 and 3).
fn three_markers() -> Vec<Series> {
    [Marker::Circle, Marker::Triangle, Marker::Square]
        .into_iter()
        .enumerate()
        .map(|(k, marker)| Series {
            marker,
            ..Series::new(
                format!("{k}"),
                vec![(0.1 * 3f64.powi(k as i32), 0.5)],
                Style::Points,
                k + 1,
            )
        })
        .collect()
}

/// Points are drawn as markers of about one size: a triangle (whose area is smaller for
/// the same radius) is drawn one pixel larger than a circle, so that it covers at least
/// three quarters of a circle's pixels (44 of 49; at the circle's radius it would cover
/// 28), and no marker more than twice a circle's.
#[test]
fn the_three_markers_cover_alike_areas() {
    let mut f = fig();
    f.series = three_markers();
    // Two points span the axes; the markers lie between them.
    f.series.push(Series::new(
        "",
        vec![(0.05, 0.1), (2.0, 2.0)],
        Style::Reference,
        0,
    ));
    let buf = pixels(&f);
    let plot = (Figure::SIZE.0 - Figure::PANEL) as i32;
    let count = |k: usize| count_in(&buf, 0..plot, color(k));
    let (circle, triangle, square) = (count(1), count(2), count(3));
    assert!(circle >= 30, "a circle of radius 4 covers {circle} pixels");
    assert!(
        triangle as f64 >= 0.75 * circle as f64 && triangle <= 2 * circle,
        "a triangle covers {triangle} pixels, a circle {circle}"
    );
    assert!(
        square >= circle && square <= 2 * circle,
        "a square {square}, a circle {circle}"
    );
}

/// One-line entries each need the room of the line that would count them, so that line
/// never stands in for a single entry: with any number of entries, each is drawn or
/// counted, and "and 1 more" is never written.
#[test]
fn the_legend_never_counts_a_single_entry_it_had_room_for() {
    let plot = (Figure::SIZE.0 - Figure::PANEL) as i32;
    let mut counted = 0;
    // Footers of three to six lines move the room's end over 12-pixel steps; with four,
    // the 22nd entry fills it to the last pixel.
    for extra in 0..4 {
        for n in 1..=30 {
            let mut f = fig();
            f.footer.push_str(&"\nmore".repeat(extra));
            f.series = (0..n)
                .map(|k| Series::new(format!("{k}"), vec![(0.1, 0.5), (1.0, 0.1)], Style::Line, k))
                .collect();
            let t = texts(&f.svg().unwrap());
            let shown = t.iter().filter(|t| t.0 == plot + 40).count();
            let more = t
                .iter()
                .find_map(|t| {
                    t.2.strip_prefix("and ")?
                        .strip_suffix(" more (see the CSV)")
                })
                .map_or(0, |m| m.parse::<usize>().unwrap());
            let what = format!("{n} entries, {extra} more footer lines");
            // Every legend line, with its 4 pixels of space, ends above the footer's room.
            let room = Figure::SIZE.1 as i32 - 8 - 12 * (3 + extra as i32) - 6;
            for l in t
                .iter()
                .filter(|t| t.0 == plot + 40 || t.2.starts_with("and "))
            {
                assert!(l.1 + 19 <= room, "{what}: {l:?} past {room}");
            }
            assert_eq!(shown + more, n, "{what}: {shown} shown, {more} counted");
            assert_ne!(more, 1, "{what}: the last is counted, not drawn");
            // Four footer lines end the room at 520 - 8 - 4 x 12 - 6 = 458 = 40 + 22 x 19:
            // 22 entries of 19 pixels from 40 fill it to the last pixel, all drawn.
            if extra == 1 && n == 22 {
                assert_eq!((shown, more), (22, 0), "{what}: room for all of them");
            }
            counted += (more > 0) as usize;
        }
    }
    assert!(counted > 0, "30 entries overflow the legend");
}

/// Each axis is labelled at its scale's ticks: every tick label is drawn in the SVG.
#[test]
fn the_axes_are_labelled_at_their_ticks() {
    // The test figure (log axes), and one with a linear x up to 3e7.
    let mut wide = fig();
    wide.x = Axis::lin("x");
    wide.series[0].points = vec![(1.0e7, 0.8), (3.0e7, 0.06)];
    wide.series[0].band.clear();
    wide.series[1].points = vec![(1.0e7, 0.81), (2.0e7, 0.25)];
    for f in [fig(), wide] {
        let svg = f.svg().unwrap();
        let drawn: Vec<String> = texts(&svg).into_iter().map(|t| t.2).collect();
        let (sx, sy) = f.scales();
        assert!(sx.ticks.len() >= 2 && sy.ticks.len() >= 2);
        for (_, label) in sx.ticks.iter().chain(&sy.ticks) {
            assert!(
                drawn.contains(label),
                "no tick label {label:?} in {drawn:?}"
            );
        }
    }
}

/// A heat map whose cells are all of mass 0 has no colour bar: the legend starts at the
/// top of the panel.
#[test]
fn a_heat_map_without_mass_has_no_colour_bar() {
    let svg = with_heat(0.0, 0.0).svg().unwrap();
    assert!(!svg.contains("mass (log scale)"));
    let plot = (Figure::SIZE.0 - Figure::PANEL) as i32;
    let first = texts(&svg).into_iter().find(|t| t.0 == plot + 40).unwrap();
    assert_eq!(first.1, 40, "{first:?}");
}

/// The colour bar's tick labels sit at their heights: over 10 to 10^4, "10" beside the
/// bar's foot (258) and "10000" beside its top (58), each label 6 pixels above its tick.
#[test]
fn the_colour_bar_labels_sit_at_their_values() {
    let svg = with_heat(10.0, 10_000.0).svg().unwrap();
    let plot = (Figure::SIZE.0 - Figure::PANEL) as i32;
    let at: Vec<(i32, String)> = texts(&svg)
        .into_iter()
        .filter(|t| t.0 == plot + 34 + 8)
        .map(|t| (t.1, t.2))
        .collect();
    let y = |label: &str| {
        at.iter()
            .find(|t| t.1 == label)
            .unwrap_or_else(|| panic!("no label {label:?} in {at:?}"))
            .0
    };
    let (foot, top) = (y("10"), y("10000"));
    assert!((foot - (258 - 6)).abs() <= 1, "10 at {foot}");
    assert!((top - (58 - 6)).abs() <= 1, "10000 at {top}");
}

/// On a linear axis a band is drawn as it is, and not at all with an end that is not
/// finite; the data's share of the axis is 1 with a single value (drawn in the middle)
/// and 1 / 1.1 for a spread (5 % margins either side).
#[test]
fn linear_bands_need_both_ends_and_the_data_share_follows_the_margins() {
    let mut f = fig();
    f.series.truncate(1);
    f.series[0].points = vec![(0.1, 0.8), (1.0, 0.5)];
    let (sx, sy) = f.scales();
    assert!(!sy.log);
    assert_eq!(sy.band(0.5, 0.6), Some((0.5, 0.6)));
    assert_eq!(sy.band(0.5, f64::INFINITY), None);
    assert_eq!(sy.band(f64::NAN, 0.6), None);
    assert!(
        (sy.data_share() - 1.0 / 1.1).abs() < 1e-12,
        "{}",
        sy.data_share()
    );
    assert!(sx.log && (sx.data_share() - 1.0 / 1.1).abs() < 1e-12);
    f.series[0].points = vec![(0.5, 0.5)];
    let (sx, sy) = f.scales();
    assert_eq!((sx.data_share(), sy.data_share()), (1.0, 1.0));
}

/// The footer's lines are drawn in order, 12 pixels apart, the last 20 pixels above the
/// figure's foot.
#[test]
fn the_footer_reads_top_to_bottom_at_the_foot_of_the_panel() {
    let f = fig();
    let t = texts(&f.svg().unwrap());
    let y = |line: &str| t.iter().find(|t| t.2 == line).expect(line).1;
    let ys: Vec<i32> = f.footer.lines().map(y).collect();
    assert_eq!(ys.len(), 3);
    assert_eq!(ys[1] - ys[0], 12, "{ys:?}");
    assert_eq!(ys[2] - ys[1], 12, "{ys:?}");
    assert_eq!(ys[2], Figure::SIZE.1 as i32 - 8 - 12, "{ys:?}");
}

/// A line's standard-error band is drawn as a pale polygon (opacity 0.18) behind it, and
/// only where the series has a band.
#[test]
fn a_band_is_drawn_as_a_pale_polygon() {
    let pale = |f: &Figure| f.svg().unwrap().matches("opacity=\"0.18\"").count();
    let mut f = fig();
    assert_eq!(pale(&f), 1);
    f.series[0].band.clear();
    assert_eq!(pale(&f), 0);
}

/// A dodged series is drawn shifted by its share of the x axis: 0.1 of an axis from 0.95
/// to 2.05 (the data 1 to 2 with 5 % margins) is 0.11 in x.
#[test]
fn a_dodged_series_is_drawn_shifted_by_its_share_of_the_axis() {
    let mut f = fig();
    f.x = Axis::lin("x");
    f.y = Axis::lin("y");
    let at = |x: f64, dodge: f64, color: usize| Series {
        dodge,
        ..Series::new(format!("{color}"), vec![(x, 0.5)], Style::Points, color)
    };
    f.series = vec![at(1.0, 0.0, 1), at(1.0, 0.1, 2), at(2.0, 0.0, 3)];
    let buf = pixels(&f);
    let plot = (Figure::SIZE.0 - Figure::PANEL) as i32;
    let centre = |k: usize| {
        let xs: Vec<i32> = (0..Figure::SIZE.1 as i32)
            .flat_map(|y| (0..plot).map(move |x| (x, y)))
            .filter(|&(x, y)| pixel(&buf, x, y) == color(k))
            .map(|(x, _)| x)
            .collect();
        assert!(!xs.is_empty(), "no marker of colour {k}");
        xs.iter().sum::<i32>() as f64 / xs.len() as f64
    };
    let (a, b, c) = (centre(1), centre(2), centre(3));
    // The dodged series' error bar is drawn through its marker: the pixels of its colour
    // well above and below the marker sit at the marker's x.
    let mut g = f.clone();
    g.series[1].band = vec![(1.0, 0.2, 0.8)];
    let buf = pixels(&g);
    let rows: Vec<i32> = (0..Figure::SIZE.1 as i32)
        .filter(|&y| (0..plot).any(|x| pixel(&buf, x, y) == color(2)))
        .collect();
    let (top, foot) = (rows[0], *rows.last().unwrap());
    assert!(foot - top > 40, "the bar spans {top} to {foot}");
    let bar: Vec<i32> = (0..plot)
        .filter(|&x| pixel(&buf, x, top + 2) == color(2))
        .collect();
    assert!(!bar.is_empty());
    let bar_x = bar.iter().sum::<i32>() as f64 / bar.len() as f64;
    assert!(
        (bar_x - b).abs() <= 1.5,
        "the bar at x = {bar_x}, the marker at {b}"
    );
    let per_unit = c - a;
    assert!(
        ((b - a) / per_unit - 0.11).abs() < 0.01,
        "shifted {} px for {per_unit} px a unit",
        b - a
    );
}

/// A value in plot coordinates: log10 on a log axis, where only positive finite values
/// have a place; itself on a linear axis, where any finite value has.
#[test]
fn plot_coordinates_exist_for_positive_values_on_log_axes_and_finite_ones_on_linear() {
    assert_eq!(plot_coordinate(true, 100.0), Some(2.0));
    assert_eq!(plot_coordinate(true, 0.0), None);
    assert_eq!(plot_coordinate(true, -1.0), None);
    assert_eq!(plot_coordinate(true, f64::INFINITY), None);
    assert_eq!(plot_coordinate(false, -1.5), Some(-1.5));
    assert_eq!(plot_coordinate(false, 0.0), Some(0.0));
    assert_eq!(plot_coordinate(false, f64::NAN), None);
}

/// A solid line is one polyline; a dashed one is drawn as many short ones.
#[test]
fn solid_lines_are_one_polyline_and_dashed_ones_many() {
    let polylines = |style: Style| {
        let mut f = fig();
        f.series = vec![Series::new("a", vec![(0.1, 0.5), (1.0, 0.1)], style, 0)];
        f.svg().unwrap().matches("<polyline").count()
    };
    let (solid, dashed) = (polylines(Style::Line), polylines(Style::Dashed));
    assert!(dashed > solid + 5, "{solid} solid, {dashed} dashed");
}

/// A log axis holding one drawable value (the other point's y is not a number, so only
/// x = 1 is drawn) spans half a decade either side of it.
#[test]
fn a_single_value_on_a_log_axis_gets_half_a_decade_either_side() {
    let mut f = fig();
    f.series.truncate(1);
    f.series[0].band.clear();
    f.series[0].points = vec![(1.0, 0.5), (10.0, f64::NAN)];
    let (sx, _) = f.scales();
    assert!(sx.log);
    assert_eq!((sx.lo, sx.hi), (-0.5, 0.5));
}

/// Each legend entry's sample line is drawn level with the middle of its first line of
/// text (7 pixels below the text's top), from 8 to 34 pixels into the panel; the text
/// wraps at 34 characters.
#[test]
fn a_legend_entry_is_its_sample_line_beside_its_wrapped_label() {
    let mut f = fig();
    let long = "a label of more than thirty-four characters, to wrap";
    f.series[0].label = long.into();
    let svg = f.svg().unwrap();
    let plot = (Figure::SIZE.0 - Figure::PANEL) as i32;
    let t = texts(&svg);
    let lines: Vec<&(i32, i32, String)> = t.iter().filter(|t| t.0 == plot + 40).collect();
    assert_eq!(lines[0].2, "a label of more than thirty-four");
    assert_eq!(lines[1].2, "characters, to wrap");
    let y = lines[0].1 + 7;
    let sample = format!("points=\"{},{y} {},{y} \"", plot + 8, plot + 34);
    assert!(svg.contains(&sample), "no {sample} in the legend");
}

/// Data lines are drawn 2 pixels wide, references 1.
#[test]
fn data_lines_are_two_pixels_wide_and_references_one() {
    let svg = fig().svg().unwrap();
    let data = format!("stroke=\"{}\" stroke-width=\"2\"", hex(color(0)));
    assert!(svg.contains(&data), "no {data}");
    assert!(svg.contains("stroke=\"#000000\" stroke-width=\"1\""));
    assert!(!svg.contains("stroke-width=\"0\""));
}

fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// The legend draws each marker at its size: a square of 8 by 8 pixels, a circle of
/// radius 4, a triangle of size 5.
#[test]
fn the_legend_draws_each_marker_at_its_size() {
    let mut f = fig();
    f.series = three_markers();
    let buf = pixels(&f);
    let plot = (Figure::SIZE.0 - Figure::PANEL) as i32;
    let count = |k: usize| count_in(&buf, plot..Figure::SIZE.0 as i32, color(k));
    let (circle, triangle, square) = (count(1), count(2), count(3));
    assert_eq!(square, 64, "the square");
    assert!((40..=60).contains(&circle), "the circle: {circle}");
    assert!((25..=60).contains(&triangle), "the triangle: {triangle}");
}

/// A marker dodged past the plot's edge is left out, and its error bar with it.
#[test]
fn a_marker_dodged_past_the_edge_is_left_out_with_its_error_bar() {
    let mut f = fig();
    f.x = Axis::lin("x");
    f.y = Axis::lin("y");
    f.series = vec![
        Series::new("a", vec![(1.0, 0.5), (2.0, 0.5)], Style::Points, 1),
        Series {
            dodge: 0.2,
            band: vec![(2.0, 0.2, 0.8)],
            ..Series::new("b", vec![(2.0, 0.5)], Style::Points, 2)
        },
    ];
    let svg = f.svg().unwrap();
    let b = hex(color(2));
    // Only the legend's marker has the colour.
    assert_eq!(svg.matches(&b).count(), 1, "{b} in {svg}");
}

/// Heat cells of mass 0 do not widen the axes: the plot spans the cells with mass.
#[test]
fn heat_cells_of_mass_zero_do_not_set_the_ranges() {
    let f = heat_only(vec![
        (1.0, 10.0, 1.0, 10.0, 5.0),
        (100.0, 1000.0, 100.0, 1000.0, 0.0),
    ]);
    let (sx, sy) = f.scales();
    assert!(sx.hi < 1.5 && sy.hi < 1.5, "x to {}, y to {}", sx.hi, sy.hi);
}

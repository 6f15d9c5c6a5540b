//! Axes: ticks and their labels, ranges, margins, log and linear scales.

use super::*;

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

/// Exponents of ten are written with superscript digits, a minus only below zero.
#[test]
fn powers_of_ten_are_written_in_superscript() {
    assert_eq!(superscript(0), "⁰");
    assert_eq!(superscript(12), "¹²");
    assert_eq!(superscript(-3), "⁻³");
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

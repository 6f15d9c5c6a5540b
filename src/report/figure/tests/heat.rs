//! Heat maps: the colour map, the cells, the colour bar and its ticks.

use super::*;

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

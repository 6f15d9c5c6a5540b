//! What is drawn in the plot: lines, bands, error bars, markers, clipping, dodging.

use super::*;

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

/// Data lines are drawn 2 pixels wide, references 1.
#[test]
fn data_lines_are_two_pixels_wide_and_references_one() {
    let svg = fig().svg().unwrap();
    let data = format!("stroke=\"{}\" stroke-width=\"2\"", hex(color(0)));
    assert!(svg.contains(&data), "no {data}");
    assert!(svg.contains("stroke=\"#000000\" stroke-width=\"1\""));
    assert!(!svg.contains("stroke-width=\"0\""));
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

//! The figure's tests, by concern in the modules below; here the figures and pixel readers
//! they share, and the tests of the figure as a whole (files, palette, emptiness, footer).

use super::clip::*;
use super::draw::*;
use super::scale::*;
use super::*;
use plotters::prelude::*;

mod axes;
mod heat;
mod legend;
mod marks;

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

/// The test figure with a heat map of two cells, of mass `bottom` and `top`.
fn with_heat(bottom: f64, top: f64) -> Figure {
    let mut f = fig();
    f.heat = Some(Heat {
        cells: vec![(0.1, 0.5, 0.1, 0.5, bottom), (0.5, 1.0, 0.5, 0.8, top)],
        value_label: "mass".into(),
    });
    f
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

fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

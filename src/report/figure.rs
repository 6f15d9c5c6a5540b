//! A figure as data (series of points, error bands, reference lines, a heat map), drawn to SVG
//! and PNG with plotters, and written as the CSV of exactly what is plotted.
//!
//! Log axes are drawn as linear axes over log10 of the data, labelled with the values: one
//! drawing routine serves every combination of log and linear axes.

use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

/// Figures are drawn in this font, shipped in `assets/` (no system fonts needed).
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

pub(crate) fn register_font() {
    REGISTER.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| ())
            .expect("the shipped font parses");
    });
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    Line,
    Dashed,
    Points,
    /// A closed form or reference slope: thin, black, dashed.
    Reference,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// (x, low, high): a standard-error band, drawn shaded.
    pub band: Vec<(f64, f64, f64)>,
    pub style: Style,
    /// Index into the palette.
    pub color: usize,
}

impl Series {
    pub fn new(
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        style: Style,
        color: usize,
    ) -> Series {
        Series {
            label: label.into(),
            points,
            band: vec![],
            style,
            color,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub label: String,
    pub log: bool,
}

impl Axis {
    pub fn lin(label: &str) -> Axis {
        Axis {
            label: label.into(),
            log: false,
        }
    }
    pub fn log(label: &str) -> Axis {
        Axis {
            label: label.into(),
            log: true,
        }
    }
}

/// Cells (x0, x1, y0, y1, value) of a heat map, coloured by value on a log scale.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Heat {
    pub cells: Vec<(f64, f64, f64, f64, f64)>,
    pub value_label: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// File stem: `NAME.svg`, `NAME.png`, `NAME.csv`.
    pub name: String,
    pub title: String,
    /// What the figure shows and how to read it (shown under it in the page).
    pub caption: String,
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series>,
    pub heat: Option<Heat>,
}

const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The viridis colour map at f in [0, 1], interpolated between five of its colours.
fn viridis(f: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = f.clamp(0.0, 1.0) * 4.0;
    let k = (x.floor() as usize).min(3);
    let u = x - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * u).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

pub fn color(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

fn tx(axis: &Axis, v: f64) -> Option<f64> {
    if axis.log {
        (v > 0.0 && v.is_finite()).then(|| v.log10())
    } else {
        v.is_finite().then_some(v)
    }
}

/// A value for a tick label, three significant digits.
fn tick(axis: &Axis, v: f64) -> String {
    let x = if axis.log { 10f64.powf(v) } else { v };
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e5).contains(&a) {
        format!("{x:.1e}")
    } else {
        let digits = (2 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

impl Figure {
    /// Whether anything would be drawn.
    pub fn is_empty(&self) -> bool {
        self.heat.as_ref().is_none_or(|h| h.cells.is_empty())
            && self
                .series
                .iter()
                .filter(|s| s.style != Style::Reference)
                .all(|s| s.points.is_empty())
    }

    /// The data range in plot coordinates, padded by 3 %.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        let mut add = |x: f64, y: f64| {
            if let (Some(a), Some(b)) = (tx(&self.x, x), tx(&self.y, y)) {
                x0 = x0.min(a);
                x1 = x1.max(a);
                y0 = y0.min(b);
                y1 = y1.max(b);
            }
        };
        for s in self.series.iter().filter(|s| s.style != Style::Reference) {
            for &(x, y) in &s.points {
                add(x, y);
            }
            for &(x, lo, hi) in &s.band {
                add(x, lo);
                add(x, hi);
            }
        }
        if let Some(h) = &self.heat {
            for &(a, b, c, d, _) in &h.cells {
                add(a, c);
                add(b, d);
            }
        }
        if !x0.is_finite() {
            return ((0.0, 1.0), (0.0, 1.0));
        }
        let pad = |a: f64, b: f64| {
            let w = if b > a { b - a } else { a.abs().max(1.0) * 0.1 };
            (a - 0.03 * w, b + 0.03 * w)
        };
        (pad(x0, x1), pad(y0, y1))
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        register_font();
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        let (xa, ya) = (self.x.clone(), self.y.clone());
        chart
            .configure_mesh()
            .x_desc(&self.x.label)
            .y_desc(&self.y.label)
            .x_label_formatter(&|v| tick(&xa, *v))
            .y_label_formatter(&|v| tick(&ya, *v))
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        if let Some(h) = &self.heat {
            let vals: Vec<f64> = h.cells.iter().map(|c| c.4).filter(|v| *v > 0.0).collect();
            let (lo, hi) = vals
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v.log10()), b.max(v.log10()))
                });
            let span = (hi - lo).max(1e-12);
            let rects = h
                .cells
                .iter()
                .filter(|c| c.4 > 0.0)
                .filter_map(|&(a, b, c, d, v)| {
                    let (a, b, c, d) = (
                        tx(&self.x, a)?,
                        tx(&self.x, b)?,
                        tx(&self.y, c)?,
                        tx(&self.y, d)?,
                    );
                    let f = (v.log10() - lo) / span;
                    let col = viridis(f);
                    Some(Rectangle::new([(a, c), (b, d)], col.filled()))
                });
            chart.draw_series(rects).map_err(e)?;
        }
        for s in &self.series {
            let c = if s.style == Style::Reference {
                BLACK
            } else {
                color(s.color)
            };
            if !s.band.is_empty() {
                let upper: Vec<(f64, f64)> = s
                    .band
                    .iter()
                    .filter_map(|&(x, _, h)| Some((tx(&self.x, x)?, tx(&self.y, h)?)))
                    .collect();
                let lower: Vec<(f64, f64)> = s
                    .band
                    .iter()
                    .rev()
                    .filter_map(|&(x, l, _)| Some((tx(&self.x, x)?, tx(&self.y, l)?)))
                    .collect();
                let poly: Vec<(f64, f64)> = upper.into_iter().chain(lower).collect();
                if poly.len() >= 3 {
                    chart
                        .draw_series(std::iter::once(Polygon::new(poly, c.mix(0.18).filled())))
                        .map_err(e)?;
                }
            }
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .filter_map(|&(x, y)| Some((tx(&self.x, x)?, tx(&self.y, y)?)))
                .collect();
            let label = s.label.clone();
            let labelled = !label.is_empty();
            match s.style {
                Style::Line => {
                    let a = chart
                        .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                        .map_err(e)?;
                    if labelled {
                        a.label(label).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                        });
                    }
                }
                Style::Dashed | Style::Reference => {
                    let w = if s.style == Style::Reference { 1 } else { 2 };
                    let a = chart
                        .draw_series(DashedLineSeries::new(pts, 6, 4, c.stroke_width(w)))
                        .map_err(e)?;
                    if labelled {
                        // Two dashes, as the series is drawn.
                        a.label(label).legend(move |(x, y)| {
                            EmptyElement::at((x, y))
                                + PathElement::new(vec![(0, 0), (7, 0)], c.stroke_width(w))
                                + PathElement::new(vec![(11, 0), (18, 0)], c.stroke_width(w))
                        });
                    }
                }
                Style::Points => {
                    let a = chart
                        .draw_series(pts.into_iter().map(|p| Circle::new(p, 2, c.filled())))
                        .map_err(e)?;
                    if labelled {
                        a.label(label)
                            .legend(move |(x, y)| Circle::new((x + 9, y), 3, c.filled()));
                    }
                }
            }
        }
        if self.series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(200, 200, 200))
                .label_font(("sans-serif", 12))
                .position(self.legend_corner(((x0, x1), (y0, y1))))
                .draw()
                .map_err(e)?;
        }
        root.present().map_err(e)?;
        Ok(())
    }

    /// The corner of the plot (in its outer thirds) holding the fewest data points.
    fn legend_corner(&self, ((x0, x1), (y0, y1)): ((f64, f64), (f64, f64))) -> SeriesLabelPosition {
        let mut n = [0usize; 4]; // upper right, upper left, lower right, lower left
        let (xs, ys) = ((x1 - x0) / 3.0, (y1 - y0) / 3.0);
        for s in self.series.iter().filter(|s| s.style != Style::Reference) {
            for &(x, y) in &s.points {
                let (Some(a), Some(b)) = (tx(&self.x, x), tx(&self.y, y)) else {
                    continue;
                };
                let (right, left, up, down) = (a > x1 - xs, a < x0 + xs, b > y1 - ys, b < y0 + ys);
                n[0] += (right && up) as usize;
                n[1] += (left && up) as usize;
                n[2] += (right && down) as usize;
                n[3] += (left && down) as usize;
            }
        }
        let k = (0..4).min_by_key(|&k| (n[k], k)).unwrap_or(0);
        [
            SeriesLabelPosition::UpperRight,
            SeriesLabelPosition::UpperLeft,
            SeriesLabelPosition::LowerRight,
            SeriesLabelPosition::LowerLeft,
        ][k]
            .clone()
    }

    pub const SIZE: (u32, u32) = (760, 520);

    pub fn svg(&self) -> Result<String, String> {
        let mut out = String::new();
        {
            let root = SVGBackend::with_string(&mut out, Self::SIZE).into_drawing_area();
            self.draw(root)?;
        }
        Ok(out)
    }

    pub fn png(&self, path: &Path) -> Result<(), String> {
        let root = BitMapBackend::new(path, Self::SIZE).into_drawing_area();
        self.draw(root)
    }

    /// The plotted data: one row per point (`series,x,y,y_low,y_high`), in data units; heat map
    /// cells as `x0,x1,y0,y1,value`.
    pub fn csv(&self) -> String {
        let q = |s: &str| {
            if s.contains([',', '"', '\n']) {
                format!("\"{}\"", s.replace('"', "\"\""))
            } else {
                s.to_string()
            }
        };
        let mut out = String::new();
        if let Some(h) = &self.heat {
            out += &format!("x0,x1,y0,y1,{}\n", q(&h.value_label));
            for c in &h.cells {
                out += &format!("{:?},{:?},{:?},{:?},{:?}\n", c.0, c.1, c.2, c.3, c.4);
            }
            if self.series.is_empty() {
                return out;
            }
            out += "\n";
        }
        out += &format!(
            "series,{},{},y_low,y_high\n",
            q(&self.x.label),
            q(&self.y.label)
        );
        for s in &self.series {
            let band: std::collections::HashMap<u64, (f64, f64)> = s
                .band
                .iter()
                .map(|&(x, l, h)| (x.to_bits(), (l, h)))
                .collect();
            for &(x, y) in &s.points {
                let (l, h) = band
                    .get(&x.to_bits())
                    .map_or((String::new(), String::new()), |(l, h)| {
                        (format!("{l:?}"), format!("{h:?}"))
                    });
                out += &format!("{},{x:?},{y:?},{l},{h}\n", q(&s.label));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        }
    }

    #[test]
    fn svg_png_and_csv() {
        let f = fig();
        let svg = f.svg().unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("T against t") && svg.contains("<polyline")
        );
        let dir = tempfile::tempdir().unwrap();
        let png = dir.path().join("t.png");
        f.png(&png).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let csv = f.csv();
        assert!(
            csv.starts_with("series,t / t0,T / T0,y_low,y_high\n"),
            "{csv}"
        );
        assert!(csv.contains("phi = 1.95 %,0.1,0.8,0.7,0.9\n"), "{csv}");
        assert!(csv.contains("closed form,0.5,0.25,,\n"), "{csv}");
        assert!(!f.is_empty());
    }

    #[test]
    fn tick_labels() {
        let log = Axis::log("x");
        assert_eq!(tick(&log, 0.0), "1");
        assert_eq!(tick(&log, -2.0), "0.01");
        assert_eq!(tick(&log, 0.5), "3.16");
        assert_eq!(tick(&Axis::lin("x"), 2.5), "2.5");
        assert_eq!(tick(&Axis::lin("x"), 120000.0), "1.2e5");
    }
}

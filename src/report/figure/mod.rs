//! A figure as data (series of points, error bands or bars, reference lines, a heat map), its
//! axes laid out ([`Scale`]: range, ticks, labels), drawn to SVG, PNG and PDF, and written as the
//! CSV of exactly what is plotted.
//!
//! - Log axes are drawn as linear axes over log10 of the data. They are labelled at decades
//!   (1, 2 and 5 times a power of ten when fewer than two decades are in view), with light minor
//!   lines at 2..9. A log axis over less than a factor 5 of data is drawn linear: it would show
//!   at most one labelled tick. Linear axes step by 1, 2 or 5 times a power of ten.
//! - Ranges come from the data (points and heat map cells) with a 5 % margin, never from bands,
//!   error bars or reference lines, which are clipped to the range. On a log axis a band or bar
//!   of mean y and standard error s spans y exp(+-s/y), so it never reaches zero.
//! - The legend and the colour bar sit in a panel right of the plot: they never cover data.

mod clip;
mod draw;
mod scale;
#[cfg(test)]
mod tests;

pub use draw::DrawError;
pub(crate) use draw::{plot_error, png_bytes, register_font};
pub use scale::Scale;

use plotters::style::{BLACK, RGBColor};

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    Line,
    Dashed,
    /// Markers, with error bars where the series has a band.
    Points,
    /// A closed form or reference slope: thin, black, dashed, cut to the data's range.
    Reference,
    /// A value the data should show (the theory's, the paper's): drawn as a reference, but
    /// inside the range, so that the distance of the data from it can be read.
    Expected,
}

/// The marker of a [`Style::Points`] series.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Marker {
    #[default]
    Circle,
    Triangle,
    Square,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// (x, y - s, y + s): a standard error s about the mean y, drawn as a shaded band (lines)
    /// or error bars (points).
    pub band: Vec<(f64, f64, f64)>,
    pub style: Style,
    /// Index into the palette.
    pub color: usize,
    pub marker: Marker,
    /// Drawn pale, behind the rest, and left out of the legend (raw data behind their means).
    pub faint: bool,
    /// Markers and error bars drawn shifted by this share of the x axis, so that series at the
    /// same x do not hide each other (the CSV keeps the true x).
    pub dodge: f64,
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
            marker: Marker::Circle,
            faint: false,
            dodge: 0.0,
        }
    }

    /// References and expected values are black; data take their palette colour.
    fn ink(&self) -> RGBColor {
        if matches!(self.style, Style::Reference | Style::Expected) {
            BLACK
        } else {
            color(self.color)
        }
    }

    /// Line width: data 2, references and expected values 1.
    fn stroke(&self) -> u32 {
        if matches!(self.style, Style::Reference | Style::Expected) {
            1
        } else {
            2
        }
    }

    fn in_legend(&self) -> bool {
        !self.label.is_empty() && !self.faint
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub label: String,
    pub log: bool,
    /// Names of the integer positions 0, 1, ... on a categorical axis (film, boundary).
    pub categories: Vec<String>,
}

impl Axis {
    pub fn lin(label: &str) -> Axis {
        Axis {
            label: label.into(),
            log: false,
            categories: vec![],
        }
    }
    pub fn log(label: &str) -> Axis {
        Axis {
            log: true,
            ..Axis::lin(label)
        }
    }
    pub fn categories(label: &str, names: Vec<String>) -> Axis {
        Axis {
            categories: names,
            ..Axis::lin(label)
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
    /// File stem: `NAME.svg`, `NAME.png`, `NAME.pdf`, `NAME.csv`.
    pub name: String,
    pub title: String,
    /// What the figure shows and how to read it (shown under it in the page).
    pub caption: String,
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series>,
    pub heat: Option<Heat>,
    /// Lines drawn small at the foot of the panel: the command, build and date of the figure.
    pub footer: String,
}

/// Okabe and Ito's colour-blind-safe palette (black is kept for references), then two greys.
const PALETTE: [RGBColor; 9] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(230, 159, 0),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(240, 228, 66),
    RGBColor(110, 110, 110),
    RGBColor(170, 170, 170),
];

pub fn color(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

impl Figure {
    /// Whether anything would be drawn.
    pub fn is_empty(&self) -> bool {
        self.heat.as_ref().is_none_or(|h| h.cells.is_empty())
            && self
                .series
                .iter()
                .filter(|s| !matches!(s.style, Style::Reference | Style::Expected))
                .all(|s| s.points.is_empty())
    }

    /// The data's (x, y) pairs that set the ranges: points of every series but the references,
    /// and the corners of heat map cells.
    fn data_points(&self) -> Vec<(f64, f64)> {
        let mut out: Vec<(f64, f64)> = self
            .series
            .iter()
            .filter(|s| !matches!(s.style, Style::Reference | Style::Expected))
            .flat_map(|s| s.points.iter().copied())
            .collect();
        // An expected value sets the y range only (its line spans whatever x the plot has).
        let xs: Vec<f64> = out.iter().map(|p| p.0).collect();
        for s in self.series.iter().filter(|s| s.style == Style::Expected) {
            for &(_, y) in &s.points {
                out.extend(xs.first().map(|&x| (x, y)));
            }
        }
        if let Some(h) = &self.heat {
            for &(a, b, c, d, v) in &h.cells {
                if v > 0.0 {
                    out.push((a, c));
                    out.push((b, d));
                }
            }
        }
        out
    }

    /// Entries of the legend (labelled series, in order).
    fn legend(&self) -> Vec<&Series> {
        self.series.iter().filter(|s| s.in_legend()).collect()
    }

    /// The plotted data: one row per point (`series,x,y,y_low,y_high`), in data units; heat map
    /// cells as `x0,x1,y0,y1,value`.
    pub fn csv(&self) -> String {
        // RFC 4180, as `sweep export` writes its CSV: a field with a comma, a quote or a line
        // break (either half of CRLF) is quoted.
        let q = |s: &str| {
            if s.contains([',', '"', '\n', '\r']) {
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
        let name = |a: &Axis| {
            if a.categories.is_empty() {
                q(&a.label)
            } else {
                q(&format!("{} ({})", a.label, a.categories.join(" ")))
            }
        };
        out += &format!(
            "series,{},{},y_low,y_high\n",
            name(&self.x),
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

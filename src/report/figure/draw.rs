//! A figure drawn with plotters: to SVG text, to PNG bytes, and its SVG converted to PDF. No
//! file is touched here (`write.rs` writes what these return).

use super::clip::{clip_polygon, clip_polyline, inside};
use super::scale::{LOG_MIN_FACTOR, Ticked, heat_range, lin_ticks, log_ticks};
use super::{Figure, Marker, Scale, Style};
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::sync::Once;

/// Figures are drawn in this font, shipped in `assets/` (no system fonts needed).
static FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

pub(crate) fn register_font() {
    REGISTER.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| ())
            .expect("the shipped font parses");
    });
}

/// The viridis colour map at f in [0, 1], interpolated between five of its colours.
pub(super) fn viridis(f: f64) -> RGBColor {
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

/// Why a figure or a picture could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum DrawError {
    /// What plotters said (its error is generic over the backend, so it is kept as text).
    #[error("{0}")]
    Plot(String),
    #[error("cannot encode the PNG: {0}")]
    Png(#[from] image::ImageError),
    #[error("cannot read the figure's SVG: {0}")]
    Svg(#[from] svg2pdf::usvg::Error),
    #[error("cannot convert the SVG to PDF: {0}")]
    Pdf(svg2pdf::ConversionError),
}

/// A plotters error as a [`DrawError`].
pub(crate) fn plot_error<E: std::error::Error + Send + Sync>(
    e: DrawingAreaErrorKind<E>,
) -> DrawError {
    DrawError::Plot(e.to_string())
}

impl Figure {
    pub(super) fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        register_font();
        let e = plot_error::<DB::ErrorType>;
        root.fill(&WHITE).map_err(e)?;
        let (sx, sy) = self.scales();
        let (plot, panel) = root.split_horizontally(Self::SIZE.0 - Self::PANEL);
        let (xr, yr) = (Ticked::of(&sx), Ticked::of(&sy));
        let mut chart = ChartBuilder::on(&plot)
            .caption(&self.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(68)
            .build_cartesian_2d(xr, yr)
            .map_err(e)?;
        let label_of = |s: &Scale, v: f64| {
            s.ticks
                .iter()
                .find(|t| (t.0 - v).abs() <= 1e-9 * (1.0 + v.abs()))
                .map_or(String::new(), |t| t.1.clone())
        };
        let (lx, ly) = (sx.clone(), sy.clone());
        chart
            .configure_mesh()
            .x_desc(&self.x.label)
            .y_desc(&self.y.label)
            .x_label_formatter(&|v| label_of(&lx, *v))
            .y_label_formatter(&|v| label_of(&ly, *v))
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15))
            .bold_line_style(RGBColor(215, 215, 215))
            .light_line_style(RGBColor(240, 240, 240))
            .draw()
            .map_err(e)?;
        let rect = (sx.lo, sx.hi, sy.lo, sy.hi);
        if let Some(h) = &self.heat {
            let (lo, hi) = heat_range(h);
            let span = (hi - lo).max(1e-12);
            let cells: Vec<_> = h
                .cells
                .iter()
                .filter(|c| c.4 > 0.0)
                .filter_map(|&(a, b, c, d, v)| {
                    let (a, b) = (sx.to_plot(a)?, sx.to_plot(b)?);
                    let (c, d) = (sy.to_plot(c)?, sy.to_plot(d)?);
                    let poly = clip_polygon(&[(a, c), (b, c), (b, d), (a, d)], rect);
                    (poly.len() >= 3)
                        .then(|| Polygon::new(poly, viridis((v.log10() - lo) / span).filled()))
                })
                .collect();
            chart.draw_series(cells).map_err(e)?;
        }
        // Faint series first, then bands, then lines and markers.
        let order = self
            .series
            .iter()
            .filter(|s| s.faint)
            .chain(self.series.iter().filter(|s| !s.faint));
        for s in order {
            let c = s.ink();
            let plotted = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
                pts.iter()
                    .filter_map(|&(x, y)| Some((sx.to_plot(x)?, sy.to_plot(y)?)))
                    .collect()
            };
            // (x, low, high) in plot coordinates.
            let bars: Vec<(f64, f64, f64)> = s
                .band
                .iter()
                .filter_map(|&(x, l, h)| {
                    let (l, h) = sy.band(l, h)?;
                    Some((sx.to_plot(x)?, l, h))
                })
                .collect();
            match s.style {
                Style::Points => {
                    let shift = s.dodge * (sx.hi - sx.lo);
                    let pts: Vec<(f64, f64)> = plotted(&s.points)
                        .into_iter()
                        .map(|(x, y)| (x + shift, y))
                        .filter(|p| inside(*p, rect))
                        .collect();
                    let bars: Vec<(f64, f64, f64)> =
                        bars.iter().map(|&(x, l, h)| (x + shift, l, h)).collect();
                    let style = if s.faint {
                        c.mix(0.22).filled()
                    } else {
                        c.filled()
                    };
                    let size = if s.faint { 2 } else { 4 };
                    if !s.faint {
                        for &(x, l, h) in bars.iter().filter(|b| b.0 >= rect.0 && b.0 <= rect.1) {
                            let (l, h) = (l.max(rect.2), h.min(rect.3));
                            if h > l {
                                chart
                                    .draw_series(std::iter::once(PathElement::new(
                                        vec![(x, l), (x, h)],
                                        c.stroke_width(1),
                                    )))
                                    .map_err(e)?;
                            }
                        }
                    }
                    for p in pts {
                        match s.marker {
                            Marker::Circle => chart
                                .draw_series(std::iter::once(Circle::new(p, size, style)))
                                .map(|_| ()),
                            Marker::Triangle => chart
                                .draw_series(std::iter::once(TriangleMarker::new(
                                    p,
                                    size + 1,
                                    style,
                                )))
                                .map(|_| ()),
                            Marker::Square => chart
                                .draw_series(std::iter::once(
                                    EmptyElement::at(p)
                                        + Rectangle::new([(-size, -size), (size, size)], style),
                                ))
                                .map(|_| ()),
                        }
                        .map_err(e)?;
                    }
                }
                Style::Line | Style::Dashed | Style::Reference | Style::Expected => {
                    if bars.len() >= 2 {
                        let poly: Vec<(f64, f64)> = bars
                            .iter()
                            .map(|b| (b.0, b.2))
                            .chain(bars.iter().rev().map(|b| (b.0, b.1)))
                            .collect();
                        let poly = clip_polygon(&poly, rect);
                        if poly.len() >= 3 {
                            chart
                                .draw_series(std::iter::once(Polygon::new(
                                    poly,
                                    c.mix(0.18).filled(),
                                )))
                                .map_err(e)?;
                        }
                    }
                    let w = s.stroke();
                    let line = if s.faint { c.mix(0.3) } else { c.to_rgba() };
                    for piece in clip_polyline(&plotted(&s.points), rect) {
                        if s.style == Style::Line {
                            chart
                                .draw_series(LineSeries::new(piece, line.stroke_width(w)))
                                .map_err(e)?;
                        } else {
                            chart
                                .draw_series(DashedLineSeries::new(
                                    piece,
                                    6,
                                    4,
                                    line.stroke_width(w),
                                ))
                                .map_err(e)?;
                        }
                    }
                }
            }
        }
        self.draw_panel(&panel).map_err(e)?;
        root.present().map_err(e)?;
        Ok(())
    }

    /// The panel right of the plot: the colour bar of a heat map, then the legend.
    fn draw_panel<DB: DrawingBackend>(
        &self,
        panel: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let text = ("sans-serif", 12).into_font().color(&BLACK);
        let mut y = 40i32;
        if let Some(h) = self
            .heat
            .as_ref()
            .filter(|h| h.cells.iter().any(|c| c.4 > 0.0))
        {
            let (lo, hi) = heat_range(h);
            let (top, bottom, x0, x1) = (y + 18, y + 218, 14, 34);
            panel.draw(&Text::new(
                format!("{} (log scale)", h.value_label),
                (8, y),
                text.clone(),
            ))?;
            let steps = 100;
            for k in 0..steps {
                let f = k as f64 / steps as f64;
                let (a, b) = (
                    bottom - ((bottom - top) as f64 * (f + 1.0 / steps as f64)).round() as i32,
                    bottom - ((bottom - top) as f64 * f).round() as i32,
                );
                panel.draw(&Rectangle::new([(x0, a), (x1, b)], viridis(f).filled()))?;
            }
            panel.draw(&Rectangle::new(
                [(x0, top), (x1, bottom)],
                RGBColor(120, 120, 120).stroke_width(1),
            ))?;
            let span = (hi - lo).max(1e-12);
            let (ticks, _) = if hi - lo >= LOG_MIN_FACTOR.log10() {
                log_ticks(lo, hi)
            } else {
                (
                    lin_ticks(10f64.powf(lo), 10f64.powf(hi))
                        .into_iter()
                        .filter(|t| t.0 > 0.0)
                        .map(|(v, l)| (v.log10(), l))
                        .collect(),
                    vec![],
                )
            };
            for (v, label) in ticks {
                let py = bottom - ((v - lo) / span * (bottom - top) as f64).round() as i32;
                panel.draw(&PathElement::new(vec![(x1, py), (x1 + 5, py)], BLACK))?;
                panel.draw(&Text::new(label, (x1 + 8, py - 6), text.clone()))?;
            }
            y = bottom + 30;
        }
        // The footer's lines at the foot of the panel; the legend stops above them.
        let foot: Vec<&str> = self.footer.lines().collect();
        let grey = ("sans-serif", 10)
            .into_font()
            .color(&RGBColor(110, 110, 110));
        let foot_top = Self::SIZE.1 as i32 - 8 - 12 * foot.len() as i32;
        for (k, line) in foot.iter().enumerate() {
            panel.draw(&Text::new(
                line.to_string(),
                (8, foot_top + 12 * k as i32),
                grey.clone(),
            ))?;
        }
        let entries = self.legend();
        let max_chars = ((Self::PANEL as i32 - 46) / 6) as usize;
        for (k, s) in entries.iter().enumerate() {
            let lines = wrap(&s.label, max_chars, 2).len() as i32;
            // Room for this entry and, if more follow, the line that says so.
            let need = 15 * lines + 4 + if k + 1 < entries.len() { 19 } else { 0 };
            if y + need > foot_top - 6 {
                panel.draw(&Text::new(
                    format!("and {} more (see the CSV)", entries.len() - k),
                    (8, y),
                    text.clone(),
                ))?;
                break;
            }
            let c = s.ink();
            let mid = y + 7;
            match s.style {
                Style::Line => panel.draw(&PathElement::new(
                    vec![(8, mid), (34, mid)],
                    c.stroke_width(2),
                ))?,
                Style::Dashed | Style::Reference | Style::Expected => {
                    let w = s.stroke();
                    panel.draw(&PathElement::new(
                        vec![(8, mid), (16, mid)],
                        c.stroke_width(w),
                    ))?;
                    panel.draw(&PathElement::new(
                        vec![(21, mid), (29, mid)],
                        c.stroke_width(w),
                    ))?;
                }
                Style::Points => match s.marker {
                    Marker::Circle => panel.draw(&Circle::new((21, mid), 4, c.filled()))?,
                    Marker::Triangle => {
                        panel.draw(&TriangleMarker::new((21, mid), 5, c.filled()))?
                    }
                    Marker::Square => {
                        panel.draw(&Rectangle::new([(17, mid - 4), (25, mid + 4)], c.filled()))?
                    }
                },
            }
            for line in wrap(&s.label, max_chars, 2) {
                panel.draw(&Text::new(line, (40, y), text.clone()))?;
                y += 15;
            }
            y += 4;
        }
        Ok(())
    }

    /// Width and height of every figure, in pixels (the plot, then the panel of its legend).
    pub const SIZE: (u32, u32) = (900, 520);
    /// Width of the legend panel.
    pub const PANEL: u32 = 250;

    pub fn svg(&self) -> Result<String, DrawError> {
        let mut out = String::new();
        {
            let root = SVGBackend::with_string(&mut out, Self::SIZE).into_drawing_area();
            self.draw(root)?;
        }
        Ok(out)
    }

    /// The figure as the bytes of a PNG file.
    pub fn png(&self) -> Result<Vec<u8>, DrawError> {
        let (w, h) = Self::SIZE;
        let mut rgb = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, Self::SIZE).into_drawing_area();
            self.draw(root)?;
        }
        png_bytes(&rgb, Self::SIZE)
    }

    /// The figure's SVG as a PDF, its text kept as text in the shipped font (embedded), for
    /// LaTeX.
    pub fn pdf(svg: &str) -> Result<Vec<u8>, DrawError> {
        use std::sync::{Arc, OnceLock};
        use svg2pdf::usvg::fontdb::{Database, Source};
        // The shipped font, parsed once and shared by every figure's conversion.
        static FONTS: OnceLock<Arc<Database>> = OnceLock::new();
        let fonts = FONTS.get_or_init(|| {
            let mut db = Database::new();
            db.load_font_source(Source::Binary(Arc::new(FONT)));
            db.set_sans_serif_family("DejaVu Sans");
            Arc::new(db)
        });
        let opt = svg2pdf::usvg::Options {
            fontdb: fonts.clone(),
            font_family: "DejaVu Sans".into(),
            ..Default::default()
        };
        let tree = svg2pdf::usvg::Tree::from_str(svg, &opt)?;
        svg2pdf::to_pdf(
            &tree,
            svg2pdf::ConversionOptions::default(),
            svg2pdf::PageOptions::default(),
        )
        .map_err(DrawError::Pdf)
    }
}

/// An RGB buffer encoded as PNG, as plotters' own file output encodes it (the `image`
/// crate's PNG encoder with its defaults).
pub(crate) fn png_bytes(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, DrawError> {
    use image::ImageEncoder;
    let mut out = vec![];
    image::codecs::png::PngEncoder::new(&mut out).write_image(rgb, w, h, image::ColorType::Rgb8)?;
    Ok(out)
}

/// A legend label in lines of at most `width` characters, broken after commas where it can be,
/// at most `lines` of them (the last cut with an ellipsis).
pub(super) fn wrap(label: &str, width: usize, lines: usize) -> Vec<String> {
    let mut out: Vec<String> = vec![];
    let mut cur = String::new();
    for word in label.split_inclusive(' ') {
        if !cur.is_empty() && cur.chars().count() + word.trim_end().chars().count() > width {
            out.push(cur.trim_end().to_string());
            cur = String::new();
        }
        cur += word;
    }
    if !cur.trim().is_empty() {
        out.push(cur.trim_end().to_string());
    }
    if out.len() > lines {
        out.truncate(lines);
        let last = &mut out[lines - 1];
        *last = last
            .chars()
            .take(width.saturating_sub(1))
            .chain(['…'])
            .collect();
    }
    for l in &mut out {
        if l.chars().count() > width {
            *l = l
                .chars()
                .take(width.saturating_sub(1))
                .chain(['…'])
                .collect();
        }
    }
    out
}

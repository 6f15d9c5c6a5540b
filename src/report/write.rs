//! Writing a report: every figure drawn (SVG, PNG, PDF) with its CSV, the pictures of the gas, and
//! the page, into one folder. The only part of the report that touches files.

use super::ReportError;
use super::data::Data;
use super::figure::Figure;
use super::figures::figures_of;
use super::load::Input;
use super::points::Point;
use super::table::{ExponentRow, table_of};
use super::{html, picture};
use std::collections::HashMap;
use std::path::Path;

/// What `write` produced.
#[derive(Debug)]
pub struct Written {
    pub figures: usize,
    pub empty: Vec<String>,
    pub files: Vec<std::path::PathBuf>,
}

/// Draws every figure (SVG, PNG, PDF, CSV) into `out` and writes `out/index.html`.
pub fn write(input: &Input, out: &Path) -> Result<Written, ReportError> {
    // One index of the input (samples by job, fits by name, the points) for figures and table.
    let data = Data::new(input);
    let figs = figures_of(&data);
    write_figures(input, &data.points, figs, &table_of(&data), out)
}

/// Draws `figs` (SVG, PNG, PDF, CSV) into `out`, with the pictures of the input's frames, and
/// writes `out/index.html` with the exponent table of `points`.
pub(super) fn write_figures(
    input: &Input,
    points: &[Point],
    figs: Vec<Figure>,
    table: &[ExponentRow],
    out: &Path,
) -> Result<Written, ReportError> {
    std::fs::create_dir_all(out).map_err(|e| ReportError::io(out, e))?;
    let mut files = vec![];
    let mut empty = vec![];
    let mut pngs = vec![];
    let io = ReportError::io;
    use rayon::prelude::*;
    // Per figure: (SVG, PNG bytes, PDF bytes), or why it could not be drawn.
    type Files = Result<(String, Vec<u8>, Vec<u8>), ReportError>;
    let drawn: Vec<Files> = figs
        .par_iter()
        .map(|f| {
            let draw = |source| ReportError::Draw {
                figure: f.name.clone(),
                source,
            };
            let svg = f.svg().map_err(draw)?;
            let png = f.png().map_err(draw)?;
            let pdf = Figure::pdf(&svg).map_err(draw)?;
            Ok((svg, png, pdf))
        })
        .collect();
    for (f, r) in figs.iter().zip(drawn) {
        let (svg, png, pdf) = r?;
        for (ext, bytes) in [
            ("svg", svg.into_bytes()),
            ("pdf", pdf),
            ("csv", f.csv().into_bytes()),
        ] {
            let p = out.join(format!("{}.{ext}", f.name));
            std::fs::write(&p, bytes).map_err(|e| io(&p, e))?;
            files.push(p);
        }
        let p = out.join(format!("{}.png", f.name));
        std::fs::write(&p, &png).map_err(|e| io(&p, e))?;
        files.push(p);
        if f.is_empty() {
            empty.push(f.name.clone());
        }
        pngs.push(png);
    }
    // Pictures of the gas: gas_<job>_<k>.png.
    let mut pictures = vec![];
    let mut t0: HashMap<&str, (f64, String)> = HashMap::new();
    for p in points {
        for j in &p.done {
            t0.insert(j.as_str(), (p.t0_theory, p.label.clone()));
        }
    }
    // Per frame: (file name, caption, PNG bytes), or why it could not be drawn.
    type Drawn = Result<(String, String, Vec<u8>), ReportError>;
    let drawn: Vec<Drawn> = input
        .frames
        .par_iter()
        .enumerate()
        .map(|(k, (job, t, bytes))| {
            let frame =
                crate::analysis::frame::Frame::decode(bytes).map_err(|e| ReportError::Frame {
                    job: job.clone(),
                    message: e.to_string(),
                })?;
            let (t0, label) = t0.get(job.as_str()).cloned().unwrap_or((1.0, job.clone()));
            let title = picture::title(&frame, t / t0);
            let name = format!("gas_{}_{k}.png", &job[..job.len().min(8)]);
            let png = picture::render(&frame, &title).map_err(|source| ReportError::Draw {
                figure: name.clone(),
                source,
            })?;
            Ok((name, format!("{label}: {title}"), png))
        })
        .collect();
    for d in drawn {
        let (name, caption, png) = d?;
        let p = out.join(&name);
        std::fs::write(&p, &png).map_err(|e| io(&p, e))?;
        files.push(p);
        pictures.push((name, caption, png));
    }
    let page = html::page(input, points, &figs, &pngs, table, &pictures);
    let p = out.join("index.html");
    std::fs::write(&p, page).map_err(|e| io(&p, e))?;
    files.push(p);
    Ok(Written {
        figures: figs.len(),
        empty,
        files,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::frame::Frame;
    use crate::report::fixtures::{input_of, job};

    /// A stored frame of a finished job becomes a picture on the page, its caption naming the
    /// point and the time in units of the point's t0 (t = 150 with t0 = 100 is 1.50 t0).
    #[test]
    fn each_frame_becomes_a_picture_captioned_with_its_time_in_t0() {
        let frame = Frame {
            t: 150.0,
            l: 10.0,
            pbc: [true; 3],
            r: vec![[2.0, 2.0, 2.0], [3.0, 2.0, 2.0]],
            v: vec![[0.0; 3]; 2],
            cluster: vec![0, 0],
            coordination: vec![1, 1],
        };
        let mut input = input_of(vec![job("abcdefghij")]);
        input.frames = vec![("abcdefghij".into(), 150.0, frame.encode())];
        let dir = tempfile::tempdir().unwrap();
        let written = write(&input, dir.path()).unwrap();
        let picture = dir.path().join("gas_abcdefgh_0.png");
        assert!(written.files.contains(&picture), "{:?}", written.files);
        let png = std::fs::read(&picture).unwrap();
        assert!(png.starts_with(b"\x89PNG"), "a PNG");
        let page = std::fs::read_to_string(dir.path().join("index.html")).unwrap();
        assert!(
            page.contains("t = 1.50 t0, largest cluster 100.0 %"),
            "the caption: {}",
            page.lines()
                .filter(|l| l.contains("t0, largest"))
                .collect::<String>()
        );
    }
}

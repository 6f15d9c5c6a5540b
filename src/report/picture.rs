//! Pictures of the gas: a frame seen from above (orthographic projection along z), particles as
//! shaded discs drawn far to near, the largest cluster grey, other clusters coloured by cluster,
//! free particles (mass 1) pale.

use super::figure::{DrawError, color, plot_error};
use crate::analysis::frame::Frame;
use crate::sim::D;
use plotters::prelude::*;

pub const SIZE: u32 = 420;

fn shade(c: RGBColor, f: f64) -> RGBColor {
    let s = |x: u8| (x as f64 * f).round().clamp(0.0, 255.0) as u8;
    RGBColor(s(c.0), s(c.1), s(c.2))
}

fn toward_white(c: RGBColor, f: f64) -> RGBColor {
    let s = |x: u8| (x as f64 + (255.0 - x as f64) * f).round() as u8;
    RGBColor(s(c.0), s(c.1), s(c.2))
}

/// The height of the title's strip above the picture, in pixels.
const TITLE: u32 = 24;

/// `frame` drawn with `title` above it, as the bytes of a PNG file.
pub fn render(frame: &Frame, title: &str) -> Result<Vec<u8>, DrawError> {
    let size = (SIZE, SIZE + TITLE);
    let mut rgb = vec![0u8; (3 * size.0 * size.1) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw(frame, title, &root)?;
    }
    super::figure::png_bytes(&rgb, size)
}

/// Draws `frame` with `title` above it onto `root`, a SIZE wide and SIZE + TITLE high area.
fn draw<DB: DrawingBackend>(
    frame: &Frame,
    title: &str,
    root: &DrawingArea<DB, plotters::coord::Shift>,
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    super::figure::register_font();
    let e = plot_error::<DB::ErrorType>;
    root.fill(&WHITE).map_err(e)?;
    root.draw(&Text::new(
        title.to_string(),
        (6, 4),
        ("sans-serif", 14).into_font(),
    ))
    .map_err(e)?;
    let scale = SIZE as f64 / frame.l;
    let radius = ((D / 2.0) * scale).max(1.0);
    let mass = frame.cluster_mass();
    let largest = frame.largest();
    let mut order: Vec<usize> = (0..frame.len()).collect();
    let pos: Vec<[f64; 3]> = (0..frame.len()).map(|i| frame.wrapped(i)).collect();
    order.sort_by(|&a, &b| pos[a][2].total_cmp(&pos[b][2]));
    let r = radius.round() as i32;
    for i in order {
        let p = pos[i];
        let (x, y) = (
            (p[0] * scale) as i32,
            TITLE as i32 + ((frame.l - p[1]) * scale) as i32,
        );
        let base = if Some(frame.cluster[i]) == largest && mass[i] > 1 {
            RGBColor(150, 150, 150)
        } else if mass[i] == 1 {
            RGBColor(215, 220, 235)
        } else {
            // The palette's seven colours without its greys (grey marks the largest cluster),
            // stepped by three so that clusters of neighbouring labels differ.
            color((frame.cluster[i] as usize * 3 + 3) % 7)
        };
        // Nearer (higher z) is brighter.
        let depth = 0.65 + 0.35 * (p[2] / frame.l).clamp(0.0, 1.0);
        let c = shade(base, depth);
        root.draw(&Circle::new((x, y), r, c.filled())).map_err(e)?;
        if r >= 3 {
            root.draw(&Circle::new((x, y), r, shade(c, 0.7).stroke_width(1)))
                .map_err(e)?;
            let h = (r as f64 / 3.0).round() as i32;
            root.draw(&Circle::new(
                (x - h, y - h),
                (r / 2).max(1),
                toward_white(c, 0.45).filled(),
            ))
            .map_err(e)?;
        }
    }
    root.present().map_err(e)?;
    Ok(())
}

/// A picture's title: its time in units of t0 and the largest cluster's share of the gas.
pub(super) fn title(frame: &Frame, t_over_t0: f64) -> String {
    let largest = frame.cluster_mass().into_iter().max().unwrap_or(0);
    format!(
        "t = {t_over_t0:.2} t0, largest cluster {:.1} %",
        100.0 * largest as f64 / frame.len().max(1) as f64
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `frame` drawn without a title into an RGB buffer, SIZE by SIZE + TITLE pixels.
    fn drawn(frame: &Frame) -> Vec<u8> {
        let mut buf = vec![0u8; (3 * SIZE * (SIZE + TITLE)) as usize];
        {
            let root =
                BitMapBackend::with_buffer(&mut buf, (SIZE, SIZE + TITLE)).into_drawing_area();
            draw(frame, "", &root).unwrap();
        }
        buf
    }

    /// Free particles (each its own cluster, at rest) at `r` in a periodic box of side 10.
    fn free(r: Vec<[f32; 3]>) -> Frame {
        let n = r.len();
        Frame {
            t: 0.0,
            l: 10.0,
            pbc: [true; 3],
            r,
            v: vec![[0.0; 3]; n],
            cluster: (0..n as u32).collect(),
            coordination: vec![0; n],
        }
    }

    /// The colour at pixel (x, y) of an RGB buffer SIZE pixels wide.
    fn at(buf: &[u8], x: u32, y: u32) -> (u8, u8, u8) {
        let k = 3 * (y * SIZE + x) as usize;
        (buf[k], buf[k + 1], buf[k + 2])
    }

    /// The view is from above: x to the right, y up. A free particle (of radius 84 pixels) at
    /// x = L/4, y = 3L/4 in a box of side 10 is drawn around pixel (105, 24 + 105) of the 420
    /// by 420 square under the title strip; the places it would be with x or y mirrored, or at
    /// the left or top edge, stay white.
    #[test]
    fn a_particle_is_drawn_where_it_is_seen_from_above() {
        let frame = free(vec![[2.5, 7.5, 5.0]]);
        let buf = drawn(&frame);
        const WHITE_PIXEL: (u8, u8, u8) = (255, 255, 255);
        assert_ne!(at(&buf, 105, 24 + 105), WHITE_PIXEL, "the particle");
        for (x, y, what) in [
            (315, 24 + 105, "x mirrored"),
            (105, 24 + 315, "y mirrored"),
            (2, 24 + 105, "the left edge"),
            (105, 26, "the top edge"),
        ] {
            assert_eq!(at(&buf, x, y), WHITE_PIXEL, "{what} is white");
        }
    }

    /// The largest cluster is grey and every other cluster of two or more has a colour (no
    /// grey), with seven neighbouring labels in seven different colours; free particles are
    /// pale. Read at each disc's centre, which its highlight covers.
    #[test]
    fn the_largest_cluster_is_grey_and_the_others_coloured() {
        // Clusters 0 to 6 of two particles, cluster 7 of three (the largest), one free particle
        // (cluster 8), on a grid of spacing two diameters in a box of side 16 diameters.
        let mut cluster: Vec<u32> = (0..7).flat_map(|c| [c, c]).collect();
        cluster.extend([7, 7, 7, 8]);
        let d = D as f32;
        let at_grid = |k: usize| {
            [
                d + 2.0 * d * (k % 8) as f32,
                d + 2.0 * d * (k / 8) as f32,
                8.0 * d,
            ]
        };
        let frame = Frame {
            t: 0.0,
            l: 16.0 * D,
            pbc: [true; 3],
            r: (0..cluster.len()).map(at_grid).collect(),
            v: vec![[0.0; 3]; cluster.len()],
            coordination: vec![1; cluster.len()],
            cluster,
        };
        let buf = drawn(&frame);
        let scale = SIZE as f64 / frame.l;
        let centre = |i: usize| {
            let p = frame.r[i];
            let x = (p[0] as f64 * scale) as u32;
            let y = TITLE + ((frame.l - p[1] as f64) * scale) as u32;
            at(&buf, x, y)
        };
        let grey = |c: (u8, u8, u8)| c.0 == c.1 && c.1 == c.2;
        let mut colours = vec![];
        for c in 0..7 {
            let (a, b) = (centre(2 * c), centre(2 * c + 1));
            assert_eq!(a, b, "both particles of cluster {c}");
            assert!(!grey(a), "cluster {c} is coloured: {a:?}");
            colours.push(a);
        }
        for (i, a) in colours.iter().enumerate() {
            assert!(
                !colours[i + 1..].contains(a),
                "cluster {i}'s colour repeats"
            );
        }
        // Label c takes palette colour (3c + 3) mod 7, so that pictures of one frame are the
        // same on every build: clusters 0, 1 and 2 are colours 3, 6 and 2, shaded for
        // halfway up the box (0.825) and lightened by the highlight.
        for (c, k) in [(0, 3), (1, 6), (2, 2)] {
            let want = toward_white(shade(color(k), 0.825), 0.45);
            assert_eq!(colours[c], (want.0, want.1, want.2), "cluster {c}");
        }
        for i in 14..17 {
            assert!(
                grey(centre(i)),
                "the largest cluster is grey: {:?}",
                centre(i)
            );
        }
        assert_ne!(
            centre(17),
            centre(14),
            "a free particle is not the largest's grey"
        );
    }

    /// Depth is drawn as brightness: a free particle's pale blue (215, 220, 235) is shaded to
    /// 0.65 of itself at the bottom of the box (z = 0) and kept whole at the top, then lightened
    /// 45 % toward white by the highlight that covers the disc's centre: (192, 193, 199) far,
    /// (233, 236, 244) near. Halfway up the box, the shade is halfway between: 0.825.
    #[test]
    fn nearer_particles_are_drawn_brighter() {
        let frame = free(vec![[2.5, 7.5, 0.0], [7.5, 2.5, 9.999], [7.5, 7.5, 5.0]]);
        let buf = drawn(&frame);
        assert_eq!(at(&buf, 105, 24 + 105), (192, 193, 199), "far");
        assert_eq!(at(&buf, 315, 24 + 315), (233, 236, 244), "near");
        // (215, 220, 235) * 0.825 = (177.375, 181.5, 193.875), rounded (177, 182, 194); then 45 %
        // of the way to 255: (212.10, 214.85, 221.45), rounded (212, 215, 221).
        assert_eq!(at(&buf, 315, 24 + 105), (212, 215, 221), "halfway");
    }

    /// The title gives the time in t0 and the largest cluster's share: three of four
    /// particles in cluster 0 is 75 %.
    #[test]
    fn a_pictures_title_gives_the_time_and_the_largest_clusters_share() {
        let mut frame = free(vec![
            [1.0, 1.0, 1.0],
            [2.0, 1.0, 1.0],
            [3.0, 1.0, 1.0],
            [8.0; 3],
        ]);
        frame.cluster = vec![0, 0, 0, 3];
        assert_eq!(title(&frame, 1.5), "t = 1.50 t0, largest cluster 75.0 %");
    }

    /// The highlight sits up and to the left of the disc's centre, a third of the radius
    /// away (28 pixels for a radius of 84): a pixel 60 left of the centre and 28 up is in
    /// it, one 30 right and 10 down is not.
    #[test]
    fn the_highlight_sits_up_and_left_of_the_centre() {
        let buf = drawn(&free(vec![[2.5, 7.5, 0.0]]));
        let (x, y) = (105, 24 + 105);
        assert_eq!(
            at(&buf, x - 60, y - 28),
            (192, 193, 199),
            "in the highlight"
        );
        assert_eq!(at(&buf, x + 30, y + 10), (140, 143, 153), "on the disc");
    }

    /// A picture is a PNG of SIZE by SIZE + TITLE pixels.
    #[test]
    fn a_picture_is_a_png_of_its_size() {
        let png = render(&free(vec![[5.0; 3]]), "t = 1 t0").unwrap();
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "a PNG");
        // The header's width and height, big-endian, after the signature and "IHDR".
        let be = |k: usize| u32::from_be_bytes(png[k..k + 4].try_into().unwrap());
        assert_eq!((be(16), be(20)), (SIZE, SIZE + TITLE));
    }
}

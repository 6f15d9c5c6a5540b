//! The legend: which series it lists, wrapping, where it starts and stops.

use super::*;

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

/// A line of exactly the width is kept whole; one character more is cut with an ellipsis.
#[test]
fn a_legend_line_of_exactly_the_width_is_not_cut() {
    assert_eq!(wrap("abcdefgh", 8, 2), ["abcdefgh"]);
    assert_eq!(wrap("abcdefghi", 8, 2), ["abcdefg…"]);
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

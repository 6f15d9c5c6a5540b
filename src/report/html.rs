//! The report page: one self-contained HTML file (PNG figures inlined as data URIs, no external
//! styles, scripts or fonts), with links to each figure's SVG and CSV beside it.

use super::{ExponentRow, Figure, Input, Point};
use crate::store::JobState;
use base64::Engine;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn num(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e6).contains(&a) {
        format!("{x:.3e}")
    } else {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    }
}

fn cell(v: &Option<(f64, Option<f64>, usize)>) -> String {
    match v {
        None => "<td class=\"none\">-</td>".into(),
        Some((m, Some(se), n)) => format!(
            "<td>{} &plusmn; {} <small>({n})</small></td>",
            num(*m),
            num(*se)
        ),
        Some((m, None, n)) => format!("<td>{} <small>({n})</small></td>", num(*m)),
    }
}

const STYLE: &str = "body{font-family:sans-serif;margin:2em auto;max-width:1100px;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}
th{background:#f3f3f3}td.l,th.l{text-align:left}td.none{color:#aaa}figure{margin:2em 0}
figcaption{max-width:900px;font-size:90%;color:#444}img{border:1px solid #ddd;max-width:100%;height:auto;box-sizing:border-box}
.scroll{overflow-x:auto;max-width:100%}
pre{background:#f7f7f7;padding:.8em;overflow:auto;font-size:85%}.warn{color:#a40}";

/// Marks the page with how many images loaded, for the browser test and for a reader who sees
/// a broken picture: `data-images-loaded` and `data-images-broken` on <body>, and with its
/// width against the window's (`data-page-width`, `data-view-width`).
const SCRIPT: &str = "window.addEventListener('load',function(){var i=document.images,ok=0,bad=0;
for(var k=0;k<i.length;k++){if(i[k].complete&&i[k].naturalWidth>0){ok++}else{bad++}}
document.body.setAttribute('data-images-loaded',ok);document.body.setAttribute('data-images-broken',bad);
document.body.setAttribute('data-page-width',document.documentElement.scrollWidth);
document.body.setAttribute('data-view-width',document.documentElement.clientWidth);
document.getElementById('imgstatus').textContent=ok+' of '+i.length+' figures loaded'+(bad?', '+bad+' broken':'');});";

/// A picture of the gas: (file name, caption, PNG bytes).
pub type Picture = (String, String, Vec<u8>);

pub fn page(
    input: &Input,
    pts: &[Point],
    figs: &[Figure],
    pngs: &[Vec<u8>],
    table: &[ExponentRow],
    pictures: &[Picture],
) -> String {
    let planned = input.jobs.len();
    let done = input
        .jobs
        .iter()
        .filter(|j| j.state == JobState::Done)
        .count();
    let failed = input
        .jobs
        .iter()
        .filter(|j| j.state == JobState::Failed)
        .count();
    let cpu: f64 = input.jobs.iter().map(|j| j.cpu_seconds).sum();
    let mut h = String::new();
    h += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">";
    h += &format!(
        "<title>sweep report: {}</title><style>{STYLE}</style>",
        esc(&input.campaign)
    );
    h += &format!("<script>{SCRIPT}</script></head><body>\n");
    h += &format!("<h1>Campaign {}</h1>\n", esc(&input.campaign));
    if let Some(d) = &input.description {
        h += &format!("<p>{}</p>\n", esc(d));
    }
    let state = if done == planned {
        format!("All {planned} jobs are done")
    } else {
        format!(
            "<span class=\"warn\">{done} of {planned} jobs are done ({failed} failed); this report covers the finished \
             ones and changes as the campaign goes on</span>"
        )
    };
    h += &format!(
        "<p>{state}. CPU time spent: {:.2} h. <span id=\"imgstatus\"></span></p>\n",
        cpu / 3600.0
    );

    h += "<h2>Parameter points</h2>\n<table><tr><th class=\"l\">film</th><th>phi</th><th>N</th><th>d_c / d</th>\
          <th>T0</th><th>seeds done / planned</th><th>t0_theory</th></tr>\n";
    for p in pts {
        h += &format!(
            "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{} / {}</td><td>{}</td></tr>\n",
            esc(&p.film),
            super::points::percent(p.phi),
            p.n,
            p.d_c,
            p.temperature0,
            p.done.len(),
            p.planned,
            num(p.t0_theory)
        );
    }
    h += "</table>\n";

    h += "<h2>Exponents</h2>\n<p>Mean &plusmn; standard error over seeds (seeds in brackets). Theory: t0 / t0_theory = 1 \
          (the thick film a few % above), D_f about 2 (box counting 1.92 to 2.03 in the paper), xi = 2.</p>\n";
    h += "<table><tr><th class=\"l\">point</th>";
    if let Some(r) = table.first() {
        for (name, _) in &r.values {
            h += &format!("<th>{}</th>", esc(name));
        }
    }
    h += "</tr>\n<tr><td class=\"l\"><i>theory</i></td><td>1</td><td>-</td><td>&asymp; 2</td><td>1.92 - 2.03</td>\
          <td>2</td><td>&asymp; 1</td><td>-</td></tr>\n";
    for r in table {
        h += &format!("<tr><td class=\"l\">{}</td>", esc(&r.point.label));
        for (_, v) in &r.values {
            h += &cell(v);
        }
        h += "</tr>\n";
    }
    h += "</table>\n";

    h += "<h2>Figures</h2>\n";
    let b64 = base64::engine::general_purpose::STANDARD;
    for (f, png) in figs.iter().zip(pngs) {
        h += &format!(
            "<figure id=\"{n}\"><img src=\"data:image/png;base64,{}\" data-file=\"{n}.png\" width=\"{}\" height=\"{}\" \
             alt=\"{}\"><figcaption><b>{}</b>. {}{} <a href=\"{n}.svg\">SVG</a> &middot; <a href=\"{n}.png\">PNG</a> \
             &middot; <a href=\"{n}.pdf\">PDF</a> &middot; <a href=\"{n}.csv\">CSV</a></figcaption></figure>\n",
            b64.encode(png),
            Figure::SIZE.0,
            Figure::SIZE.1,
            esc(&f.title),
            esc(&f.title),
            esc(&f.caption),
            if f.is_empty() {
                " <span class=\"warn\">(no data yet)</span>"
            } else {
                ""
            },
            n = esc(&f.name),
        );
    }

    h += "<h2>Pictures of the gas</h2>\n<p>Seen from above (projection along z), the first finished seed of each \
          point at its first, middle and last stored frame: the largest cluster grey, other clusters coloured, free \
          particles pale; nearer particles brighter. Frames are stored at <code>snapshots_t0</code> and at the end of \
          each job; <code>sweep snapshot JOB_ID --out gas.xyz</code> exports them for OVITO.</p>\n<div>";
    for (name, caption, png) in pictures {
        h += &format!(
            "<figure style=\"display:inline-block;margin:.5em\"><img class=\"gas\" src=\"data:image/png;base64,{}\" \
             data-file=\"{n}\" width=\"{}\" alt=\"{c}\"><figcaption style=\"max-width:{}px\">{c} \
             <a href=\"{n}\">PNG</a></figcaption></figure>\n",
            b64.encode(png),
            super::picture::SIZE,
            super::picture::SIZE,
            n = esc(name),
            c = esc(caption),
        );
    }
    if pictures.is_empty() {
        h += "<p class=\"warn\">No stored frames yet.</p>";
    }
    h += "</div>\n";

    h += "<h2>Provenance</h2>\n<table><tr><th class=\"l\">planned at</th><th class=\"l\">file</th><th>jobs (new)</th>\
          <th class=\"l\">sweep</th><th class=\"l\">commit</th><th class=\"l\">host</th></tr>\n";
    for p in &input.plans {
        h += &format!(
            "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{} ({})</td><td class=\"l\">{}</td><td class=\"l\">{}</td>\
             <td class=\"l\">{}</td></tr>\n",
            esc(&p.planned_at),
            esc(&p.file),
            p.jobs_total,
            p.jobs_new,
            esc(&p.sweep_version),
            esc(p.git_commit.as_deref().unwrap_or("unknown")),
            esc(&p.host)
        );
    }
    h += "</table>\n";
    if let Some(p) = input.plans.last() {
        h += &format!(
            "<p>The latest sweep file:</p><pre>{}</pre>\n",
            esc(&p.file_text)
        );
    }
    // Wide tables scroll inside the page instead of widening it (narrow screens).
    let mut h = h
        .replace("<table>", "<div class=\"scroll\"><table>")
        .replace("</table>", "</table></div>");
    h += &format!(
        "<p><small>Report by sweep {} (commit {}).</small></p>\n</body></html>\n",
        env!("CARGO_PKG_VERSION"),
        option_env!("SWEEP_GIT_COMMIT").unwrap_or("unknown")
    );
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Text goes into the page with its markup characters escaped, and nothing else changed.
    #[test]
    fn text_is_escaped_for_html() {
        assert_eq!(
            esc("T < 2 dE & \"xi\" > 0"),
            "T &lt; 2 dE &amp; &quot;xi&quot; &gt; 0"
        );
        assert_eq!(esc("phi 1.95 %"), "phi 1.95 %");
    }

    /// Numbers in the tables carry four significant digits, in decimals from 10^-3 up to
    /// 10^6 and in exponent form outside; 0 is written 0.
    #[test]
    fn table_numbers_carry_four_significant_digits() {
        assert_eq!(num(0.0), "0");
        assert_eq!(num(1234.56), "1235");
        assert_eq!(num(1.5), "1.500");
        assert_eq!(num(-0.0123456), "-0.01235");
        assert_eq!(num(1.5e7), "1.500e7");
        assert_eq!(num(2e-4), "2.000e-4");
    }

    /// A table cell: the mean over seeds with its standard error and the number of seeds, the
    /// mean alone for one seed, a dash without a value.
    #[test]
    fn a_table_cell_holds_the_mean_its_error_and_the_seeds() {
        assert_eq!(cell(&None), "<td class=\"none\">-</td>");
        assert_eq!(
            cell(&Some((1.5, Some(0.25), 4))),
            "<td>1.500 &plusmn; 0.2500 <small>(4)</small></td>"
        );
        assert_eq!(
            cell(&Some((2.0, None, 1))),
            "<td>2.000 <small>(1)</small></td>"
        );
    }

    /// The page says whether every job is done, or how many of how many are and how many
    /// failed.
    #[test]
    fn the_page_says_how_much_of_the_campaign_is_done() {
        use crate::report::fixtures::{input_of, job};
        let state = |states: &[JobState]| {
            let jobs = states
                .iter()
                .enumerate()
                .map(|(k, s)| crate::store::JobInfo {
                    state: *s,
                    ..job(&format!("j{k}"))
                })
                .collect();
            let input = input_of(jobs);
            let points = crate::report::points(&input.jobs);
            page(&input, &points, &[], &[], &[], &[])
        };
        assert!(state(&[JobState::Done, JobState::Done]).contains("All 2 jobs are done."));
        let part = state(&[JobState::Done, JobState::Failed, JobState::Pending]);
        assert!(part.contains("1 of 3 jobs are done (1 failed)"), "{part}");
        assert!(!part.contains("All 3 jobs"));
    }
}

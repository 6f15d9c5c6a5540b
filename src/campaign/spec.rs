//! Sweep files: a campaign name, a `[grid]` whose product is the jobs, and a `[run]` table.
//! Parsing is pure (text in, jobs or one error out); every error names the file, line, key and
//! value. The format is documented in `sweeps/README.md`.

use super::build::{
    Campaign, MAX_JOBS, MAX_T_END_T0, check_schedule, end_ok, finite_end, frame_time_ok, name_ok,
    positive,
};
use super::job::{JobSpec, RunConfig};
use crate::analysis::observe::Windows;
use crate::analysis::schedule::Schedule;
use crate::sim::{Boundary, Film, MAX_THREADS, ParamError, Params, threads_ok};
use serde::Deserialize;
use std::fmt;
use std::ops::Range;
use toml::{Spanned, Value};

/// A mistake in a sweep file, located.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct SpecError {
    pub file: String,
    pub line: usize,
    pub column: usize,
    /// The key, dotted (`grid.phi`), when the mistake is in one value.
    pub key: Option<String>,
    /// The offending value as written, when there is one.
    pub value: Option<String>,
    pub message: String,
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}: ", self.file, self.line, self.column)?;
        match (&self.key, &self.value) {
            (Some(k), Some(v)) => write!(f, "{k} = {v}: ")?,
            (Some(k), None) => write!(f, "{k}: ")?,
            _ => {}
        }
        write!(f, "{}", self.message)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: Spanned<String>,
    description: Option<String>,
    grid: Spanned<Grid>,
    run: Run,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Grid {
    film: Spanned<Value>,
    phi: Spanned<Value>,
    n: Spanned<Value>,
    d_c: Option<Spanned<Value>>,
    temperature0: Option<Spanned<Value>>,
    restitution: Option<Spanned<Value>>,
    boundary: Option<Spanned<Value>>,
    seed: Option<Spanned<Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Run {
    t_end_t0: Spanned<f64>,
    temperature0: Option<Spanned<f64>>,
    boundary: Option<Spanned<String>>,
    restitution: Option<Spanned<f64>>,
    stop_temperature: Option<Spanned<f64>>,
    snapshots_t0: Option<Spanned<Vec<f64>>>,
    #[serde(default)]
    schedule: Option<Spanned<Schedule>>,
    #[serde(default)]
    windows: Option<Spanned<Windows>>,
    threads: Option<Spanned<i64>>,
}

/// Locates byte offsets of one file's text.
struct Source<'a> {
    file: &'a str,
    text: &'a str,
}

impl Source<'_> {
    fn error(
        &self,
        span: Range<usize>,
        key: Option<&str>,
        value: Option<String>,
        message: impl Into<String>,
    ) -> SpecError {
        let at = span.start.min(self.text.len());
        let before = &self.text[..at];
        let line = before.matches('\n').count() + 1;
        let column = before.len() - before.rfind('\n').map_or(0, |p| p + 1) + 1;
        SpecError {
            file: self.file.to_string(),
            line,
            column,
            key: key.map(str::to_string),
            value,
            message: message.into(),
        }
    }

    fn value_error(&self, v: &Spanned<Value>, key: &str, shown: &Value, msg: &str) -> SpecError {
        self.error(v.span(), Some(key), Some(show(shown)), msg)
    }
}

fn show(v: &Value) -> String {
    match v {
        Value::String(s) => format!("{s:?}"),
        other => other.to_string(),
    }
}

/// The elements of a grid key: one value or a list of them, each converted by `f`.
fn elements<T>(
    src: &Source,
    key: &str,
    v: &Spanned<Value>,
    f: impl Fn(&Value) -> Result<T, String>,
) -> Result<Vec<T>, SpecError> {
    let items: Vec<&Value> = match v.get_ref() {
        Value::Array(a) => a.iter().collect(),
        one => vec![one],
    };
    if items.is_empty() {
        return Err(src.value_error(
            v,
            key,
            v.get_ref(),
            "the list is empty: give at least one value",
        ));
    }
    let mut out = Vec::with_capacity(items.len());
    for (k, item) in items.iter().enumerate() {
        let name = match v.get_ref() {
            Value::Array(_) => format!("{key}[{k}]"),
            _ => key.to_string(),
        };
        out.push(f(item).map_err(|m| src.value_error(v, &name, item, &m))?);
    }
    Ok(out)
}

fn film(v: &Value) -> Result<Film, String> {
    match v {
        Value::String(s) => s.parse().map_err(|e: String| e),
        _ => Err("expected \"thin\" or \"thick\"".into()),
    }
}

/// A fraction: a number (0.0195) or a percentage string ("1.95%").
fn fraction(v: &Value) -> Result<f64, String> {
    match v {
        Value::Float(x) => Ok(*x),
        Value::Integer(i) => Ok(*i as f64),
        Value::String(s) => parse_fraction(s),
        _ => Err("expected a number (0.0195) or a percentage (\"1.95%\")".into()),
    }
}

fn boundary_value(v: &Value) -> Result<Boundary, String> {
    match v {
        Value::String(s) => s.parse(),
        _ => Err("expected \"walls\" or \"periodic\"".into()),
    }
}

fn number(v: &Value) -> Result<f64, String> {
    match v {
        Value::Float(x) => Ok(*x),
        Value::Integer(i) => Ok(*i as f64),
        _ => Err("expected a number".into()),
    }
}

fn count(v: &Value) -> Result<u32, String> {
    match v {
        Value::Integer(i) if *i >= 0 && *i <= u32::MAX as i64 => Ok(*i as u32),
        Value::Integer(_) => Err(format!("must lie in 0..={}", u32::MAX)),
        _ => Err("expected a whole number".into()),
    }
}

fn seed_value(v: &Value) -> Result<u64, String> {
    match v {
        Value::Integer(i) if *i >= 0 => Ok(*i as u64),
        Value::Integer(_) => Err("a seed is a non-negative whole number".into()),
        _ => Err("expected a whole number".into()),
    }
}

/// Seeds: a value, a list, or `{ first = 1, count = 20 }`.
fn seeds(src: &Source, v: &Spanned<Value>) -> Result<Vec<u64>, SpecError> {
    let Value::Table(t) = v.get_ref() else {
        return elements(src, "grid.seed", v, seed_value);
    };
    let bad = |m: &str| src.value_error(v, "grid.seed", v.get_ref(), m);
    for k in t.keys() {
        if k != "first" && k != "count" {
            return Err(bad(&format!(
                "unknown key `{k}` in a seed range: expected `first` and `count`"
            )));
        }
    }
    let first = match t.get("first") {
        Some(x) => seed_value(x).map_err(|m| bad(&m))?,
        None => return Err(bad("a seed range needs `first`")),
    };
    let n = match t.get("count") {
        Some(Value::Integer(c)) if *c >= 1 && (*c as u64) <= MAX_JOBS as u64 => *c as u64,
        Some(_) => {
            return Err(bad(&format!(
                "`count` must be a whole number in 1..={MAX_JOBS}"
            )));
        }
        None => return Err(bad("a seed range needs `count`")),
    };
    let last = first
        .checked_add(n - 1)
        .ok_or_else(|| bad("the seed range runs past the largest seed"))?;
    Ok((first..=last).collect())
}

/// A fraction given as `0.0195` or as a percentage `1.95%`.
pub fn parse_fraction(s: &str) -> Result<f64, String> {
    let (num, scale) = match s.strip_suffix('%') {
        Some(p) => (p.trim(), 0.01),
        None => (s.trim(), 1.0),
    };
    let x: f64 = num
        .parse()
        .map_err(|_| format!("{s:?} is not a number (write 0.0195 or 1.95%)"))?;
    Ok(x * scale)
}

/// A fraction as the percentage a sweep file would write for it: the fewest decimals that parse
/// back (through [`parse_fraction`]) to the same bits, so `"0.977%"` shows as `0.977%`, not as
/// `0.9769999999999999%`.
pub fn format_percent(phi: f64) -> String {
    if phi.is_finite() {
        for digits in 0..=17 {
            let text = format!("{:.digits$}%", phi * 100.0);
            if parse_fraction(&text).is_ok_and(|x| x.to_bits() == phi.to_bits()) {
                return text;
            }
        }
    }
    format!("{}%", phi * 100.0)
}

/// Parses and validates a sweep file. `file` is the name used in messages.
pub fn parse(file: &str, text: &str) -> Result<Campaign, SpecError> {
    let src = Source { file, text };
    let raw: File = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        src.error(span, None, None, e.message().trim().to_string())
    })?;

    let name = raw.name.get_ref().trim();
    if !name_ok(name) {
        return Err(src.error(
            raw.name.span(),
            Some("name"),
            Some(format!("{:?}", raw.name.get_ref())),
            "a campaign name must be non-empty text without control characters",
        ));
    }

    let g = raw.grid.get_ref();
    let films = elements(&src, "grid.film", &g.film, film)?;
    let phis = elements(&src, "grid.phi", &g.phi, fraction)?;
    let ns = elements(&src, "grid.n", &g.n, count)?;
    let dcs = match &g.d_c {
        Some(v) => elements(&src, "grid.d_c", v, number)?,
        None => vec![Params::default().d_c],
    };
    // temperature0, restitution and boundary: a value or a list in [grid], or (the older form)
    // one value in [run]; not both.
    let r = &raw.run;
    let both = |key: &str, grid: &Option<Spanned<Value>>, run_span: Option<Range<usize>>| match (
        grid, run_span,
    ) {
        (Some(g), Some(_)) => Err(src.value_error(
            g,
            &format!("grid.{key}"),
            g.get_ref(),
            &format!("{key} is given in both [grid] and [run]: keep one"),
        )),
        _ => Ok(()),
    };
    both(
        "temperature0",
        &g.temperature0,
        r.temperature0.as_ref().map(|t| t.span()),
    )?;
    both(
        "restitution",
        &g.restitution,
        r.restitution.as_ref().map(|t| t.span()),
    )?;
    both(
        "boundary",
        &g.boundary,
        r.boundary.as_ref().map(|t| t.span()),
    )?;
    let base = Params::default();
    let temperatures = match (&g.temperature0, &r.temperature0) {
        (Some(v), _) => elements(&src, "grid.temperature0", v, number)?,
        (None, Some(t)) => vec![*t.get_ref()],
        (None, None) => vec![base.temperature0],
    };
    let restitutions = match (&g.restitution, &r.restitution) {
        (Some(v), _) => elements(&src, "grid.restitution", v, number)?,
        (None, Some(t)) => vec![*t.get_ref()],
        (None, None) => vec![base.restitution],
    };
    let boundaries = match (&g.boundary, &r.boundary) {
        (Some(v), _) => elements(&src, "grid.boundary", v, boundary_value)?,
        (None, Some(b)) => vec![b.get_ref().parse::<Boundary>().map_err(|m| {
            src.error(
                b.span(),
                Some("run.boundary"),
                Some(format!("{:?}", b.get_ref())),
                m,
            )
        })?],
        (None, None) => vec![Boundary::Walls],
    };
    let seed_list = match &g.seed {
        Some(v) => seeds(&src, v)?,
        None => vec![1],
    };
    let total = [
        films.len(),
        phis.len(),
        ns.len(),
        dcs.len(),
        temperatures.len(),
        restitutions.len(),
        boundaries.len(),
        seed_list.len(),
    ]
    .iter()
    .try_fold(1usize, |acc, &k| acc.checked_mul(k))
    .filter(|&t| t <= MAX_JOBS);
    let Some(total) = total else {
        return Err(src.error(
            raw.grid.span(),
            Some("grid"),
            None,
            format!("the grid expands to more than {MAX_JOBS} jobs: split it into several files"),
        ));
    };

    let t_end_t0 = *r.t_end_t0.get_ref();
    // The value as written (a float's Display spells 1e308 out in 309 digits).
    let t_end_written = src
        .text
        .get(r.t_end_t0.span())
        .unwrap_or_default()
        .trim()
        .to_string();
    if !end_ok(t_end_t0) {
        return Err(src.error(
            r.t_end_t0.span(),
            Some("run.t_end_t0"),
            Some(t_end_written.clone()),
            format!(
                "the end time (in multiples of t0) must be positive and at most {MAX_T_END_T0}"
            ),
        ));
    }
    if let Some(s) = &r.stop_temperature {
        let x = *s.get_ref();
        if !positive(x) {
            return Err(src.error(
                s.span(),
                Some("run.stop_temperature"),
                Some(x.to_string()),
                "must be a positive temperature (in units of dE)",
            ));
        }
    }
    let schedule = match &r.schedule {
        Some(s) => {
            check_schedule(s.get_ref()).map_err(|(k, v, m)| {
                src.error(s.span(), Some(&format!("run.schedule.{k}")), Some(v), m)
            })?;
            s.get_ref().clone()
        }
        None => Schedule::default(),
    };
    let windows = r
        .windows
        .as_ref()
        .map(|w| w.get_ref().clone())
        .unwrap_or_default();

    let mut snapshots_t0 = vec![];
    if let Some(s) = &r.snapshots_t0 {
        for (k, &x) in s.get_ref().iter().enumerate() {
            if !frame_time_ok(x, t_end_t0) {
                return Err(src.error(
                    s.span(),
                    Some(&format!("run.snapshots_t0[{k}]")),
                    Some(x.to_string()),
                    format!("a snapshot time must lie in (0, t_end_t0 = {t_end_t0}]"),
                ));
            }
        }
        snapshots_t0 = s.get_ref().clone();
        snapshots_t0.sort_by(f64::total_cmp);
        snapshots_t0.dedup();
    }
    let threads = match &r.threads {
        None => 1,
        Some(t) => {
            let k = *t.get_ref();
            if !usize::try_from(k).is_ok_and(threads_ok) {
                return Err(src.error(
                    t.span(),
                    Some("run.threads"),
                    Some(k.to_string()),
                    format!("threads per job must be 1 to {MAX_THREADS}"),
                ));
            }
            k as usize
        }
    };
    let run = RunConfig {
        snapshots_t0,
        t_end_t0,
        schedule,
        stop_temperature: r.stop_temperature.as_ref().map(|s| *s.get_ref()),
        windows,
    };
    let mut jobs = Vec::with_capacity(total);
    for &film in &films {
        for (ip, &phi) in phis.iter().enumerate() {
            for (inn, &n) in ns.iter().enumerate() {
                for (id, &d_c) in dcs.iter().enumerate() {
                    for (it, &temperature0) in temperatures.iter().enumerate() {
                        for (ie, &restitution) in restitutions.iter().enumerate() {
                            for &boundary in &boundaries {
                                let params = Params {
                                    film,
                                    phi,
                                    n,
                                    d_c,
                                    seed: 0,
                                    temperature0,
                                    boundary,
                                    restitution,
                                };
                                // Seeds do not enter validation: check each point once.
                                let at = At {
                                    ip,
                                    inn,
                                    id,
                                    it,
                                    ie,
                                };
                                if let Err(e) = params.validate() {
                                    return Err(param_error(&src, &raw, e, at));
                                }
                                let t0 = params.t0_theory();
                                if !finite_end(t0, t_end_t0) {
                                    return Err(src.error(
                                        r.t_end_t0.span(),
                                        Some("run.t_end_t0"),
                                        Some(t_end_written.clone()),
                                        format!(
                                            "t0 of the point phi = {phi}, n = {n}, d_c = {d_c}, \
                                             T0 = {temperature0} is {t0}: the end time is not a \
                                             finite time"
                                        ),
                                    ));
                                }
                                for &seed in &seed_list {
                                    jobs.push(JobSpec {
                                        params: Params {
                                            seed,
                                            ..params.clone()
                                        },
                                        run: run.clone(),
                                    });
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    Ok(Campaign {
        name: name.to_string(),
        description: raw.description.clone(),
        source: file.to_string(),
        text: text.to_string(),
        run,
        threads,
        jobs,
    })
}

/// Where in the grid a point is: its index along each axis that validation can refuse.
struct At {
    ip: usize,
    inn: usize,
    id: usize,
    it: usize,
    ie: usize,
}

/// Points an invalid parameter at the key it came from.
fn param_error(src: &Source, raw: &File, e: ParamError, at: At) -> SpecError {
    let At {
        ip,
        inn,
        id,
        it,
        ie,
    } = at;
    let idx = |v: &Spanned<Value>, k: usize, key: &str| match v.get_ref() {
        Value::Array(a) => (format!("{key}[{k}]"), a.get(k).map(show)),
        one => (key.to_string(), Some(show(one))),
    };
    let (span, (key, value)) = match &e {
        ParamError::Invalid { name, value, .. } => match *name {
            "phi" => (
                raw.grid.get_ref().phi.span(),
                idx(&raw.grid.get_ref().phi, ip, "grid.phi"),
            ),
            "n" => (
                raw.grid.get_ref().n.span(),
                idx(&raw.grid.get_ref().n, inn, "grid.n"),
            ),
            "d_c" => match &raw.grid.get_ref().d_c {
                Some(v) => (v.span(), idx(v, id, "grid.d_c")),
                None => (0..0, ("grid.d_c".into(), Some(value.clone()))),
            },
            "temperature0" => match (&raw.grid.get_ref().temperature0, &raw.run.temperature0) {
                (Some(v), _) => (v.span(), idx(v, it, "grid.temperature0")),
                (None, Some(v)) => (v.span(), ("run.temperature0".into(), Some(value.clone()))),
                (None, None) => (0..0, ("run.temperature0".into(), Some(value.clone()))),
            },
            "restitution" => match (&raw.grid.get_ref().restitution, &raw.run.restitution) {
                (Some(v), _) => (v.span(), idx(v, ie, "grid.restitution")),
                (None, Some(v)) => (v.span(), ("run.restitution".into(), Some(value.clone()))),
                (None, None) => (0..0, ("run.restitution".into(), Some(value.clone()))),
            },
            other => (0..0, (other.to_string(), Some(value.clone()))),
        },
        ParamError::TooDense { .. } => (
            raw.grid.get_ref().phi.span(),
            idx(&raw.grid.get_ref().phi, ip, "grid.phi"),
        ),
    };
    src.error(span, Some(&key), value, e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::BuildError;

    /// A campaign built in code is the campaign of the sweep file that says the same: the same
    /// jobs, ids and run config.
    #[test]
    fn a_campaign_built_in_code_is_its_sweep_file() {
        let file = parse(
            "g.toml",
            "name = \"g\"\n[grid]\nfilm = [\"thin\", \"thick\"]\nphi = 0.0195\nn = 200\nseed = [1, 2]\n[run]\nt_end_t0 = 1.5\nsnapshots_t0 = [1.0, 0.5, 1.0]\n",
        )
        .unwrap();
        let params = [Film::Thin, Film::Thick].into_iter().flat_map(|film| {
            [1, 2].map(|seed| Params {
                film,
                phi: 0.0195,
                n: 200,
                seed,
                ..Params::default()
            })
        });
        let run = RunConfig {
            snapshots_t0: vec![1.0, 0.5, 1.0],
            ..RunConfig::ending_at(1.5)
        };
        let code = Campaign::from_jobs(" g ", "a test", run, params).unwrap();
        assert_eq!(code.jobs, file.jobs);
        assert_eq!(code.run, file.run);
        assert_eq!((code.name.as_str(), code.source.as_str()), ("g", "a test"));
        assert_eq!(file.source, "g.toml");
        assert!(code.text.contains("\"t_end_t0\":1.5"), "{}", code.text);
    }

    #[test]
    fn a_campaign_built_in_code_is_checked_as_a_file_is() {
        let ok = || vec![Params::default()];
        let run = RunConfig::ending_at;
        let err = |name: &str, r: RunConfig, p: Vec<Params>| {
            Campaign::from_jobs(name, "src", r, p).unwrap_err()
        };
        assert!(matches!(err(" ", run(1.0), ok()), BuildError::Name { .. }));
        assert!(matches!(
            err("a\nb", run(1.0), ok()),
            BuildError::Name { .. }
        ));
        assert!(matches!(
            err("c", run(1.0), vec![]),
            BuildError::NoJobs { .. }
        ));
        for end in [0.0, -1.0, f64::NAN, 2e6] {
            assert!(
                matches!(err("c", run(end), ok()), BuildError::End { .. }),
                "{end}"
            );
        }
        let stop = RunConfig {
            stop_temperature: Some(0.0),
            ..run(1.0)
        };
        assert!(matches!(
            err("c", stop, ok()),
            BuildError::StopTemperature { .. }
        ));
        let frame = RunConfig {
            snapshots_t0: vec![2.0],
            ..run(1.0)
        };
        assert!(matches!(err("c", frame, ok()), BuildError::Snapshot { .. }));
        let mut schedule = run(1.0);
        schedule.schedule.start_t0 = 0.0;
        let e = err("c", schedule, ok());
        assert!(e.to_string().contains("schedule.start_t0 = 0"), "{e}");
        let bad = vec![
            Params::default(),
            Params {
                phi: -0.1,
                ..Params::default()
            },
        ];
        let e = err("c", run(1.0), bad);
        assert!(matches!(e, BuildError::Params { index: 1, .. }), "{e:?}");
        assert!(
            e.to_string()
                .starts_with("campaign src: job 1: invalid parameter phi"),
            "{e}"
        );
    }

    #[test]
    fn percentages_are_shown_as_written() {
        for written in [
            "0.977%", "1.95%", "0.061%", "15.6%", "3.9%", "100%", "0.0305%",
        ] {
            let phi = parse_fraction(written).unwrap();
            assert_eq!(format_percent(phi), written);
        }
        // A fraction written as such shows as the percentage that gives the same bits back.
        assert_eq!(format_percent(0.0195), "1.95%");
        assert_eq!(
            format_percent(1.0 / 3.0),
            format!("{}%", "33.33333333333333")
        );
    }

    #[test]
    fn fractions_and_percentages() {
        assert_eq!(parse_fraction("0.0195"), Ok(0.0195));
        assert!((parse_fraction("1.95%").unwrap() - 0.0195).abs() < 1e-15);
        assert!(parse_fraction("abc").unwrap_err().contains("abc"));
    }

    const GOOD: &str = r#"
name = "t"
[grid]
film = ["thin", "thick"]
phi = ["1.95%", 0.01]
n = 1000
seed = { first = 3, count = 2 }
[run]
t_end_t0 = 2
"#;

    /// `[run] threads` is how the jobs run: the jobs and their ids are those of one thread.
    /// Out of range it is refused with its line, key and value.
    #[test]
    fn threads_per_job_leave_the_jobs_as_they_are() {
        let one = parse("t.toml", GOOD).unwrap();
        assert_eq!(one.threads, 1);
        let four = parse(
            "t.toml",
            &GOOD.replace("t_end_t0 = 2\n", "t_end_t0 = 2\nthreads = 4\n"),
        )
        .unwrap();
        assert_eq!(four.threads, 4);
        let ids = |c: &Campaign| {
            c.jobs
                .iter()
                .map(|j| (j.id(), j.run.id()))
                .collect::<Vec<_>>()
        };
        assert_eq!(ids(&one), ids(&four));
        for bad in ["0", "257", "-1"] {
            let e = err(&GOOD.replace(
                "t_end_t0 = 2\n",
                &format!("t_end_t0 = 2\nthreads = {bad}\n"),
            ));
            assert_eq!(e.key.as_deref(), Some("run.threads"), "{e}");
            assert_eq!(e.value.as_deref(), Some(bad), "{e}");
            assert_eq!(e.line, 10, "{e}");
            assert!(e.message.contains("1 to 256"), "{e}");
        }
        assert_eq!(one.clone().with_threads(8).unwrap().threads, 8);
        let e = one.with_threads(0).unwrap_err().to_string();
        assert!(e.contains("threads = 0") && e.contains("1 to 256"), "{e}");
    }

    #[test]
    fn temperature_restitution_and_boundary_are_grid_axes() {
        let text = GOOD.replace(
            "n = 1000\n",
            "n = 1000\ntemperature0 = [45, 20.5]\nrestitution = [1.0, 0.9, 0.75]\nboundary = [\"walls\", \"periodic\"]\n",
        );
        let c = parse("t.toml", &text).unwrap();
        // 2 films x 2 phi x 2 T0 x 3 restitutions x 2 boundaries x 2 seeds.
        assert_eq!(c.jobs.len(), 2 * 2 * 2 * 3 * 2 * 2);
        let mut seen = std::collections::BTreeSet::new();
        for j in &c.jobs {
            let p = &j.params;
            assert!([45.0, 20.5].contains(&p.temperature0));
            assert!([1.0, 0.9, 0.75].contains(&p.restitution));
            seen.insert((
                p.film.to_string(),
                p.phi.to_bits(),
                p.temperature0.to_bits(),
                p.restitution.to_bits(),
                format!("{:?}", p.boundary),
                p.seed,
            ));
        }
        assert_eq!(seen.len(), c.jobs.len(), "every point once");
        // Grid order: the boundary varies fastest after the seed.
        let b: Vec<_> = c.jobs[..4]
            .iter()
            .map(|j| (format!("{:?}", j.params.boundary), j.params.seed))
            .collect();
        assert_eq!(
            b,
            [
                ("Walls".into(), 3),
                ("Walls".into(), 4),
                ("Periodic".into(), 3),
                ("Periodic".into(), 4)
            ]
        );
        // One value in [run] (the older form) gives the same jobs as one value in [grid].
        let run_form = GOOD.replace("t_end_t0 = 2\n", "t_end_t0 = 2\nrestitution = 0.9\n");
        let grid_form = GOOD.replace("n = 1000\n", "n = 1000\nrestitution = 0.9\n");
        assert_eq!(
            parse("a.toml", &run_form).unwrap().jobs,
            parse("b.toml", &grid_form).unwrap().jobs
        );
        // Not both.
        let e = parse("t.toml", &format!("{}restitution = 0.9\n", text)).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("grid.restitution"), "{e}");
        assert!(e.message.contains("both [grid] and [run]"), "{e}");
        // A wrong value names its place in the list.
        let e = parse("t.toml", &text.replace("[1.0, 0.9, 0.75]", "[1.0, 1.2]")).unwrap_err();
        assert_eq!(
            (e.key.as_deref(), e.value.as_deref()),
            (Some("grid.restitution[1]"), Some("1.2")),
            "{e}"
        );
        let e = parse("t.toml", &text.replace("\"periodic\"]", "\"open\"]")).unwrap_err();
        assert_eq!(
            (e.key.as_deref(), e.value.as_deref()),
            (Some("grid.boundary[1]"), Some("\"open\"")),
            "{e}"
        );
        let e = parse("t.toml", &text.replace("[45, 20.5]", "[45, -1]")).unwrap_err();
        assert_eq!(
            (e.key.as_deref(), e.value.as_deref()),
            (Some("grid.temperature0[1]"), Some("-1")),
            "{e}"
        );
    }

    #[test]
    fn a_grid_is_the_product_of_its_keys() {
        let c = parse("t.toml", GOOD).unwrap();
        assert_eq!(c.name, "t");
        assert_eq!(c.jobs.len(), 8);
        assert_eq!(c.jobs[0].params.film, Film::Thin);
        assert_eq!(c.jobs[0].params.seed, 3);
        assert_eq!(c.jobs[1].params.seed, 4);
        assert!((c.jobs[0].params.phi - 0.0195).abs() < 1e-15);
        assert_eq!(c.jobs[0].params.d_c, 1.07);
        assert_eq!(c.jobs[7].params.film, Film::Thick);
        let ids: std::collections::HashSet<_> = c.jobs.iter().map(|j| j.id()).collect();
        assert_eq!(ids.len(), 8);
    }

    fn err(text: &str) -> SpecError {
        parse("bad.toml", text).unwrap_err()
    }

    #[test]
    fn errors_name_file_line_key_and_value() {
        let e = err(&GOOD.replace("n = 1000", "n = 1000\nspeed = 3"));
        assert_eq!(e.line, 7, "{e}");
        assert!(e.to_string().starts_with("bad.toml:7:"), "{e}");
        assert!(e.message.contains("speed"), "{e}");

        let e = err(&GOOD.replace("phi = [\"1.95%\", 0.01]", "phi = [\"1.95%\", 0.9]"));
        assert_eq!(e.key.as_deref(), Some("grid.phi[1]"), "{e}");
        assert_eq!(e.value.as_deref(), Some("0.9"));
        assert_eq!(e.line, 5);

        let e = err(&GOOD.replace("film = [\"thin\", \"thick\"]", "film = [\"thin\", \"wet\"]"));
        assert_eq!(e.key.as_deref(), Some("grid.film[1]"), "{e}");
        assert_eq!(e.value.as_deref(), Some("\"wet\""));

        let e = err(&GOOD.replace("t_end_t0 = 2", "t_end_t0 = \"two\""));
        assert_eq!(e.line, 9, "{e}");

        let e = err(&GOOD.replace("n = 1000", "n = 1"));
        assert_eq!(e.key.as_deref(), Some("grid.n"), "{e}");
        assert!(e.message.contains("at least 2"), "{e}");

        let e = err(&GOOD.replace("t_end_t0 = 2", "t_end_t0 = -1"));
        assert_eq!(e.key.as_deref(), Some("run.t_end_t0"), "{e}");
        // Found by fuzzing: an end time whose product with t0 overflows asked for 2^32 samples.
        let e = err(&GOOD.replace("t_end_t0 = 2", "t_end_t0 = 1e308"));
        assert_eq!(e.key.as_deref(), Some("run.t_end_t0"), "{e}");
        assert_eq!(e.value.as_deref(), Some("1e308"), "{e}");

        let e = err(&GOOD.replace("count = 2", "count = 0"));
        assert_eq!(e.key.as_deref(), Some("grid.seed"), "{e}");

        let e = err(&format!("{GOOD}[run.schedule]\nper_decade = 0\n"));
        assert_eq!(e.key.as_deref(), Some("run.schedule.per_decade"), "{e}");
    }

    /// The campaign's name, end and stopping temperature at their edges: a name of text
    /// without control characters; an end in (0, 1e6] t0 whose time, t0 times it, is finite at
    /// every point; a stopping temperature above 0.
    #[test]
    fn name_end_and_stopping_temperature_at_their_edges() {
        let with = |from: &str, to: &str| GOOD.replace(from, to);
        for name in ["\"\"", "\"  \"", "\"a\\u0007b\""] {
            let e = err(&with("name = \"t\"", &format!("name = {name}")));
            assert_eq!(e.key.as_deref(), Some("name"), "{name}: {e}");
        }
        assert!(parse("t.toml", &with("name = \"t\"", "name = \"a b\"")).is_ok());
        for end in ["0", "-0.5", "1000001", "inf"] {
            let e = err(&with("t_end_t0 = 2", &format!("t_end_t0 = {end}")));
            assert_eq!(e.key.as_deref(), Some("run.t_end_t0"), "{end}: {e}");
        }
        assert!(parse("t.toml", &with("t_end_t0 = 2", "t_end_t0 = 1e6")).is_ok());
        // At phi = 1e-302, t0 is finite, but 1e6 of it is not (and at 1e-304 t0 itself is not).
        let sparse = with("phi = [\"1.95%\", 0.01]", "phi = 1e-302");
        let e = err(&sparse.replace("t_end_t0 = 2", "t_end_t0 = 1e6"));
        assert_eq!(e.key.as_deref(), Some("run.t_end_t0"), "{e}");
        assert!(e.message.contains("t0 of the point"), "{e}");
        let ok = parse("t.toml", &sparse);
        assert!(ok.is_ok(), "{:?}", ok.err().map(|e| e.to_string()));
        let stop = |x: &str| {
            with(
                "t_end_t0 = 2",
                &format!("t_end_t0 = 2\nstop_temperature = {x}"),
            )
        };
        let c = parse("t.toml", &stop("0.5")).unwrap();
        assert_eq!(c.run.stop_temperature, Some(0.5));
        for x in ["0", "-1", "inf", "nan"] {
            let e = err(&stop(x));
            assert_eq!(e.key.as_deref(), Some("run.stop_temperature"), "{x}: {e}");
        }
    }

    /// The schedule's and the frames' bounds at their edges: the first sample after t = 0, a
    /// band from 0 or later (and not reversed), frames in (0, t_end_t0].
    #[test]
    fn schedules_and_frame_times_at_their_edges() {
        let schedule = |start: &str, lo: &str, hi: &str| {
            format!(
                "{GOOD}[run.schedule]\nstart_t0 = {start}\nper_decade = 10\nband_lo_t0 = {lo}\n\
                 band_hi_t0 = {hi}\nband_samples = 11\n"
            )
        };
        for (start, lo, hi) in [
            ("0.01", "0.5", "1.0"),
            ("0.01", "0", "0"),
            ("1e-9", "1", "1"),
        ] {
            let c = parse("t.toml", &schedule(start, lo, hi));
            assert!(c.is_ok(), "start {start}, band {lo} to {hi}: {:?}", c.err());
        }
        for (start, lo, hi, key, value) in [
            ("0", "0.5", "1.0", "run.schedule.start_t0", "0"),
            ("-0.01", "0.5", "1.0", "run.schedule.start_t0", "-0.01"),
            ("0.01", "-0.1", "1.0", "run.schedule.band_hi_t0", "1"),
            ("0.01", "1.0", "0.5", "run.schedule.band_hi_t0", "0.5"),
        ] {
            let e = err(&schedule(start, lo, hi));
            assert_eq!(
                (e.key.as_deref(), e.value.as_deref()),
                (Some(key), Some(value)),
                "start {start}, band {lo} to {hi}: {e}"
            );
        }
        // Up to 1000 samples a decade and 100000 in the band.
        for (line, ok) in [
            ("per_decade = 1000", true),
            ("per_decade = 1001", false),
            ("band_samples = 100000", true),
            ("band_samples = 100001", false),
        ] {
            let c = parse("t.toml", &format!("{GOOD}[run.schedule]\n{line}\n"));
            let key = format!("run.schedule.{}", line.split(' ').next().unwrap());
            match c {
                Ok(_) => assert!(ok, "{line} accepted"),
                Err(e) => assert!(!ok && e.key == Some(key), "{line}: {e}"),
            }
        }
        let frames = |list: &str| {
            GOOD.replace(
                "t_end_t0 = 2\n",
                &format!("t_end_t0 = 2\nsnapshots_t0 = {list}\n"),
            )
        };
        let c = parse("t.toml", &frames("[0.5, 2]")).unwrap();
        assert_eq!(c.run.snapshots_t0, [0.5, 2.0]);
        for (list, key, value) in [
            ("[0.5, -1]", "run.snapshots_t0[1]", "-1"),
            ("[0]", "run.snapshots_t0[0]", "0"),
            ("[2.5]", "run.snapshots_t0[0]", "2.5"),
            ("[inf]", "run.snapshots_t0[0]", "inf"),
        ] {
            let e = err(&frames(list));
            assert_eq!(
                (e.key.as_deref(), e.value.as_deref()),
                (Some(key), Some(value)),
                "{list}: {e}"
            );
        }
    }

    /// The whole message, by hand: file, line and column (1-based, of the value), key and value
    /// as written, and the three forms (key and value, key alone, neither).
    #[test]
    fn an_error_reads_file_line_column_key_value_and_why() {
        let e = err(&GOOD.replace("phi = [\"1.95%\", 0.01]", "phi =   [\"1.95%\", 0.9]"));
        // Line 5 is `phi =   ["1.95%", 0.9]`: the list starts at column 9 (the key, with the
        // element's index, and the value say which element).
        assert_eq!((e.line, e.column), (5, 9), "{e}");
        assert!(
            e.to_string()
                .starts_with("bad.toml:5:9: grid.phi[1] = 0.9: "),
            "{e}"
        );
        let mut k = e.clone();
        k.value = None;
        assert_eq!(
            k.to_string(),
            format!("bad.toml:5:9: grid.phi[1]: {}", e.message)
        );
        k.key = None;
        assert_eq!(k.to_string(), format!("bad.toml:5:9: {}", e.message));
        // On the first line, column 1.
        let e = err(&format!("speed = 3\n{GOOD}"));
        assert_eq!((e.line, e.column), (1, 1), "{e}");
    }

    /// Whole numbers: N as an integer in 0..=u32::MAX (a fraction of one, a negative one and
    /// one past u32 refused, each with its reason); phi as an integer is a number, judged as
    /// phi (0 is no volume fraction), not refused as the wrong type.
    #[test]
    fn whole_numbers_and_integer_fractions() {
        for (n, why) in [
            ("-5", "must lie in 0..=4294967295"),
            ("4294967296", "must lie in 0..=4294967295"),
            ("1.5", "expected a whole number"),
        ] {
            let e = err(&GOOD.replace("n = 1000", &format!("n = {n}")));
            assert_eq!(e.key.as_deref(), Some("grid.n"), "{e}");
            assert!(e.message.contains(why), "{n}: {e}");
        }
        let ok = parse("ok.toml", &GOOD.replace("n = 1000", "n = 4294967295"));
        assert!(
            ok.as_ref()
                .err()
                .is_none_or(|e| !e.message.contains("must lie in")),
            "u32::MAX is a whole number in range: {ok:?}"
        );
        for (seed, why) in [
            ("-1", "a seed is a non-negative whole number"),
            ("1.5", "expected a whole number"),
        ] {
            let e = err(&GOOD.replace("{ first = 3, count = 2 }", &format!("[{seed}]")));
            assert_eq!(e.key.as_deref(), Some("grid.seed[0]"), "{e}");
            assert!(e.message.contains(why), "{seed}: {e}");
        }
        let e = err(&GOOD.replace("phi = [\"1.95%\", 0.01]", "phi = [0]"));
        assert_eq!(e.key.as_deref(), Some("grid.phi[0]"), "{e}");
        assert!(!e.message.contains("expected a number"), "{e}");
    }
}

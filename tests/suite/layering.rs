//! The dependency rules of ARCHITECTURE.md, read from the source: every `crate::` path in the
//! library's files of `src/` (imports and inline paths; comments aside) names a module the
//! rules allow, the pure modules name no async runtime, database, file system, process,
//! environment or clock, and the binary (`src/main.rs`, `src/cli/`) reaches the library only
//! through its stable API.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The top-level modules and what each may use of the crate (besides itself).
const ALLOWED: &[(&str, &[&str])] = &[
    ("sim", &[]),
    ("analysis", &["sim"]),
    ("campaign", &["sim", "analysis"]),
    ("store", &[]),
    ("sched", &[]),
    ("report", &["store", "analysis", "sim"]),
    ("export", &["store", "analysis"]),
    (
        "exec",
        &[
            "sim", "analysis", "campaign", "store", "report", "export", "sched",
        ],
    ),
    (
        "project",
        &[
            "sim", "analysis", "campaign", "store", "report", "export", "sched", "exec",
        ],
    ),
];

/// What the binary may name of the library (`sweep::X`): the front door and the pure modules,
/// besides the items re-exported at the root. The engine, the store, the report and the
/// schedulers are reached through `sweep::project`.
const STABLE: &[&str] = &["project", "campaign", "sim", "analysis"];
/// The library's internal modules, which the binary may not name.
const INTERNAL: &[&str] = &["exec", "store", "report", "export", "sched"];

/// Paths a pure module must not name: it computes, and the caller does the I/O.
///
/// Threads are allowed in one form: `std::thread::scope`, which `sim::parallel` uses to run one
/// simulation on several cores. Scoped threads end before the call that made them returns, so
/// a call is still a function of its inputs (the serial bits at any thread count, tested in
/// `parallel.rs`), and nothing outlives it. A detached thread, a sleep (the clock) or a thread
/// pool of its own (rayon's, shared with the caller's) are not.
const IMPURE: &[&str] = &[
    "thread::spawn",
    "thread::sleep",
    "thread::Builder",
    "tokio::",
    "sqlx::",
    "std::fs",
    "std::net",
    "std::process",
    "std::env",
    "std::time::Instant",
    "std::time::SystemTime",
    "Instant::now",
    "SystemTime::now",
    "rayon::",
];
const PURE: &[&str] = &["sim", "analysis", "campaign"];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The top-level modules a line names through `crate::` (`crate::a::b`, `crate::{a, b::c}`).
fn named(line: &str) -> Vec<String> {
    named_after(line, "crate::")
}

/// The first path segments after each `prefix` of a line (`sweep::` for the binary).
fn named_after(line: &str, prefix: &str) -> Vec<String> {
    let mut out = vec![];
    let mut rest = line;
    while let Some(at) = rest.find(prefix) {
        // `mycrate::` is not `crate::`.
        let glued = rest[..at]
            .chars()
            .next_back()
            .is_some_and(|c| c.is_alphanumeric() || c == '_');
        let after = &rest[at + prefix.len()..];
        if glued {
            rest = after;
            continue;
        }
        if let Some(group) = after.strip_prefix('{') {
            // Items at depth one of the group.
            let (mut depth, mut item) = (0, String::new());
            for ch in group.chars() {
                match ch {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        out.push(std::mem::take(&mut item));
                        continue;
                    }
                    _ => {}
                }
                if depth == 0 {
                    item.push(ch);
                }
            }
            out.push(item);
        } else {
            out.push(after.to_string());
        }
        rest = after;
    }
    out.into_iter()
        .map(|s| {
            s.trim()
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect::<String>()
        })
        .filter(|s| !s.is_empty() && s != "self")
        .collect()
}

fn code_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim_start().starts_with("//"))
}

#[test]
fn dependencies_point_one_way() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = vec![];
    sources(&src, &mut files);
    files.sort();
    let modules: BTreeSet<&str> = ALLOWED.iter().map(|(m, _)| *m).collect();
    let mut bad = vec![];
    let mut seen = BTreeSet::new();
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_str()
            .unwrap();
        let module = first.trim_end_matches(".rs");
        if module == "lib" {
            continue;
        }
        if module == "main" || module == "cli" {
            binary(f, rel, &mut bad, &mut seen);
            continue;
        }
        let allowed = ALLOWED
            .iter()
            .find(|(m, _)| *m == module)
            .unwrap_or_else(|| panic!("src/{} belongs to no module of the rules: add it to ALLOWED and to ARCHITECTURE.md", rel.display()))
            .1;
        let text = std::fs::read_to_string(f).unwrap();
        for (n, line) in code_lines(&text) {
            for m in named(line) {
                if m != module && modules.contains(m.as_str()) {
                    seen.insert((module.to_string(), m.clone()));
                    if !allowed.contains(&m.as_str()) {
                        bad.push(format!(
                            "src/{}:{n}: {module} may not use {m}: {}",
                            rel.display(),
                            line.trim()
                        ));
                    }
                }
            }
            if PURE.contains(&module) {
                for p in IMPURE {
                    if line.contains(p) {
                        bad.push(format!(
                            "src/{}:{n}: {module} is pure and names {p}: {}",
                            rel.display(),
                            line.trim()
                        ));
                    }
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "forbidden dependencies:\n{}",
        bad.join("\n")
    );
    // The scan sees the edges that exist, so it is not passing for want of reading them.
    for edge in [
        ("analysis", "sim"),
        ("exec", "store"),
        ("project", "exec"),
        ("cli", "project"),
        ("report", "store"),
    ] {
        assert!(
            seen.contains(&(edge.0.to_string(), edge.1.to_string())),
            "{edge:?} not seen: {seen:?}"
        );
    }
}

/// A file of the binary: no `crate::` path but its own `crate::cli`, and of the library only
/// the stable modules and the root's items.
fn binary(f: &Path, rel: &Path, bad: &mut Vec<String>, seen: &mut BTreeSet<(String, String)>) {
    let text = std::fs::read_to_string(f).unwrap();
    for (n, line) in code_lines(&text) {
        for m in named(line) {
            if m != "cli" {
                bad.push(format!(
                    "src/{}:{n}: the binary names crate::{m}, which is the library's (use sweep::): {}",
                    rel.display(),
                    line.trim()
                ));
            }
        }
        for m in named_after(line, "sweep::") {
            let first_upper = m.chars().next().is_some_and(|c| c.is_uppercase());
            if STABLE.contains(&m.as_str()) {
                seen.insert(("cli".to_string(), m.clone()));
            } else if INTERNAL.contains(&m.as_str()) || !(first_upper || m == "load_sweep_file") {
                bad.push(format!(
                    "src/{}:{n}: the binary may not use sweep::{m} (the library's internals; go through sweep::project): {}",
                    rel.display(),
                    line.trim()
                ));
            }
        }
    }
}

#[test]
fn the_scan_reads_every_form_of_path() {
    assert_eq!(
        named_after("use sweep::{Project, exec::x};", "sweep::"),
        ["Project", "exec"]
    );
    assert!(named("use mycrate::sim;").is_empty());
    assert_eq!(named("use crate::sim::Sim;"), ["sim"]);
    assert_eq!(
        named("use crate::{sim::{Sim, Params}, store, analysis::fit};"),
        ["sim", "store", "analysis"]
    );
    assert_eq!(
        named("let x = crate::analysis::frame::Frame::of(&s) + crate::sim::D;"),
        ["analysis", "sim"]
    );
    assert!(named("use super::x; // no crate path").is_empty());
}

//! The validation scripts (`scripts/*.py`) redraw VALIDATION.md from the repository's kept
//! exports; where they repeat a computation of the library, they must give its numbers.

use super::util::{python_env, tool_missing};
use std::path::Path;
use std::process::Command;
use sweep::analysis::fit::fit_size_limit;

/// `size_limit` of `scripts/lib/validation.py` (the extrapolation to N -> infinity that
/// `against-n.py` and `percolation.py` print) is the report's `fit_size_limit` over the
/// sizes with two seeds or more: the same limit, error and chi^2 / dof, with a chi^2 / dof
/// above one (which scales the error), a size of one seed and a size whose seeds agree left
/// out, and no limit from two usable sizes.
#[test]
fn the_scripts_extrapolate_in_n_as_the_report_does() {
    let Some(python) = python_env("SWEEP_TABLE_VENV", "table-readers", "import statistics") else {
        tool_missing(
            "THE TABLE READERS' PYTHON IS MISSING: the validation scripts' extrapolation was \
             not checked. Install it with scripts/install-table-readers.sh",
        );
        return;
    };
    let sizes: [(f64, &[f64]); 6] = [
        (2048.0, &[4.1, 4.3, 3.9, 4.2]),
        (4096.0, &[5.0, 5.2, 4.9]),
        (8192.0, &[3.7, 3.9, 3.6, 3.8, 4.0]),
        (16384.0, &[3.98, 3.98]),
        (32768.0, &[4.6, 4.4]),
        (131072.0, &[5.0]),
    ];
    let mean_se = |v: &[f64]| {
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
        (m, (var / n).sqrt())
    };
    let rows: Vec<(f64, f64, f64)> = sizes
        .iter()
        .filter(|(_, v)| v.len() >= 2)
        .map(|&(n, v)| {
            let (m, se) = mean_se(v);
            (n, m, se)
        })
        .collect();
    let want = fit_size_limit(&rows).unwrap();
    assert_eq!(want.sizes, 4, "the size whose seeds agree has no error");
    assert!(want.chi2_dof > 1.0, "{}", want.chi2_dof);
    let run = |points: &str| -> Vec<f64> {
        let lib = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/lib");
        let o = Command::new(&python)
            .arg("-c")
            .arg(format!(
                "import sys; sys.path.insert(0, {lib:?}); from validation import size_limit\n\
                 r = size_limit({points})\n\
                 print('none' if r is None else ' '.join(repr(float(x)) for x in r))"
            ))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let out = String::from_utf8(o.stdout).unwrap();
        if out.trim() == "none" {
            return vec![];
        }
        out.split_whitespace().map(|x| x.parse().unwrap()).collect()
    };
    let points = |s: &[(f64, &[f64])]| {
        let items: Vec<String> = s.iter().map(|(n, v)| format!("({n}, {v:?})")).collect();
        format!("[{}]", items.join(", "))
    };
    let got = run(&points(&sizes));
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
    assert_eq!(got.len(), 4, "{got:?}");
    assert!(close(got[0], want.value), "{} {}", got[0], want.value);
    assert!(close(got[1], want.stderr), "{} {}", got[1], want.stderr);
    assert!(close(got[2], want.chi2_dof), "{} {}", got[2], want.chi2_dof);
    assert_eq!(got[3], want.sizes as f64);
    // Two sizes with errors (and one of a single seed) allow no limit, in either.
    let few = [sizes[0], sizes[1], sizes[5]];
    assert!(run(&points(&few)).is_empty());
    assert!(fit_size_limit(&[rows[0], rows[1]]).is_err());
}

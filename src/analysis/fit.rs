//! Fits of the closed forms in MODEL.md ("Closed forms"; their windows in "Fits and their windows"). Each returns the value with its
//! standard error, the window it used and a goodness figure, or says why there is no number.

use serde::Serialize;

/// A fitted value with what a user needs to judge it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fit {
    pub value: f64,
    pub stderr: f64,
    /// The window in the independent variable: [from, to].
    pub window: (f64, f64),
    /// Points inside the window.
    pub points: usize,
    /// Root mean square residual of the fitted relation (in its linearised form).
    pub rms: f64,
}

#[derive(Clone, Debug, PartialEq, thiserror::Error, Serialize)]
pub enum FitError {
    #[error("too few points in the window: {got} (need {need})")]
    TooFewPoints { got: usize, need: usize },
    #[error("the data do not decay: the fitted slope is {slope}")]
    NoDecay { slope: f64 },
    #[error("the fit did not converge")]
    NoConvergence,
    #[error("no spanning cluster: the window starts at t_c")]
    NoSpanningCluster,
}

/// Early cooling T(t) = T0 (1 - t/t0)^2, with T0 = T(0) known: fits t0 on the samples with
/// `T > t_min` (t > 0), through the linear form sqrt(T / T0) = 1 - t / t0 with its intercept fixed
/// at 1 (least squares in 1/t0).
pub fn fit_t0(t: &[f64], temperature: &[f64], t_initial: f64, t_min: f64) -> Result<Fit, FitError> {
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(temperature)
        .filter(|&(&ti, &ti_t)| ti > 0.0 && ti_t > t_min)
        .map(|(&ti, &tt)| (ti, (tt / t_initial).sqrt()))
        .collect();
    if pts.len() < 3 {
        return Err(FitError::TooFewPoints {
            got: pts.len(),
            need: 3,
        });
    }
    let stt: f64 = pts.iter().map(|(x, _)| x * x).sum();
    let sty: f64 = pts.iter().map(|(x, y)| x * (1.0 - y)).sum();
    let s = sty / stt;
    if !(s > 0.0) {
        return Err(FitError::NoDecay { slope: -s });
    }
    let ss: f64 = pts.iter().map(|(x, y)| (y - (1.0 - s * x)).powi(2)).sum();
    let dof = (pts.len() - 1) as f64;
    let sigma = (ss / dof).sqrt();
    let se_s = sigma / stt.sqrt();
    let window = (pts[0].0, pts[pts.len() - 1].0);
    Ok(Fit {
        value: 1.0 / s,
        stderr: se_s / (s * s),
        window,
        points: pts.len(),
        rms: (ss / pts.len() as f64).sqrt(),
    })
}

/// Least squares y = a + b x: (a, b, standard error of b, rms residual).
fn linear(x: &[f64], y: &[f64]) -> (f64, f64, f64, f64) {
    let l = line(x, y);
    (l.intercept, l.slope, l.slope_stderr, l.rms)
}

/// A straight line fitted by least squares.
pub struct Line {
    pub intercept: f64,
    pub slope: f64,
    pub slope_stderr: f64,
    /// Sum of squared residuals, and its root mean square.
    pub ss: f64,
    pub rms: f64,
}

pub fn line(x: &[f64], y: &[f64]) -> Line {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let b = sxy / sxx;
    let a = my - b * mx;
    let ss: f64 = x.iter().zip(y).map(|(u, v)| (v - a - b * u).powi(2)).sum();
    let se = if x.len() > 2 {
        (ss / (n - 2.0) / sxx).sqrt()
    } else {
        f64::NAN
    };
    Line {
        intercept: a,
        slope: b,
        slope_stderr: se,
        ss,
        rms: (ss / n).sqrt(),
    }
}

/// A quantity extrapolated to N -> infinity: y(N) = a + b N^(-1/3) (MODEL.md, "Extrapolation in
/// N").
#[derive(Clone, Debug, PartialEq)]
pub struct SizeLimit {
    /// a, the value at N -> infinity, and its standard error.
    pub value: f64,
    pub stderr: f64,
    /// b, the coefficient of N^(-1/3).
    pub slope: f64,
    /// chi^2 of the fit per degree of freedom (sizes - 2).
    pub chi2_dof: f64,
    pub sizes: usize,
}

/// Fits y = a + b N^(-1/3) to `(N, y, se)`, one row per size, weighted by 1 / se^2 (weighted
/// least squares). At fixed phi the box side L grows as N^(1/3), so the term is a correction in
/// 1 / L. The standard error of a is the fit's, scaled up by sqrt(chi^2 / dof) when the points
/// scatter more than their errors say (never down). Needs three sizes with an error above 0.
pub fn fit_size_limit(rows: &[(f64, f64, f64)]) -> Result<SizeLimit, FitError> {
    let rows: Vec<(f64, f64, f64)> = rows
        .iter()
        .filter(|r| r.0 > 0.0 && r.1.is_finite() && r.2 > 0.0 && r.2.is_finite())
        .copied()
        .collect();
    if rows.len() < 3 {
        return Err(FitError::TooFewPoints {
            got: rows.len(),
            need: 3,
        });
    }
    let (mut s, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(n, y, se) in &rows {
        let (x, w) = (n.powf(-1.0 / 3.0), 1.0 / (se * se));
        s += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
    }
    let det = s * sxx - sx * sx;
    if !(det > 0.0) {
        return Err(FitError::TooFewPoints { got: 1, need: 3 });
    }
    let a = (sxx * sy - sx * sxy) / det;
    let b = (s * sxy - sx * sy) / det;
    let chi2: f64 = rows
        .iter()
        .map(|&(n, y, se)| ((y - a - b * n.powf(-1.0 / 3.0)) / se).powi(2))
        .sum();
    let chi2_dof = chi2 / (rows.len() - 2) as f64;
    Ok(SizeLimit {
        value: a,
        stderr: (sxx / det * chi2_dof.max(1.0)).sqrt(),
        slope: b,
        chi2_dof,
        sizes: rows.len(),
    })
}

/// Aggregation: r_g ~ m^(1/D_f). Fits log r_g against log m over the given clusters (mass,
/// radius of gyration) with mass >= `m_min`; D_f = 1 / slope. The window is in mass.
pub fn fit_fractal_dimension(clusters: &[(u32, f64)], m_min: u32) -> Result<Fit, FitError> {
    let pts: Vec<(f64, f64)> = clusters
        .iter()
        .filter(|&&(m, rg)| m >= m_min && rg > 0.0)
        .map(|&(m, rg)| ((m as f64).ln(), rg.ln()))
        .collect();
    let distinct = {
        let mut ms: Vec<u64> = pts.iter().map(|p| p.0.to_bits()).collect();
        ms.sort_unstable();
        ms.dedup();
        ms.len()
    };
    if pts.len() < 3 || distinct < 2 {
        return Err(FitError::TooFewPoints {
            got: pts.len().min(distinct),
            need: 3,
        });
    }
    let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
    let (_, b, se, rms) = linear(&x, &y);
    if !(b > 0.0) {
        return Err(FitError::NoDecay { slope: b });
    }
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    Ok(Fit {
        value: 1.0 / b,
        stderr: se / (b * b),
        window: (lo.exp(), hi.exp()),
        points: pts.len(),
        rms,
    })
}

/// int_a^b exp(1/x) dx for 0 < a, b (Simpson's rule in u = 1/x, where it is exp(u) / u^2).
fn integral_exp_inv(a: f64, b: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    let (ua, ub) = (1.0 / a, 1.0 / b);
    let k = 256;
    let h = (ub - ua) / k as f64;
    let f = |u: f64| u.exp() / (u * u);
    let mut s = f(ua) + f(ub);
    for i in 1..k {
        s += f(ua + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    // dx = -du / u^2, so int_a^b exp(1/x) dx = -int_ua^ub exp(u) / u^2 du.
    -s * h / 3.0
}

/// The temperature a time `dt` after (t1, T1) on the late law: the T with
/// g(u) = int_T^{T1} exp(1/x) dx = gamma dt, u = 1/T. Newton's method on ln g (about
/// u - 2 ln u for large u, so nearly linear), kept inside a bracket that bisection shrinks.
pub fn late_law_temperature(temp1: f64, gamma: f64, dt: f64) -> f64 {
    let target = gamma * dt;
    if !(target > 0.0) {
        return temp1;
    }
    let g = |u: f64| -integral_exp_inv(temp1, 1.0 / u);
    let (mut lo, mut hi) = (1.0 / temp1, 700.0);
    if g(hi) <= target {
        return 1.0 / hi;
    }
    let mut u = (lo + 1.0).max(target.ln()).min(hi);
    for _ in 0..200 {
        let gu = g(u);
        if gu < target {
            lo = u;
        } else {
            hi = u;
        }
        // d ln g / du = g' / g with g' = e^u / u^2.
        let slope = u.exp() / (u * u) / gu;
        let mut next = u - (gu.ln() - target.ln()) / slope;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - u).abs() <= 1e-14 * u || hi - lo <= 1e-14 * u {
            return 1.0 / next;
        }
        u = next;
    }
    1.0 / u
}

/// Late cooling dT/dt = -gamma exp(-dE / T) (dE = 1), integrated:
/// int_{T1}^{T} exp(1/x) dx = -gamma (t - t1), with (t1, T1) the first sample at or below
/// `t_max_temperature` (T well below dE), fitted to the samples after it.
///
/// Least squares in ln T: gamma minimises sum (ln T_k - ln T_law(t_k))^2, by Gauss-Newton from
/// a start found by the weighted linear fit of the integral. So every sample counts by its
/// relative error in T, as the curve is seen on the late-cooling figure, and `rms` is the rms of
/// ln T about the law. (A plain linear fit of the integral is ruled by the coldest few samples,
/// as the integral grows like exp(1/T), and the law it gives misses the rest of the window.)
/// Samples colder than 1/700 (where exp(1/T) overflows) are left out.
pub fn fit_gamma(t: &[f64], temperature: &[f64], t_max_temperature: f64) -> Result<Fit, FitError> {
    let first = temperature
        .iter()
        .position(|&x| x <= t_max_temperature && x > 0.0);
    let Some(k1) = first else {
        return Err(FitError::TooFewPoints { got: 0, need: 3 });
    };
    let (t1, temp1) = (t[k1], temperature[k1]);
    let pts: Vec<(f64, f64)> = (k1 + 1..t.len())
        .filter(|&k| temperature[k] > 1.0 / 700.0)
        .map(|k| (t[k] - t1, temperature[k]))
        .collect();
    if pts.len() < 3 {
        return Err(FitError::TooFewPoints {
            got: pts.len(),
            need: 3,
        });
    }
    // Start: int_{T1}^{T} exp(1/x) dx = -gamma dt, each residual weighted by exp(-1/T) / T,
    // which turns an error in the integral into one in ln T to first order.
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for &(dt, x) in &pts {
        let w = ((-1.0 / x).exp() / x).powi(2);
        sxx += w * dt * dt;
        sxy += w * dt * integral_exp_inv(temp1, x);
    }
    let mut gamma = -sxy / sxx;
    if !(gamma > 0.0) {
        return Err(FitError::NoDecay { slope: -gamma });
    }
    // Gauss-Newton on r_k = ln T_k - ln T_law(t_k; gamma), d r_k / d gamma = dt e^(-1/T) / T.
    let residuals = |gamma: f64| -> (f64, f64, f64) {
        let (mut ss, mut jr, mut jj) = (0.0, 0.0, 0.0);
        for &(dt, x) in &pts {
            let law = late_law_temperature(temp1, gamma, dt);
            let r = x.ln() - law.ln();
            let j = dt * (-1.0 / law).exp() / law;
            ss += r * r;
            jr += j * r;
            jj += j * j;
        }
        (ss, jr, jj)
    };
    let (mut ss, mut jr, mut jj) = residuals(gamma);
    let mut converged = false;
    for _ in 0..100 {
        let mut step = -jr / jj;
        // Halve a step that leaves gamma > 0 or does not lower the sum of squares.
        let mut taken = false;
        for _ in 0..60 {
            let g = gamma + step;
            if g > 0.0 {
                let next = residuals(g);
                if next.0 <= ss {
                    gamma = g;
                    (ss, jr, jj) = next;
                    taken = true;
                    break;
                }
            }
            step *= 0.5;
        }
        if !taken || step.abs() <= 1e-9 * gamma {
            converged = true;
            break;
        }
    }
    if !converged || !(jj > 0.0) {
        return Err(FitError::NoConvergence);
    }
    Ok(Fit {
        value: gamma,
        stderr: (ss / (pts.len() - 1) as f64 / jj).sqrt(),
        window: (t1, t[t.len() - 1]),
        points: pts.len(),
        rms: (ss / pts.len() as f64).sqrt(),
    })
}

/// Cluster growth n_cl ~ (t - t*)^(-xi) on the samples with t in `window`: t* is found by a
/// scan of candidate values from `t_star_min` up to just below the window (the one with the least
/// residual of the linear fit of log n_cl against log(t - t*)), then xi = -slope. Returns (xi, t*).
pub fn fit_growth(
    t: &[f64],
    n_clusters: &[f64],
    window: (f64, f64),
    t_star_min: f64,
) -> Result<(Fit, f64), FitError> {
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(n_clusters)
        .filter(|&(&x, &n)| x >= window.0 && x <= window.1 && n > 0.0)
        .map(|(&x, &n)| (x, n))
        .collect();
    if pts.len() < 4 {
        return Err(FitError::TooFewPoints {
            got: pts.len(),
            need: 4,
        });
    }
    let start = pts[0].0;
    let mut best: Option<(f64, f64, f64, f64, f64)> = None; // (rms, t*, slope, se, .)
    let steps = 400;
    for s in 0..steps {
        // t* from t_star_min up to just below the first point of the window.
        let lo = t_star_min.clamp(0.0, start);
        let ts = lo + (start - lo) * (s as f64 / steps as f64);
        let x: Vec<f64> = pts.iter().map(|p| (p.0 - ts).ln()).collect();
        let y: Vec<f64> = pts.iter().map(|p| p.1.ln()).collect();
        let (_, b, se, rms) = linear(&x, &y);
        if best.is_none_or(|bst| rms < bst.0) {
            best = Some((rms, ts, b, se, 0.0));
        }
    }
    let (rms, ts, b, se, _) = best.expect("at least one candidate");
    if !(b < 0.0) {
        return Err(FitError::NoDecay { slope: -b });
    }
    Ok((
        Fit {
            value: -b,
            stderr: se,
            window,
            points: pts.len(),
            rms,
        },
        ts,
    ))
}

#[cfg(test)]
mod tests {

    /// y = 2 + 3 N^(-1/3) at N = 1000, 8000, 64000 (x = 0.1, 0.05, 0.025), each +- 0.1: a = 2
    /// exactly, with the standard error of the weighted fit, sqrt(Sxx / det) = sqrt(0.015), since
    /// chi^2 = 0 does not scale it down.
    #[test]
    fn the_size_limit_of_exact_points_is_their_intercept() {
        let rows: Vec<(f64, f64, f64)> = [1000.0, 8000.0, 64000.0]
            .iter()
            .map(|&n: &f64| (n, 2.0 + 3.0 * n.powf(-1.0 / 3.0), 0.1))
            .collect();
        let f = fit_size_limit(&rows).unwrap();
        assert!((f.value - 2.0).abs() < 1e-12, "{f:?}");
        assert!((f.slope - 3.0).abs() < 1e-10, "{f:?}");
        assert!((f.stderr - 0.015f64.sqrt()).abs() < 1e-12, "{f:?}");
        assert!(f.chi2_dof < 1e-20 && f.sizes == 3, "{f:?}");
    }

    /// Points that scatter by 5 times their errors widen the error of a by sqrt(chi^2 / dof);
    /// a size without an error (one seed) does not count, and two sizes are too few.
    #[test]
    fn the_size_limit_widens_with_scatter_and_needs_three_sizes() {
        let rows = [
            (1000.0, 2.3 + 0.5, 0.1),
            (8000.0, 2.15 - 0.5, 0.1),
            (64000.0, 2.075 + 0.5, 0.1),
            (512000.0, 2.0375 - 0.5, 0.1),
        ];
        let f = fit_size_limit(&rows).unwrap();
        assert!(f.chi2_dof > 10.0, "{f:?}");
        let unscaled =
            fit_size_limit(&[rows[0], rows[1], rows[2], rows[3]].map(|r| (r.0, r.1, 1.0)))
                .unwrap()
                .stderr
                / 10.0;
        assert!(
            (f.stderr / unscaled - f.chi2_dof.sqrt()).abs() < 1e-9,
            "{f:?} {unscaled}"
        );
        let too_few = fit_size_limit(&[rows[0], rows[1], (64000.0, 2.0, 0.0)]);
        assert_eq!(too_few, Err(FitError::TooFewPoints { got: 2, need: 3 }));
    }
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// Three points worked by hand, with T0 = 1 so that y = sqrt(T): x = 1, 2, 3 and
    /// 1 - y = 0.1, 0.2, 0.4. Then sum x^2 = 14, sum x (1 - y) = 1.7, the slope s = 17/140 and
    /// t0 = 1/s = 140/17. The residuals y - (1 - s x) are 3/140, 6/140 and -5/140, so their sum of
    /// squares is 70/140^2 = 1/280; with 2 degrees of freedom sigma^2 = 1/560, the slope's
    /// standard error is sigma / sqrt(14) = 1/sqrt(7840), and t0's is that over s^2; the rms is
    /// sqrt(1/840). A sample at t = 0 and one with T exactly at the threshold are left out.
    #[test]
    fn t0_and_its_error_by_hand() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let temp = [1.0, 0.81, 0.64, 0.36, 0.25];
        let f = fit_t0(&t, &temp, 1.0, 0.25).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(close(f.value, 140.0 / 17.0), "{f:?}");
        assert!(
            close(f.stderr, (140.0f64 / 17.0).powi(2) / 7840f64.sqrt()),
            "{f:?}"
        );
        assert!(close(f.rms, (1.0f64 / 840.0).sqrt()), "{f:?}");
        assert_eq!((f.points, f.window), (3, (1.0, 3.0)));
        // Warming instead of cooling: no decay, with the slope of 1 - y against t (-0.6/14).
        let warm = [1.0, 1.21, 1.21, 1.21, 0.1];
        match fit_t0(&t, &warm, 1.0, 0.25) {
            Err(FitError::NoDecay { slope }) => assert!(close(slope, 0.6 / 14.0), "{slope}"),
            other => panic!("{other:?}"),
        }
        // Two points are too few.
        assert!(matches!(
            fit_t0(&t[..3], &temp[..3], 1.0, 0.25),
            Err(FitError::TooFewPoints { got: 2, need: 3 })
        ));
    }

    #[test]
    fn recovers_t0_from_noisy_haff_cooling() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
        let (t0, temp0) = (600.0, 45.0);
        let t: Vec<f64> = (1..200).map(|k| k as f64 * 4.0).collect();
        let temp: Vec<f64> = t
            .iter()
            .map(|&x| {
                temp0 * (1.0 - x / t0).max(0.0).powi(2) * (1.0 + 0.01 * (rng.random::<f64>() - 0.5))
            })
            .collect();
        let f = fit_t0(&t, &temp, temp0, 5.0).unwrap();
        assert!((f.value / t0 - 1.0).abs() < 3e-3, "{f:?}");
        assert!(f.stderr > 0.0 && f.stderr < 0.01 * t0, "{f:?}");
        assert!(f.window.1 <= t0 * (1.0 - (5.0f64 / 45.0).sqrt()) + 4.0);
        assert!(fit_t0(&t[..2], &temp[..2], temp0, 5.0).is_err());
        let flat = vec![temp0; t.len()];
        assert!(matches!(
            fit_t0(&t, &flat, temp0, 5.0),
            Err(FitError::NoDecay { .. })
        ));
    }

    /// x = 0, 1, 2, 3 and y = 1, 3, 2, 5: mean x 1.5, mean y 2.75, S_xx = 5, S_xy = 5.5, so the
    /// slope is 1.1 and the intercept 2.75 - 1.1 x 1.5 = 1.1. The residuals are -0.1, 0.8, -1.3
    /// and 0.6: their sum of squares 2.7, the slope's standard error sqrt(2.7 / 2 / 5), the rms
    /// sqrt(2.7 / 4).
    #[test]
    fn a_line_by_hand() {
        let l = line(&[0.0, 1.0, 2.0, 3.0], &[1.0, 3.0, 2.0, 5.0]);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
        assert!(
            close(l.slope, 1.1) && close(l.intercept, 1.1),
            "{} {}",
            l.slope,
            l.intercept
        );
        assert!(close(l.ss, 2.7), "{}", l.ss);
        assert!(close(l.slope_stderr, 0.27f64.sqrt()), "{}", l.slope_stderr);
        assert!(close(l.rms, 0.675f64.sqrt()), "{}", l.rms);
        // Three points: x = 0, 1, 2 and y = 0, 2, 1 give S_xx = 2, S_xy = 1, slope 0.5 and
        // intercept 0.5; residuals -0.5, 1, -0.5, so ss = 1.5 and the error sqrt(1.5 / 1 / 2).
        let three = line(&[0.0, 1.0, 2.0], &[0.0, 2.0, 1.0]);
        assert!(close(three.slope, 0.5) && close(three.intercept, 0.5));
        assert!(
            close(three.slope_stderr, 0.75f64.sqrt()),
            "{}",
            three.slope_stderr
        );
        // Two points: a line through them, no error to give.
        let two = line(&[0.0, 2.0], &[1.0, 5.0]);
        assert!(close(two.slope, 2.0) && two.slope_stderr.is_nan());
        // Not even where rounding leaves the line a residual (a sum of squares of 2e-31 here):
        // no degree of freedom is left to spread it over.
        let two = line(&[1.3, 2.9], &[0.11, -4.7]);
        assert!(
            two.ss > 0.0 && two.slope_stderr.is_nan(),
            "{:?}",
            two.slope_stderr
        );
    }

    /// D_f = 1 / slope of ln r_g against ln m, over the clusters of mass >= m_min with r_g > 0;
    /// its standard error is the slope's over the slope squared (the error of 1/b), and the
    /// window is in mass.
    #[test]
    fn fractal_dimension_its_error_and_its_window() {
        let noise = [0.1, -0.1, 0.05, 0.0];
        let kept: Vec<(u32, f64)> = [4u32, 8, 16, 32]
            .iter()
            .zip(noise)
            .map(|(&m, e)| (m, (0.5 * (m as f64).ln() + e).exp()))
            .collect();
        // Left out: a cluster below m_min and one with r_g = 0.
        let mut all = vec![(2, 5.0), (7, 0.0)];
        all.extend(&kept);
        let f = fit_fractal_dimension(&all, 3).unwrap();
        let (x, y): (Vec<f64>, Vec<f64>) =
            kept.iter().map(|&(m, r)| ((m as f64).ln(), r.ln())).unzip();
        let l = line(&x, &y);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(close(f.value, 1.0 / l.slope), "{f:?}");
        assert!(
            close(f.stderr, l.slope_stderr / (l.slope * l.slope)),
            "{f:?}"
        );
        assert!(close(f.rms, l.rms), "{f:?}");
        assert_eq!(f.points, 4);
        assert!(close(f.window.0, 4.0) && close(f.window.1, 32.0), "{f:?}");
        // Exactly three points are enough; r_g the same at every mass is no power law.
        assert!(fit_fractal_dimension(&kept[..3], 3).is_ok());
        assert!(matches!(
            fit_fractal_dimension(&kept[..2], 3),
            Err(FitError::TooFewPoints { got: 2, need: 3 })
        ));
        let flat = [(4, 1.0), (8, 1.0), (16, 1.0)];
        assert!(matches!(
            fit_fractal_dimension(&flat, 3),
            Err(FitError::NoDecay { .. })
        ));
    }

    #[test]
    fn fractal_dimension_from_gyration() {
        // r_g = 0.8 m^(1/2) exactly: D_f = 2.
        let c: Vec<(u32, f64)> = (2..200).map(|m| (m, 0.8 * (m as f64).sqrt())).collect();
        let f = fit_fractal_dimension(&c, 2).unwrap();
        assert!((f.value - 2.0).abs() < 1e-9, "{f:?}");
        assert!(fit_fractal_dimension(&[(5, 1.0), (5, 1.1)], 2).is_err());
    }

    #[test]
    fn integral_of_exp_inverse() {
        // Against a fine trapezoid sum in x on [0.2, 0.5].
        let (a, b) = (0.5f64, 0.2f64);
        let n = 200_000;
        let h = (b - a) / n as f64;
        let mut s = 0.5 * ((1.0 / a).exp() + (1.0 / b).exp());
        for i in 1..n {
            s += (1.0 / (a + i as f64 * h)).exp();
        }
        let trap = s * h;
        assert!((integral_exp_inv(a, b) / trap - 1.0).abs() < 1e-7);
    }

    /// A gas that warms after its first cold sample has no decay rate: the error reports the
    /// fitted slope of the temperature, positive (gamma itself would be negative).
    #[test]
    fn a_warming_gas_has_no_gamma_and_its_slope_is_positive() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let temperature = [0.20, 0.21, 0.22, 0.23, 0.24];
        match fit_gamma(&t, &temperature, 0.3) {
            Err(FitError::NoDecay { slope }) => assert!(slope > 0.0, "{slope}"),
            other => panic!("{other:?}"),
        }
    }

    /// A sample at zero temperature (a gas at rest) is not where the late law starts: the fit
    /// starts at the first positive sample below the threshold, here the second.
    #[test]
    fn the_late_law_starts_at_a_positive_temperature() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let temperature = [0.0, 0.2, 0.19, 0.18, 0.17, 0.16];
        let f = fit_gamma(&t, &temperature, 0.3).unwrap();
        assert_eq!((f.window, f.points), ((1.0, 5.0), 4), "{f:?}");
    }

    /// The late law's integral against values computed apart from it, by Simpson's rule in x
    /// with 4 * 10^5 intervals (converged to 10^-13): int_1^2 exp(1/x) dx = 2.0200586244339
    /// (= 2 e^(1/2) - e - Ei(1/2) + Ei(1)), and int_0.4^0.1 exp(1/x) dx = -287.38162845091.
    #[test]
    fn the_late_laws_integral_against_values_computed_apart() {
        for (a, b, want) in [(1.0, 2.0, 2.0200586244339), (0.4, 0.1, -287.38162845091)] {
            let got = integral_exp_inv(a, b);
            // The 256 intervals in u are good to 1.7e-9 over u = 2.5 to 10.
            assert!(
                (got / want - 1.0).abs() < 1e-8,
                "{a} to {b}: {got}, not {want}"
            );
        }
        assert_eq!(integral_exp_inv(0.3, 0.3), 0.0);
    }

    /// A gas whose temperature no longer changes has no late-cooling rate either: the start's
    /// slope is exactly 0, not a gamma of 0.
    #[test]
    fn a_gas_at_a_standing_temperature_has_no_gamma() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        match fit_gamma(&t, &[0.2; 5], 0.3) {
            Err(FitError::NoDecay { slope }) => assert_eq!(slope, 0.0),
            other => panic!("{other:?}"),
        }
    }

    /// Samples on the late law itself (the solver's own temperatures, so no integration error):
    /// the least-squares minimum is gamma, and Gauss-Newton goes all the way to it, not just
    /// near it.
    #[test]
    fn gamma_of_samples_on_the_law_is_exact() {
        let gamma = 0.7;
        let t: Vec<f64> = (0..100).map(|k| 1e4 * k as f64).collect();
        let temperature: Vec<f64> = t
            .iter()
            .map(|&x| late_law_temperature(0.4, gamma, x))
            .collect();
        let f = fit_gamma(&t, &temperature, 0.4).unwrap();
        assert!((f.value / gamma - 1.0).abs() < 1e-9, "{f:?}");
        assert!(f.rms < 1e-9, "{f:?}");
    }

    /// Fits gamma to the late law at `gamma` sampled every `dt`, with 2 % of noise in T, and
    /// asserts that the fit is the least-squares minimum of ln T: the sum of squares at
    /// gamma (1 +- 1e-6) is no lower than at gamma.
    fn assert_least_squares_minimum(gamma: f64, dt: f64) {
        let t: Vec<f64> = (0..100).map(|k| dt * k as f64).collect();
        let temperature: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(k, &x)| {
                late_law_temperature(0.4, gamma, x) * (1.0 + 0.02 * (1.7 * k as f64).sin())
            })
            .collect();
        let f = fit_gamma(&t, &temperature, 0.45).unwrap();
        let k1 = temperature.iter().position(|&x| x <= 0.45).unwrap();
        let ss = |g: f64| -> f64 {
            (k1 + 1..t.len())
                .map(|k| {
                    let law = late_law_temperature(temperature[k1], g, t[k] - t[k1]);
                    (temperature[k].ln() - law.ln()).powi(2)
                })
                .sum()
        };
        let at = ss(f.value);
        for g in [f.value * (1.0 - 1e-6), f.value * (1.0 + 1e-6)] {
            assert!(ss(g) >= at, "ss {} at {g} below {at} at {}", ss(g), f.value);
        }
    }

    /// On noisy samples the weighted start is off, and the fit must still be the minimum.
    #[test]
    fn gamma_is_the_least_squares_minimum() {
        assert_least_squares_minimum(0.7, 1e4);
    }

    /// The same at a small gamma (1e-4, the times 7000 times longer: the same curve). The stop
    /// test is relative to gamma, so Gauss-Newton still goes on to the minimum; a stop test of
    /// 1e-9 / gamma would end it a step from the start, 1e-5 away.
    #[test]
    fn gamma_is_the_least_squares_minimum_when_gamma_is_small() {
        assert_least_squares_minimum(1e-4, 7e7);
    }

    #[test]
    fn recovers_gamma_from_the_late_law() {
        // Integrate dT/dt = -gamma exp(-1/T) by small Euler steps, sample, fit.
        let gamma = 0.7;
        let (mut t, mut temp) = (0.0f64, 0.4f64);
        let (mut ts, mut tt) = (vec![], vec![]);
        let dt = 0.5;
        for step in 0..2_000_000u64 {
            if step % 20_000 == 0 {
                ts.push(t);
                tt.push(temp);
            }
            temp -= dt * gamma * (-1.0 / temp).exp();
            t += dt;
        }
        let f = fit_gamma(&ts, &tt, 0.4).unwrap();
        assert!((f.value / gamma - 1.0).abs() < 1e-3, "{f:?}");
    }

    #[test]
    fn the_late_law_solves_its_integral() {
        for (temp1, gamma, dt) in [
            (0.5, 0.7, 10.0),
            (0.4, 1.3, 1e4),
            (0.2, 0.05, 1e7),
            (0.5, 1.0, 0.0),
        ] {
            let x = late_law_temperature(temp1, gamma, dt);
            assert!(x > 0.0 && x <= temp1);
            let lhs = -integral_exp_inv(temp1, x);
            assert!(
                (lhs - gamma * dt).abs() <= 1e-9 * (gamma * dt).max(1e-300),
                "T1 {temp1} gamma {gamma} dt {dt}: T {x}, integral {lhs}"
            );
        }
    }

    /// Noise of 2 % in T, the same at every temperature: the weighted fit still finds gamma,
    /// and its rms is the noise in ln T. (Unweighted, the coldest samples' noise, blown up by
    /// exp(1/T) in I, set gamma alone.)
    #[test]
    fn recovers_gamma_from_noisy_data_with_every_sample_counting() {
        let gamma = 0.7;
        let (mut t, mut temp) = (0.0f64, 0.4f64);
        let (mut ts, mut tt) = (vec![], vec![]);
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
        for step in 0..2_000_000u64 {
            if step % 20_000 == 0 {
                ts.push(t);
                let noise: f64 = if step == 0 {
                    0.0
                } else {
                    rng.random_range(-1.0..1.0)
                };
                tt.push(temp * (1.0 + 0.02 * 3f64.sqrt() * noise));
            }
            temp -= 0.5 * gamma * (-1.0 / temp).exp();
            t += 0.5;
        }
        let f = fit_gamma(&ts, &tt, 0.4).unwrap();
        // At T ~ 0.1 an error of 2 % in T is one of about 20 % in gamma (1/T ~ ln(gamma t)), so
        // 99 samples pin gamma to about 2.5 %: the fit must say so and be within 3 of its errors.
        assert!(f.stderr / gamma < 0.05, "{f:?}");
        assert!((f.value - gamma).abs() < 3.0 * f.stderr, "{f:?}");
        assert!(
            f.rms > 0.01 && f.rms < 0.03,
            "rms {} is not the 2 % noise",
            f.rms
        );
    }

    /// The standard error gamma reports is the scatter of gamma itself: over 40 realisations of
    /// 2 % noise on the exact late law, the sample standard deviation of the fitted gamma and the
    /// mean reported error agree within the sampling error of a standard deviation from 40 values
    /// (about 11 %), and the rms is the noise.
    #[test]
    fn the_error_of_gamma_is_its_scatter() {
        let (gamma, temp1) = (0.7, 0.4);
        let dts: Vec<f64> = (0..30).map(|k| 10f64.powf(k as f64 / 5.0)).collect();
        let law: Vec<f64> = dts
            .iter()
            .map(|&dt| late_law_temperature(temp1, gamma, dt))
            .collect();
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        let (mut values, mut errors, mut rms) = (vec![], vec![], vec![]);
        for _ in 0..40 {
            let mut t = vec![0.0];
            let mut temp = vec![temp1];
            for (&dt, &x) in dts.iter().zip(&law) {
                t.push(dt);
                temp.push(x * (1.0 + 0.02 * 3f64.sqrt() * rng.random_range(-1.0..1.0)));
            }
            let f = fit_gamma(&t, &temp, temp1).unwrap();
            assert_eq!((f.points, f.window), (30, (0.0, dts[29])));
            values.push(f.value);
            errors.push(f.stderr);
            rms.push(f.rms);
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let reported = errors.iter().sum::<f64>() / n;
        assert!(
            (mean / gamma - 1.0).abs() < 3.0 * sd / n.sqrt() / gamma + 1e-3,
            "{mean} {sd}"
        );
        assert!(
            (reported / sd - 1.0).abs() < 0.35,
            "reported {reported}, scatter {sd}"
        );
        let rms_mean = rms.iter().sum::<f64>() / n;
        assert!((rms_mean / 0.02 - 1.0).abs() < 0.15, "rms {rms_mean}");
        // Three samples after the first at or below the threshold are enough, two are not.
        let mut t = vec![0.0];
        let mut temp = vec![temp1];
        for (&dt, &x) in dts.iter().zip(&law).skip(10).take(3) {
            t.push(dt);
            temp.push(x);
        }
        let f = fit_gamma(&t, &temp, temp1).unwrap();
        assert!(
            (f.value / gamma - 1.0).abs() < 1e-6 && f.points == 3,
            "{f:?}"
        );
        assert!(matches!(
            fit_gamma(&t[..3], &temp[..3], temp1),
            Err(FitError::TooFewPoints { got: 2, need: 3 })
        ));
    }

    /// An exact law n = 1e8 (t - 300)^-2 from t = 500, with the scan of t* from 100 to 500 in
    /// 400 steps of 1: t* = 300 is a point of the scan, so it is found exactly, with xi = 2 and
    /// no residual. A sample with no clusters left is left out; four samples are enough.
    #[test]
    fn growth_with_t_star_on_the_scan() {
        let t: Vec<f64> = (0..40).map(|k| 500.0 * 1.05f64.powi(k)).collect();
        let n: Vec<f64> = t.iter().map(|&x| 1e8 * (x - 300.0).powi(-2)).collect();
        let window = (500.0, t[39]);
        let (f, ts) = fit_growth(&t, &n, window, 100.0).unwrap();
        assert!((ts - 300.0).abs() < 1e-9, "{ts}");
        assert!(
            (f.value - 2.0).abs() < 1e-9 && f.rms < 1e-9 && f.points == 40,
            "{f:?}"
        );
        let (mut t0, mut n0) = (t.clone(), n.clone());
        t0.insert(10, 0.5 * (t[9] + t[10]));
        n0.insert(10, 0.0);
        let (g, gs) = fit_growth(&t0, &n0, window, 100.0).unwrap();
        assert_eq!(
            (g.value.to_bits(), gs.to_bits(), g.points),
            (f.value.to_bits(), ts.to_bits(), 40)
        );
        assert!(fit_growth(&t[..4], &n[..4], window, 100.0).is_ok());
        assert!(matches!(
            fit_growth(&t[..3], &n[..3], window, 100.0),
            Err(FitError::TooFewPoints { got: 3, need: 4 })
        ));
        // Counts that do not fall: no decay, and the slope it reports is that of the counts.
        let flat = vec![50.0; t.len()];
        assert!(matches!(
            fit_growth(&t, &flat, window, 100.0),
            Err(FitError::NoDecay { .. })
        ));
        // One cluster throughout (ln 1 = 0 exactly, so a slope of exactly 0): no decay either.
        let one = vec![1.0; t.len()];
        assert!(matches!(
            fit_growth(&t, &one, window, 100.0),
            Err(FitError::NoDecay { slope }) if slope == 0.0
        ));
        let rising: Vec<f64> = t.iter().map(|&x| 1e-3 * (x - 300.0).powi(2)).collect();
        match fit_growth(&t, &rising, window, 100.0) {
            Err(FitError::NoDecay { slope }) => assert!(slope < 0.0, "{slope}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn recovers_xi_and_t_star() {
        let (xi, t_star) = (2.0, 300.0);
        let t: Vec<f64> = (0..60).map(|k| 400.0 * 1.04f64.powi(k)).collect();
        let n: Vec<f64> = t.iter().map(|&x| 5e7 * (x - t_star).powf(-xi)).collect();
        let (f, ts) = fit_growth(&t, &n, (400.0, 1e5), 0.0).unwrap();
        assert!((f.value - xi).abs() < 0.01, "{f:?}");
        assert!((ts - t_star).abs() < 5.0, "{ts}");
        assert_eq!(f.points, 60);
        // A band that holds the true t* finds it too.
        let (f, ts_band) = fit_growth(&t, &n, (400.0, 1e5), 250.0).unwrap();
        assert!((ts_band - t_star).abs() < 5.0, "{ts_band}");
        assert!((f.value - xi).abs() < 0.01, "{f:?}");
        // A band above it ends at its lower edge, the candidate nearest the truth, and the
        // law then fits worse, with a smaller exponent (log(t - t*) is stretched at early t).
        let (high, ts_high) = fit_growth(&t, &n, (400.0, 1e5), 350.0).unwrap();
        assert!((ts_high - 350.0).abs() < 1e-9, "{ts_high}");
        assert!(high.value < xi - 0.05, "{high:?}");
        assert!(
            high.rms > 100.0 * f.rms.max(1e-12),
            "{high:?} against {f:?}"
        );
        // The window: only the samples inside it count.
        let (w, _) = fit_growth(&t, &n, (500.0, 2000.0), 0.0).unwrap();
        let inside = t.iter().filter(|&&x| (500.0..=2000.0).contains(&x)).count();
        assert_eq!(w.points, inside);
        assert!((w.value - xi).abs() < 0.01, "{w:?}");
    }
}

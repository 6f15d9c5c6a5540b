//! Fits of the closed forms in MODEL.md ("Closed forms and fits"). Each returns the value with its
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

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
}

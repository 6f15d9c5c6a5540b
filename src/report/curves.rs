//! Ensemble statistics: means with standard errors, logarithmic bins. Pure.

/// Mean and standard error of the mean (None below two values).
pub fn mean_se(x: &[f64]) -> Option<(f64, Option<f64>)> {
    let v: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return Some((m, None));
    }
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    Some((m, Some((var / n).sqrt())))
}

/// Groups (key, x, y) by key and averages x and y at each key: (x mean, y mean, y se).
pub fn average_by<K: Ord + Copy>(
    rows: impl IntoIterator<Item = (K, f64, f64)>,
) -> Vec<(f64, f64, Option<f64>)> {
    let mut m: std::collections::BTreeMap<K, (Vec<f64>, Vec<f64>)> = Default::default();
    for (k, x, y) in rows {
        let e = m.entry(k).or_default();
        e.0.push(x);
        e.1.push(y);
    }
    m.into_values()
        .filter_map(|(xs, ys)| {
            let (mx, _) = mean_se(&xs)?;
            let (my, se) = mean_se(&ys)?;
            Some((mx, my, se))
        })
        .collect()
}

/// The log bin (base 2^(1/2)) of a positive value.
pub fn log_bin(x: f64) -> i32 {
    (x.log2() * 2.0).floor() as i32
}

/// The geometric centre of a log bin.
pub fn log_bin_centre(b: i32) -> f64 {
    2f64.powf((b as f64 + 0.5) / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn means_errors_and_bins() {
        assert_eq!(mean_se(&[]), None);
        assert_eq!(mean_se(&[2.0]), Some((2.0, None)));
        let (m, se) = mean_se(&[1.0, 2.0, 3.0]).unwrap();
        assert_eq!(m, 2.0);
        assert!((se.unwrap() - (1.0f64 / 3.0).sqrt()).abs() < 1e-15);
        let a = average_by([(1, 0.1, 1.0), (1, 0.1, 3.0), (0, 0.0, 5.0)]);
        assert_eq!(a[0], (0.0, 5.0, None));
        assert_eq!(a[1].1, 2.0);
        assert_eq!(log_bin(1.0), 0);
        assert_eq!(log_bin(2.0), 2);
        assert_eq!(log_bin(1.5), 1);
        assert!(log_bin_centre(0) > 1.0 && log_bin_centre(0) < 2f64.sqrt());
    }
}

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
    let mut a = Averages::new(true);
    for (k, x, y) in rows {
        a.push(k, x, y);
    }
    a.rows()
}

/// Values gathered for a mean and its standard error. `Kept` holds them, for [`mean_se`]'s two
/// passes: a point of few seeds gets the figures it always got, to the bit. `Folded` takes
/// them in one pass, so that a point of many seeds holds a few numbers whatever its size: its
/// mean is the same sum in the same order, its standard error Welford's (equal to the two
/// passes' to rounding).
#[derive(Clone, Debug)]
pub enum Tally {
    Kept(Vec<f64>),
    Folded {
        /// Values taken in, finite or not (what a bin's minimum count is checked against).
        seen: usize,
        /// The finite ones, their plain sum in order, and Welford's running mean and sum of
        /// squared deviations.
        n: usize,
        sum: f64,
        mean: f64,
        m2: f64,
    },
}

impl Tally {
    /// An empty tally that keeps its values (`keep`) or folds them.
    pub fn new(keep: bool) -> Tally {
        if keep {
            Tally::Kept(vec![])
        } else {
            Tally::Folded {
                seen: 0,
                n: 0,
                sum: 0.0,
                mean: 0.0,
                m2: 0.0,
            }
        }
    }

    pub fn push(&mut self, x: f64) {
        match self {
            Tally::Kept(v) => v.push(x),
            Tally::Folded {
                seen,
                n,
                sum,
                mean,
                m2,
            } => {
                *seen += 1;
                if x.is_finite() {
                    *n += 1;
                    *sum += x;
                    let d = x - *mean;
                    *mean += d / *n as f64;
                    *m2 += d * (x - *mean);
                }
            }
        }
    }

    /// Values taken in, finite or not.
    pub fn len(&self) -> usize {
        match self {
            Tally::Kept(v) => v.len(),
            Tally::Folded { seen, .. } => *seen,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// [`mean_se`] of the values taken in.
    pub fn mean_se(&self) -> Option<(f64, Option<f64>)> {
        match *self {
            Tally::Kept(ref v) => mean_se(v),
            Tally::Folded { n, sum, m2, .. } => {
                if n == 0 {
                    return None;
                }
                let m = sum / n as f64;
                if n < 2 {
                    return Some((m, None));
                }
                let var = m2 / (n as f64 - 1.0);
                Some((m, Some((var / n as f64).sqrt())))
            }
        }
    }
}

/// [`average_by`] taken in a row at a time: (x, y) tallied by key.
#[derive(Clone, Debug)]
pub struct Averages<K> {
    keep: bool,
    by: std::collections::BTreeMap<K, (Tally, Tally)>,
}

impl<K: Ord + Copy> Averages<K> {
    /// Keeping each key's values (`keep`), or folding them ([`Tally`]).
    pub fn new(keep: bool) -> Averages<K> {
        Averages {
            keep,
            by: Default::default(),
        }
    }

    pub fn push(&mut self, k: K, x: f64, y: f64) {
        let keep = self.keep;
        let e = self
            .by
            .entry(k)
            .or_insert_with(|| (Tally::new(keep), Tally::new(keep)));
        e.0.push(x);
        e.1.push(y);
    }

    /// (x mean, y mean, y se) of each key holding at least `min` rows, in key order.
    pub fn rows_of(&self, min: usize) -> Vec<(f64, f64, Option<f64>)> {
        self.by
            .values()
            .filter(|(xs, _)| xs.len() >= min)
            .filter_map(|(xs, ys)| {
                let (mx, _) = xs.mean_se()?;
                let (my, se) = ys.mean_se()?;
                Some((mx, my, se))
            })
            .collect()
    }

    /// (x mean, y mean, y se) at each key, in key order: what [`average_by`] gives.
    pub fn rows(&self) -> Vec<(f64, f64, Option<f64>)> {
        self.rows_of(0)
    }

    /// Each key with its y tally, in key order.
    pub fn ys(&self) -> impl Iterator<Item = (&K, &Tally)> {
        self.by.iter().map(|(k, (_, y))| (k, y))
    }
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

    /// A folded tally gives the kept one's mean to the bit (the same sum in the same order)
    /// and its standard error to rounding; non-finite values count towards its size only.
    #[test]
    fn a_folded_tally_is_the_kept_one() {
        let values: Vec<f64> = (0..1000)
            .map(|k| 1e3 + (k as f64 * 0.7).sin() * 10.0)
            .chain([f64::NAN, f64::INFINITY])
            .collect();
        let (mut kept, mut folded) = (Tally::new(true), Tally::new(false));
        for &x in &values {
            kept.push(x);
            folded.push(x);
        }
        assert_eq!(kept.len(), 1002);
        assert_eq!(folded.len(), 1002);
        let (mk, sk) = kept.mean_se().unwrap();
        let (mf, sf) = folded.mean_se().unwrap();
        assert_eq!(mk.to_bits(), mf.to_bits());
        let (sk, sf) = (sk.unwrap(), sf.unwrap());
        assert!(sk > 0.1 && ((sk - sf) / sk).abs() < 1e-12, "{sk} {sf}");
        for keep in [true, false] {
            let mut t = Tally::new(keep);
            assert!(t.is_empty() && t.mean_se().is_none());
            t.push(f64::NAN);
            assert_eq!((t.len(), t.mean_se()), (1, None));
            t.push(2.0);
            assert_eq!(t.mean_se(), Some((2.0, None)));
        }
        let mut a = Averages::new(false);
        for (k, x, y) in [(1, 0.1, 1.0), (1, 0.1, 3.0), (0, 0.0, 5.0)] {
            a.push(k, x, y);
        }
        let rows = a.rows();
        assert_eq!(rows[0], (0.0, 5.0, None));
        assert_eq!((rows[1].0, rows[1].1), (0.1, 2.0));
        assert!((rows[1].2.unwrap() - 1.0).abs() < 1e-15);
        assert_eq!(a.rows_of(2).len(), 1);
    }
}

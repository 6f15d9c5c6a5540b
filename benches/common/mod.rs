//! What the benchmarks share.

/// The median of repeated measurements (the upper one of an even count): these machines are
/// noisy, so every figure is a median.
pub fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

//! When do two spheres in free flight reach a given distance? Pure root finding, no rules.
//!
//! A pair is described by its relative position r (squared length `r2`), `b = r . v` and
//! `v2 = v . v` for the relative velocity v, at a common time. Both roots of
//! |r + v t|^2 = s^2 are computed in the cancellation-free form, so a pair that sits at distance s
//! after rounding neither tunnels (an approaching pair found slightly inside gets `Some(0)`) nor
//! meets twice (a receding pair has no approach root, whatever the rounding of `r2`).

/// Time until an approaching pair first reaches distance `sqrt(s2)`; `None` if it is receding
/// (`b >= 0`) or misses. A pair already inside by rounding and approaching gets `Some(0.0)`.
#[inline]
pub fn time_to_approach(r2: f64, b: f64, v2: f64, s2: f64) -> Option<f64> {
    if b >= 0.0 {
        return None;
    }
    let c = r2 - s2;
    let disc = b * b - v2 * c;
    if disc < 0.0 {
        return None;
    }
    // The smaller root (-b - sqrt(disc)) / v2, rewritten without cancellation.
    let t = c / (-b + disc.sqrt());
    Some(t.max(0.0))
}

/// Time until a pair inside distance `sqrt(s2)` leaves it (the larger root); `None` without
/// relative motion. A pair found outside by rounding is treated as on the sphere: a receding one
/// leaves now (`Some(0.0)`), an approaching one leaves after its closest approach.
#[inline]
pub fn time_to_exit(r2: f64, b: f64, v2: f64, s2: f64) -> Option<f64> {
    if v2 <= 0.0 {
        return None;
    }
    let c = r2 - s2;
    let q = (b * b - v2 * c).max(0.0).sqrt();
    let t = if b <= 0.0 {
        (-b + q) / v2
    } else {
        -c / (b + q)
    };
    Some(t.max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Positions along x: a pair at separation `x`, closing at speed `u` (relative velocity -u).
    fn head_on(x: f64, u: f64) -> (f64, f64, f64) {
        (x * x, -x * u, u * u)
    }

    #[test]
    fn head_on_approach_and_exit() {
        let (r2, b, v2) = head_on(10.0, 2.0);
        assert_eq!(time_to_approach(r2, b, v2, 16.0), Some(3.0));
        // Moving apart from 4 at speed 2 reaches 6 after 1.
        let (r2, b, v2) = head_on(4.0, -2.0);
        assert_eq!(time_to_approach(r2, b, v2, 16.0), None);
        assert_eq!(time_to_exit(r2, b, v2, 36.0), Some(1.0));
        // Moving together from 5 at speed 2 through the centre and out to 6: (5 + 6) / 2.
        let (r2, b, v2) = head_on(5.0, 2.0);
        assert_eq!(time_to_exit(r2, b, v2, 36.0), Some(5.5));
    }

    #[test]
    fn a_miss_has_no_root() {
        // Offset 5 sideways, moving along x: never closer than 5.
        let r = [-10.0f64, 5.0, 0.0];
        let v = [1.0f64, 0.0, 0.0];
        let r2 = r.iter().map(|x| x * x).sum::<f64>();
        let b = r[0] * v[0];
        assert_eq!(time_to_approach(r2, b, 1.0, 16.0), None);
        assert!(time_to_approach(r2, b, 1.0, 36.0).is_some());
    }

    #[test]
    fn rounding_at_the_sphere_neither_tunnels_nor_repeats() {
        let s2 = 16.0f64;
        let inside = s2 * (1.0 - 1e-15);
        let outside = s2 * (1.0 + 1e-15);
        // Approaching and slightly inside: collide now, do not tunnel.
        assert_eq!(time_to_approach(inside, -1.0, 1.0, s2), Some(0.0));
        // Just reflected (receding), whichever side rounding put it: no second collision.
        assert_eq!(time_to_approach(inside, 1e-3, 1.0, s2), None);
        assert_eq!(time_to_approach(outside, 1e-3, 1.0, s2), None);
        // Bonded and receding just outside the well: leave now.
        assert_eq!(time_to_exit(outside, 1.0, 1.0, s2), Some(0.0));
        // Reflected inwards just outside the well: the next exit is the far side, not now.
        let t = time_to_exit(outside, -4.0, 1.0, s2).unwrap();
        assert!((t - 8.0).abs() < 1e-12, "{t}");
    }
}

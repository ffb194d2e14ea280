//! NaN-aware maxima for test comparisons. `f64::max` and `fold(0.0, f64::max)` drop NaN, so an
//! observer returning NaN would pass every `worst < tol` check built on them; these return +∞
//! as soon as a NaN or an infinity appears, so such a check fails.
#![allow(dead_code)]

/// max(a, b), or +∞ if either is NaN or infinite.
pub fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_finite() && b.is_finite() {
        a.max(b)
    } else {
        f64::INFINITY
    }
}

/// max |x| over the values, or +∞ if one is NaN or infinite.
pub fn amax<'a>(xs: impl IntoIterator<Item = &'a f64>) -> f64 {
    let mut m = 0.0f64;
    for &x in xs {
        if !x.is_finite() {
            return f64::INFINITY;
        }
        m = m.max(x.abs());
    }
    m
}

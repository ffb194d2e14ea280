//! Helpers shared by the integration tests: fixture loading and tolerance checks.
#![allow(dead_code)]

use std::path::PathBuf;

pub mod arm;
pub mod cli;
pub mod finite;
pub mod free_motion;
pub mod mismatched;
pub mod scoring;
pub mod session_run;

/// Parses a JSON fixture from `tests/fixtures/`.
pub fn fixture(name: &str) -> serde_json::Value {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read fixture {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("bad JSON in {}: {e}", path.display()))
}

/// Parses a JSON file anywhere under the repository (a session's `session.json`).
pub fn fixture_at(path: &std::path::Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("bad JSON in {}: {e}", path.display()))
}

/// A JSON array of numbers.
pub fn vec_f64(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// A JSON list of rows.
pub fn mat_f64(v: &serde_json::Value) -> Vec<Vec<f64>> {
    v.as_array().expect("rows").iter().map(vec_f64).collect()
}

/// max |a − b| / max(|b|_∞, floor): a normwise relative error. Infinite when any value of
/// either side is NaN or infinite, so that every `rel_err(..) < tol` check fails on them
/// (`f64::max` folds drop NaN, which would let an all-NaN result pass).
pub fn rel_err(a: &[f64], b: &[f64], floor: f64) -> f64 {
    assert_eq!(a.len(), b.len(), "length mismatch");
    if !a.iter().chain(b).all(|v| v.is_finite()) {
        return f64::INFINITY;
    }
    let scale = b.iter().fold(floor, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

/// max |x| over `xs`, infinite as soon as one value is NaN or infinite (a NaN-blind
/// `fold(0.0, f64::max)` would report 0 for an all-NaN series).
pub fn max_abs_finite(xs: impl IntoIterator<Item = f64>) -> f64 {
    let mut m = 0.0f64;
    for x in xs {
        if !x.is_finite() {
            return f64::INFINITY;
        }
        m = m.max(x.abs());
    }
    m
}

//! numpy arrays in: `t` (n,) and `q`, `qd`, `tau` (n, 6), any dtype numpy can cast to float64,
//! copied into the library's samples while the GIL is held (so the replay after it can run
//! without it, and no other thread can change the data under it).

use numpy::{AllowTypeChange, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;
use tauwatch::log::Sample;
use tauwatch::prelude::SVector;

use crate::error::error;

/// The samples of one log's arrays; shapes are checked, values are the monitor's to judge
/// (a NaN is a reported, bridged fault, as in a file).
pub fn samples(
    t: PyArrayLike1<'_, f64, AllowTypeChange>,
    q: PyArrayLike2<'_, f64, AllowTypeChange>,
    qd: PyArrayLike2<'_, f64, AllowTypeChange>,
    tau: PyArrayLike2<'_, f64, AllowTypeChange>,
) -> PyResult<Vec<Sample<6>>> {
    let t = t.as_array();
    let n = t.len();
    let (q, qd, tau) = (q.as_array(), qd.as_array(), tau.as_array());
    for (name, a) in [("q", &q), ("qd", &qd), ("tau", &tau)] {
        if a.shape() != [n, 6] {
            return Err(error(format!(
                "{name}: expected shape ({n}, 6) (one row per time in t, one column per joint), got {:?}",
                a.shape()
            )));
        }
    }
    Ok((0..n)
        .map(|k| {
            let row = |a: &numpy::ndarray::ArrayView2<'_, f64>| {
                SVector::<f64, 6>::from_fn(|j, _| a[[k, j]])
            };
            Sample::new(t[k], row(&q), row(&qd), row(&tau))
        })
        .collect())
}

/// One sample's vector of 6 from a sequence or array.
pub fn vector(name: &str, v: PyArrayLike1<'_, f64, AllowTypeChange>) -> PyResult<SVector<f64, 6>> {
    let a = v.as_array();
    if a.len() != 6 {
        return Err(error(format!(
            "{name}: expected 6 values (one per joint), got {}",
            a.len()
        )));
    }
    Ok(SVector::from_fn(|j, _| a[j]))
}

//! How well the calibration logs cover the poses the arm may work at: the model's rest-torque
//! spread ([`robots::identify::gravity_spread`]) at the logs' own samples against its spread over poses
//! across every joint's turn. Where the second is many times the first, a test motion there
//! meets a model the logs never checked.

use observer_core::Calibration;
use robots::dynamics::rest_torque_spread::RestTorqueSpread;
use robots::identify::gravity_spread::spread_poses;
use robots::{ChainData, SerialChain};

use crate::log::Sample;

/// Every this many samples of a log is looked at: σ changes with the pose, which a 1 kHz log
/// barely moves in 10 samples.
const SAMPLE_STRIDE: usize = 10;

/// The share of the drawn poses below [`SpreadCoverage::elsewhere`].
pub const COVERAGE_QUANTILE: f64 = 0.9;

/// The rest torque's standard deviation σ per joint where the logs went and elsewhere, N·m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpreadCoverage<const N: usize> {
    /// The largest σ over the logs' samples.
    pub at_logs: [f64; N],
    /// The [`COVERAGE_QUANTILE`] quantile of σ over poses drawn across every joint's turn
    /// ([`spread_poses`]).
    pub elsewhere: [f64; N],
}

/// Per joint, whether `u` standard deviations of the spread away from the logs' poses exceed
/// the joint's smallest N1 of `calibration` (at rest or moving: the larger of the peak rule and
/// the envelope's constant): where the model's uncertainty alone could cross a threshold at a
/// pose the logs did not visit, and the spread matters.
pub fn spread_matters<const N: usize>(
    coverage: &SpreadCoverage<N>,
    calibration: &Calibration<f64, N>,
    u: f64,
) -> [bool; N] {
    core::array::from_fn(|i| u * coverage.elsewhere[i] > smallest_n1(calibration, i))
}

/// Joint i's smallest N1 of `calibration`, N·m: at rest or moving, the larger of the peak
/// rule and the envelope's constant.
pub fn smallest_n1<const N: usize>(calibration: &Calibration<f64, N>, i: usize) -> f64 {
    let (c, e) = (&calibration.lpob, &calibration.lpob_envelope);
    c.rest[i].max(e.rest[i]).min(c.moving[i].max(e.moving[i]))
}

/// [`SpreadCoverage`] of `spread` on `model` for these logs.
pub fn spread_coverage<const N: usize>(
    spread: &RestTorqueSpread<f64, N>,
    model: &SerialChain<f64, N>,
    logs: &[&[Sample<N>]],
) -> SpreadCoverage<N> {
    let mut data = ChainData::new();
    let mut at_logs = [0.0_f64; N];
    for log in logs {
        for s in log.iter().step_by(SAMPLE_STRIDE) {
            let sigma = spread.sigma(model, &mut data, &s.q);
            for (a, v) in at_logs.iter_mut().zip(sigma.iter()) {
                // A non-finite σ (a non-finite pose) is not a spread: it says nothing.
                if v.is_finite() {
                    *a = a.max(*v);
                }
            }
        }
    }
    let drawn: Vec<_> = spread_poses::<N>()
        .map(|q| spread.sigma(model, &mut data, &q))
        .collect();
    let elsewhere = core::array::from_fn(|i| {
        let mut v: Vec<f64> = drawn
            .iter()
            .map(|s| s[i])
            .filter(|x| x.is_finite())
            .collect();
        v.sort_by(f64::total_cmp);
        let k = ((v.len() as f64 * COVERAGE_QUANTILE).ceil() as usize).min(v.len());
        k.checked_sub(1).map_or(0.0, |k| v[k])
    });
    SpreadCoverage { at_logs, elsewhere }
}

//! What each labelled push shows in the residual. A label is the detector's example of a
//! force: one over a window where nothing pushed (a wrong time, a log paired with another's
//! labels) would be taken as a push the detector must see, and the samples it covers would be
//! lost to the noise peaks. So each label must rise above the collision-free noise by
//! [`PUSH_EVIDENCE`].

use observer_core::{Calibration, JointStateOptions, JointStates};

use super::{CalibrationSetup, WorkflowError};
use crate::log::{Label, Sample};

/// How far above the collision-free LPOB peak a labelled window must rise to show a push:
/// 1.5. A window of noise alone reaches about the peak (1.1 × it over one second of the
/// clean session's push log where nothing pushed); the weakest real push of the reallike
/// sessions, held partly by static friction at 100 Hz, reaches 2.0 ×.
pub const PUSH_EVIDENCE: f64 = 1.5;

/// How far one labelled push rose above the collision-free noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PushStrength {
    /// The largest |LPOB_i| inside the label ÷ joint i's collision-free LPOB peak in the same
    /// joint state (at rest or moving), over the joints and samples of the label; 0 when no
    /// valid sample fell inside it.
    pub ratio: f64,
    /// The joint i of that largest ratio, 1-based (0 when `ratio` is 0).
    pub joint: usize,
}

impl PushStrength {
    /// Whether the push rose above the collision-free noise (ratio > [`PUSH_EVIDENCE`]).
    pub fn seen(&self) -> bool {
        self.ratio > PUSH_EVIDENCE
    }
}

/// Per log and label, how far the push rose above the noise the calibration measured.
/// `setup` and `logs` must be those the thresholds were computed on (the corrected model, the
/// gain-corrected torques).
///
/// # Errors
/// [`WorkflowError::Observer`] for an invalid period.
pub fn push_strengths<const N: usize>(
    setup: &CalibrationSetup<N>,
    logs: &[(&[Sample<N>], &[Label])],
    calibration: &Calibration<f64, N>,
    states: JointStateOptions<f64>,
) -> Result<Vec<Vec<PushStrength>>, WorkflowError> {
    let noise = &calibration.free_lpob;
    let mut all = Vec::with_capacity(logs.len());
    for (log, labels) in logs {
        let mut strengths = vec![
            PushStrength {
                ratio: 0.0,
                joint: 0
            };
            labels.len()
        ];
        if labels.is_empty() {
            all.push(strengths);
            continue;
        }
        let mut m = setup.residuals()?;
        let mut js = JointStates::<f64, N>::new(states);
        m.step_block(log, |s, out| {
            js.step(s.t, &s.qd);
            if out.fault.is_some() {
                return;
            }
            for (l, strength) in labels.iter().zip(strengths.iter_mut()) {
                if s.t < l.t_start || s.t > l.t_end {
                    continue;
                }
                for i in 0..N {
                    let (own, other) = if js.settled_moving(i) {
                        (noise.moving[i], noise.rest[i])
                    } else {
                        (noise.rest[i], noise.moving[i])
                    };
                    // A state without collision-free data compares with the other state's.
                    let level = if own > 0.0 { own } else { other };
                    let r = out.lpob[i].abs() / level;
                    if level > 0.0 && r.is_finite() && r > strength.ratio {
                        *strength = PushStrength {
                            ratio: r,
                            joint: i + 1,
                        };
                    }
                }
            }
        });
        all.push(strengths);
    }
    Ok(all)
}

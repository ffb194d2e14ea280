//! A calibration sample's role from its log's labels: inside a labelled push, in the decay
//! after one, in an event the calibration found where none was labelled, or free motion.

use observer_core::SampleRole;

use crate::log::Label;

/// The kind of the label an event found here is excluded by (a label, so that every fit and
/// threshold skips it as it skips a push, with the same decay).
pub const EXCLUDED: &str = "excluded";

/// How long after a labelled push its samples are ignored by calibration, s: the LPOB decays in
/// 8 ms and the BPOB in 35 ms, so 0.3 s leaves nothing of the push.
pub const PUSH_GUARD_S: f64 = 0.3;

/// The role of the sample at `t` in a calibration log with these labels: inside a push, the
/// decay after one (`guard` s), or collision-free.
pub fn role_at(t: f64, labels: &[Label], guard: f64) -> SampleRole {
    // A label's ends are included whatever the rounding of the log's time stamps.
    let slack = observer_core::elapsed::SLACK;
    for l in labels {
        if l.kind == EXCLUDED {
            // An event the calibration found where no push was labelled: neither free motion
            // nor an example of a push.
            if t >= l.t_start - slack && t <= l.t_end + guard + slack {
                return SampleRole::Ignore;
            }
            continue;
        }
        if t >= l.t_start - slack && t <= l.t_end + slack {
            return SampleRole::Push;
        }
        if t > l.t_end && t <= l.t_end + guard + slack {
            return SampleRole::Ignore;
        }
    }
    SampleRole::CollisionFree
}

//! What a replay's rejected samples say of the run as a whole: limits below what the arm
//! reaches (an error: the replay watched a log its settings do not fit), or a log watched for
//! less than half its samples (a result that says little). Every front end (the CLI's
//! `observe`, the Python package) applies the same verdict.

use super::{DetectorError, LogReplay};
use observer_core::FaultReason;

/// More than this fraction of a log's samples beyond the joint limits is an error …
pub const MAX_BEYOND_LIMITS: f64 = 0.01;

/// … and more than this many: a collision that drives a channel past its limit, or a few
/// bus errors, give tens of such samples in a short log, limits below the arm's own range
/// give most of its samples.
pub const MIN_BEYOND_LIMITS: usize = 50;

/// How much of a log a replay watched.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Watched {
    /// At least half its samples.
    Mostly,
    /// Less than half: the rest was rejected (the summary says why).
    LessThanHalf {
        /// Samples watched.
        watched: usize,
        /// Samples replayed.
        samples: usize,
    },
}

impl LogReplay {
    /// The verdict on this replay of the log `name`.
    ///
    /// # Errors
    /// [`DetectorError::BeyondLimits`] when more than [`MAX_BEYOND_LIMITS`] of its samples,
    /// and more than [`MIN_BEYOND_LIMITS`], were beyond the joint limits.
    pub fn verdict(&self, name: &str) -> Result<Watched, DetectorError> {
        let r = &self.rejected;
        let allowed = (MAX_BEYOND_LIMITS * self.samples as f64).max(MIN_BEYOND_LIMITS as f64);
        if r.beyond_limits as f64 > allowed {
            let first = r
                .first
                .iter()
                .find(|f| f.fault.reason == FaultReason::Limit && f.fault.value.is_finite())
                .map_or(String::new(), |f| {
                    format!(
                        " (the first: joint {}'s {:?} {:.6} at {:.3} s)",
                        f.fault.joint, f.fault.signal, f.fault.value, f.t
                    )
                    .to_lowercase()
                });
            return Err(DetectorError::BeyondLimits {
                log: name.to_string(),
                beyond: r.beyond_limits,
                samples: self.samples,
                first,
            });
        }
        Ok(if 2 * r.count > self.samples {
            Watched::LessThanHalf {
                watched: self.samples - r.count,
                samples: self.samples,
            }
        } else {
            Watched::Mostly
        })
    }
}

//! Events in logs said to be free of them (issue 37, finding 4): a push nobody labelled, or a
//! collision in a "collision-free" log, taken as free motion, raises N1 by its own size (one
//! unlabelled push of three raised joint 2's moving N1 34×) and biases the model's fit.
//!
//! After a first fit, each log is replayed through the corrected model's observers. Outside
//! its labelled pushes (and their decay), a joint's LPOB has a robust spread σ_j: 1.4826 × its
//! median absolute deviation from the median over the log's samples. A run of samples where
//! some joint's |LPOB − median| exceeds [`EVENT_SIGMAS`] × σ_j and [`EVENT_FLOOR`] N·m, lasting
//! at least [`EVENT_MIN_S`] and reaching [`EVENT_EVIDENCE`] × the level on some joint, is an
//! event: the free motion's own residual (model error, friction at a reversal, noise) has no
//! run that far out, and a force of a few N·m has. Each
//! event is named with its time and size, and excluded from the fits and the thresholds (the
//! calibration runs again without it) as a push's samples are, with the same decay after it.

use nalgebra::SVector;

use super::calibration::{role_at, PUSH_GUARD_S};
use super::{CalibrationSetup, WorkflowError};
use crate::log::{Label, Sample};
use observer_core::SampleRole;

/// How many robust standard deviations of a log's free LPOB an event's residual exceeds.
pub const EVENT_SIGMAS: f64 = 12.0;

/// The least residual an event has, N·m: below it a run is the log's own noise however
/// quiet the rest of the log is.
pub const EVENT_FLOOR: f64 = 1.0;

/// How far beyond the level an event's peak must reach on some joint: the free motion's own
/// residual has tails (friction at a reversal, a slow crawl) that cross the level for tens of
/// ms, up to 1.5 × it on the vendored friction session's free log; a push of a few N·m, or an
/// impact, reaches far beyond.
pub const EVENT_EVIDENCE: f64 = 2.0;

/// The least duration of an event, s: an impact's LPOB stays above half its peak for about
/// 10 ms (the LPOB's 8 ms time constant over a 10–25 ms impact).
pub const EVENT_MIN_S: f64 = 0.01;

/// Runs closer than this merge into one event, s (a push's residual wiggles about the level).
pub const EVENT_MERGE_S: f64 = 0.1;

/// The kind of the label an event found here is excluded by (a label, so that every fit and
/// threshold skips it as it skips a push, with the same decay).
pub const EXCLUDED: &str = "excluded";

/// An event found in a log given as free of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FoundEvent<const N: usize> {
    /// The log's index in the calibration's list.
    pub log: usize,
    /// Its first sample beyond the level, s.
    pub t_start: f64,
    /// Its last, s.
    pub t_end: f64,
    /// The largest |LPOB| per joint over it, signed, N·m.
    pub peak: SVector<f64, N>,
    /// Per joint, the level it was found against ([`EVENT_SIGMAS`] × σ, at least
    /// [`EVENT_FLOOR`]), N·m.
    pub level: SVector<f64, N>,
}

impl<const N: usize> FoundEvent<N> {
    /// The label that excludes it.
    pub fn label(&self) -> Label {
        Label {
            kind: EXCLUDED.into(),
            link: 1,
            t_start: self.t_start,
            t_end: self.t_end,
        }
    }

    /// The joint with the largest peak over its level, 1-based, and that peak.
    pub fn strongest(&self) -> (usize, f64) {
        let (j, _) = (0..N)
            .map(|j| (j, self.peak[j].abs() / self.level[j]))
            .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
        (j + 1, self.peak[j])
    }
}

/// The median of `v` (sorted in place); NaN for none.
fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_unstable_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The events of every log outside its labels, on `setup`'s observers (the corrected model).
///
/// # Errors
/// [`WorkflowError::Observer`] for an invalid period.
pub fn find_events<const N: usize>(
    setup: &CalibrationSetup<N>,
    logs: &[(&[Sample<N>], &[Label])],
) -> Result<Vec<FoundEvent<N>>, WorkflowError> {
    let mut found = Vec::new();
    for (index, (log, labels)) in logs.iter().enumerate() {
        let mut m = setup.residuals()?;
        if let Some(first) = log.first() {
            m.set_start_time(first.t)
                .map_err(filters::paper::ObserverError::from)?;
        }
        // The free samples' LPOB, joint by joint (the first 0.1 s left to the start).
        let t0 = log.first().map_or(0.0, |s| s.t);
        let mut free: Vec<(f64, SVector<f64, N>)> = Vec::with_capacity(log.len());
        m.step_block(log, |s, out| {
            if out.fault.is_none()
                && s.t - t0 >= 0.1
                && role_at(s.t, labels, PUSH_GUARD_S) == SampleRole::CollisionFree
            {
                free.push((s.t, out.lpob));
            }
        });
        if free.is_empty() {
            continue;
        }
        let mut centre = SVector::<f64, N>::zeros();
        let mut level = SVector::<f64, N>::zeros();
        let mut column: Vec<f64> = Vec::with_capacity(free.len());
        for j in 0..N {
            column.clear();
            column.extend(free.iter().map(|(_, r)| r[j]));
            centre[j] = median(&mut column);
            for x in column.iter_mut() {
                *x = (*x - centre[j]).abs();
            }
            let sigma = 1.4826 * median(&mut column);
            level[j] = (EVENT_SIGMAS * sigma).max(EVENT_FLOOR);
        }
        // Runs beyond the level, merged across short dips.
        let mut run: Option<FoundEvent<N>> = None;
        let close = |e: FoundEvent<N>, found: &mut Vec<FoundEvent<N>>| {
            let strong = (0..N).any(|j| e.peak[j].abs() >= EVENT_EVIDENCE * e.level[j]);
            if e.t_end - e.t_start >= EVENT_MIN_S && strong {
                found.push(e);
            }
        };
        for (t, r) in &free {
            let over = (0..N).any(|j| (r[j] - centre[j]).abs() > level[j]);
            if !over {
                continue;
            }
            match run.as_mut() {
                Some(e) if *t - e.t_end <= EVENT_MERGE_S => {
                    e.t_end = *t;
                    for j in 0..N {
                        if r[j].abs() > e.peak[j].abs() {
                            e.peak[j] = r[j];
                        }
                    }
                }
                _ => {
                    if let Some(e) = run.take() {
                        close(e, &mut found);
                    }
                    run = Some(FoundEvent {
                        log: index,
                        t_start: *t,
                        t_end: *t,
                        peak: *r,
                        level,
                    });
                }
            }
        }
        if let Some(e) = run.take() {
            close(e, &mut found);
        }
    }
    Ok(found)
}

//! The whole calibration, robust to forces nobody labelled (issue 37, finding 4).
//!
//! A push taken as free motion is fitted as model: the identification bends the model towards
//! it, and the corrected model's residual then shows the push smaller and everything else
//! larger, so that the push no longer stands out of the spread it is found against (one
//! unlabelled push of three on the vendored friction session: the model's residual RMS 0.05 →
//! 0.72 N·m, joint 2's robust spread 20×, its moving N1 34×). A trimmed least squares undoes
//! it: the identification is repeated without every run of the corrected model's LPOB beyond
//! [`SUSPECT_SIGMAS`] (a robust σ of the log's free samples), each round on the model the last
//! round fitted, until the runs trimmed stay the same ([`MAX_TRIM_ROUNDS`] at most). On that
//! model the events are those beyond [`Bar::EVENT`]: named, and excluded from the thresholds as
//! from the fits. A run trimmed but no event (a tail of the free motion's own residual, at a
//! reversal) stays in the thresholds: N1 covers the free motion as it is.
//!
//! [`SUSPECT_SIGMAS`]: super::contamination::SUSPECT_SIGMAS

use super::calibration::{calibrate_with, identify, Calibrated, Identified};
use super::contamination::{find_events, Bar, FoundEvent};
use super::{CalibrationSetup, WorkflowError};
use crate::log::{Label, Sample};
use observer_core::CalibrationOptions;

/// The most identifications a calibration runs: the first, and the trimmed ones after it. On
/// the vendored friction session with two pushes of three unlabelled, the runs settled after
/// the second.
pub const MAX_TRIM_ROUNDS: usize = 4;

/// A log whose events cover more than this fraction of it is refused rather than calibrated
/// on: it is no log of free motion.
pub const MAX_EXCLUDED_FRACTION: f64 = 0.25;

/// Two runs are the same where their ends are this close, s.
const SAME_RUN_S: f64 = 0.02;

/// The whole calibration: the inertial correction from the collision-free samples (trimmed of
/// the runs that stand out of them), then the thresholds from every log replayed with the
/// corrected model, without the events found.
///
/// # Errors
/// [`WorkflowError`]: invalid options (named), an invalid period, no collision-free samples, a
/// non-finite residual, a log said to be free whose events cover more than
/// [`MAX_EXCLUDED_FRACTION`] of it.
pub fn fit_detector<const N: usize>(
    setup: &CalibrationSetup<N>,
    logs: &[(&[Sample<N>], &[Label])],
    options: CalibrationOptions<f64>,
) -> Result<Calibrated<N>, WorkflowError> {
    let mut inertial = identify(setup, logs, options)?;
    let mut trimmed: Vec<FoundEvent<N>> = Vec::new();
    for _ in 1..MAX_TRIM_ROUNDS {
        let suspects = runs_beyond(
            setup,
            inertial.as_ref(),
            logs,
            options,
            Bar::SUSPECT,
            &trimmed,
        )?;
        if same_runs(&suspects, &trimmed) {
            break;
        }
        trimmed = suspects;
        let labelled = with_found_events(logs, &trimmed);
        inertial = identify(setup, &relabelled(logs, &labelled), options)?;
    }
    // Every event is beyond the trimming bar too: no run trimmed, no event.
    let events = if trimmed.is_empty() {
        Vec::new()
    } else {
        runs_beyond(
            setup,
            inertial.as_ref(),
            logs,
            options,
            Bar::EVENT,
            &trimmed,
        )?
    };
    refuse_contaminated(logs, &events)?;
    let labelled = with_found_events(logs, &events);
    let mut calibrated = calibrate_with(setup, inertial, &relabelled(logs, &labelled), options)?;
    calibrated.excluded = events;
    Ok(calibrated)
}

/// The runs beyond `bar` on the model `inertial` corrects, its torque gain applied, against
/// the spread of the free samples outside the runs `trimmed`.
fn runs_beyond<const N: usize>(
    setup: &CalibrationSetup<N>,
    inertial: Option<&robots::identify::inertial::InertialCorrection<N>>,
    logs: &[(&[Sample<N>], &[Label])],
    options: CalibrationOptions<f64>,
    bar: Bar,
    trimmed: &[FoundEvent<N>],
) -> Result<Vec<FoundEvent<N>>, WorkflowError> {
    let id = Identified::new(setup, inertial);
    let views = id.logs(logs);
    let refs: Vec<(&[Sample<N>], &[Label])> = views.iter().map(|(l, b)| (&**l, *b)).collect();
    find_events(&id.setup, &refs, options.joint_states, bar, trimmed)
}

/// Whether two lists of runs are the same, end for end.
fn same_runs<const N: usize>(a: &[FoundEvent<N>], b: &[FoundEvent<N>]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| {
            x.log == y.log
                && (x.t_start - y.t_start).abs() <= SAME_RUN_S
                && (x.t_end - y.t_end).abs() <= SAME_RUN_S
        })
}

/// Each log's labels, with the events found in it as labels that exclude them (every fit,
/// threshold and check then skips them, and the decay after them, as it skips a push).
pub fn with_found_events<const N: usize>(
    logs: &[(&[Sample<N>], &[Label])],
    events: &[FoundEvent<N>],
) -> Vec<Vec<Label>> {
    logs.iter()
        .enumerate()
        .map(|(k, (_, labels))| {
            labels
                .iter()
                .cloned()
                .chain(events.iter().filter(|e| e.log == k).map(FoundEvent::label))
                .collect()
        })
        .collect()
}

/// The logs of `logs` with the labels `labels` (one list per log, as
/// [`with_found_events`] gives them).
pub fn relabelled<'a, const N: usize>(
    logs: &[(&'a [Sample<N>], &[Label])],
    labels: &'a [Vec<Label>],
) -> Vec<(&'a [Sample<N>], &'a [Label])> {
    logs.iter()
        .zip(labels)
        .map(|((l, _), b)| (*l, b.as_slice()))
        .collect()
}

/// [`WorkflowError::Contaminated`] for the first log whose events are beyond their level for
/// more than [`MAX_EXCLUDED_FRACTION`] of it.
fn refuse_contaminated<const N: usize>(
    logs: &[(&[Sample<N>], &[Label])],
    events: &[FoundEvent<N>],
) -> Result<(), WorkflowError> {
    for (k, (log, _)) in logs.iter().enumerate() {
        let span = match (log.first(), log.last()) {
            (Some(a), Some(b)) => b.t - a.t,
            _ => 0.0,
        };
        let mine: Vec<&FoundEvent<N>> = events.iter().filter(|e| e.log == k).collect();
        let covered: f64 = mine.iter().map(|e| e.beyond_s).sum();
        if covered > MAX_EXCLUDED_FRACTION * span {
            return Err(WorkflowError::Contaminated {
                log: k,
                covered,
                span,
                events: mine.len(),
            });
        }
    }
    Ok(())
}

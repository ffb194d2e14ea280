//! Events in logs said to be free of them (issue 37, finding 4): a push nobody labelled, or a
//! collision in a "collision-free" log, taken as free motion, raises N1 by its own size (one
//! unlabelled push of three raised joint 2's moving N1 34×) and biases the model's fit.
//!
//! After a fit, each log is replayed through the corrected model's observers. Outside its
//! labelled pushes (and their decay), a joint's LPOB has a robust spread σ in each joint state
//! (settled moving, or not): 1.4826 × its median absolute deviation from the median over the
//! log's free samples, without the runs an earlier round trimmed ([`super::trimmed_fit`]). A
//! run of samples where some joint's |LPOB − median| exceeds the [`Bar`]'s multiple of σ (12
//! moving, [`EVENT_SIGMAS_AT_REST`] at rest) and [`EVENT_FLOOR`] N·m, lasting at least
//! [`EVENT_MIN_S`] and reaching [`EVENT_EVIDENCE`] × the level on some joint, is an event: the
//! free motion's own residual (model error, friction at a reversal, noise) has no run that far
//! out, and a force of a few N·m has. Each event, widened to the whole force, is named with
//! its time and size, and excluded from the fits and the thresholds as a push's samples are,
//! with the same decay after it.

use nalgebra::SVector;

use super::roles::{role_at, EXCLUDED, PUSH_GUARD_S};
use super::{CalibrationSetup, WorkflowError};
use crate::log::{Label, Sample};
use observer_core::{JointStateOptions, JointStates, SampleRole};

/// How many robust standard deviations of a log's free LPOB an event's residual exceeds on a
/// moving joint: the free motion's own residual there has tails (friction at a reversal, a
/// slow crawl) of up to 21 σ on the vendored friction session.
pub const EVENT_SIGMAS: f64 = 12.0;

/// … and on a joint at rest. A joint at rest holds any torque up to its breakaway, and the
/// friction compensation's error there is a bounded offset, not a tailed noise: the free
/// residual at rest stayed within 3.3 σ of its median on the vendored friction session's
/// logs, while an unlabelled push on a generated draw's (seed 1000) resting joints reached
/// 9 σ, under the moving bar's 24.
pub const EVENT_SIGMAS_AT_REST: f64 = 4.0;

/// How many robust standard deviations of a log's free LPOB a run beyond which is trimmed
/// from the next identification ([`super::trimmed_fit`]), on a moving joint: a force nobody
/// labelled, fitted as free motion, bends the model towards itself and widens the spread it
/// would be found against (one unlabelled push of three raised joint 2's spread 20× on the
/// vendored friction session), so the fit is repeated without every run this far out until
/// the runs stay the same; the events are then found on that model at [`Bar::EVENT`]. At rest
/// the trimming bar is [`EVENT_SIGMAS_AT_REST`].
pub const SUSPECT_SIGMAS: f64 = 5.0;

/// How far out a run must be to count, and how far beyond that its peak must reach.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bar {
    /// The level on a moving joint, in robust standard deviations of the log's free LPOB
    /// there (at least [`EVENT_FLOOR`]).
    pub sigmas: f64,
    /// The level on a joint at rest, alike.
    pub sigmas_at_rest: f64,
    /// The least peak, in levels, on some joint.
    pub evidence: f64,
}

impl Bar {
    /// An event: named, and excluded from the fits and the thresholds.
    pub const EVENT: Self = Self {
        sigmas: EVENT_SIGMAS,
        sigmas_at_rest: EVENT_SIGMAS_AT_REST,
        evidence: EVENT_EVIDENCE,
    };
    /// A run trimmed from the next identification only.
    pub const SUSPECT: Self = Self {
        sigmas: SUSPECT_SIGMAS,
        sigmas_at_rest: EVENT_SIGMAS_AT_REST,
        evidence: 1.0,
    };
}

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

/// An event found in a log given as free of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FoundEvent<const N: usize> {
    /// The log's index in the calibration's list.
    pub log: usize,
    /// Its first sample, s: where the force began, the first sample of the run beyond the
    /// level widened to the whole force (the samples before it that stay beyond one σ on the
    /// same side).
    pub t_start: f64,
    /// Its last, s, alike.
    pub t_end: f64,
    /// The seconds from its first to its last sample beyond the level (the run before it was
    /// widened): what a log's refusal counts, since a model's own error, widened, can span
    /// much of a log that holds no force.
    pub beyond_s: f64,
    /// Per joint, the LPOB that stood out most over its level, signed, N·m.
    pub peak: SVector<f64, N>,
    /// Per joint, the level at that sample (the bar's σ multiple of the joint's spread in its
    /// state there, at least [`EVENT_FLOOR`]), N·m.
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

    /// `other`, an event of the same log that overlaps this one, merged into it.
    fn merge(&mut self, other: &Self) {
        self.t_start = self.t_start.min(other.t_start);
        self.t_end = self.t_end.max(other.t_end);
        self.beyond_s += other.beyond_s;
        for j in 0..N {
            if (other.peak[j] / other.level[j]).abs() > (self.peak[j] / self.level[j]).abs() {
                self.peak[j] = other.peak[j];
                self.level[j] = other.level[j];
            }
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

/// The median of `v` (reordered in place, in linear time); NaN for none.
fn median(v: &mut [f64]) -> f64 {
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    let (below, upper, _) = v.select_nth_unstable_by(n / 2, f64::total_cmp);
    let upper = *upper;
    if n % 2 == 1 {
        upper
    } else {
        // The largest of the lower half is the other middle value.
        let lower = below.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (lower + upper)
    }
}

/// A joint's spread of the free LPOB in one state, rest or moving: its median, robust σ and
/// level.
#[derive(Clone, Copy, Debug)]
struct Spread {
    centre: f64,
    sigma: f64,
    level: f64,
}

/// Fewer free samples in a state than this, and its joint's spread there is the spread over
/// both states: too few to take a median absolute deviation of.
const MIN_STATE_SAMPLES: usize = 200;

impl Spread {
    /// The median and `sigmas` × the robust σ (1.4826 × the median absolute deviation), at
    /// least [`EVENT_FLOOR`], of `v` (reordered); `None` for fewer than
    /// [`MIN_STATE_SAMPLES`].
    fn of(v: &mut [f64], sigmas: f64) -> Option<Self> {
        if v.len() < MIN_STATE_SAMPLES {
            return None;
        }
        let centre = median(v);
        for x in v.iter_mut() {
            *x = (*x - centre).abs();
        }
        let sigma = 1.4826 * median(v);
        Some(Self {
            centre,
            sigma,
            level: (sigmas * sigma).max(EVENT_FLOOR),
        })
    }
}

/// One free sample: its time, LPOB and which joints were settled moving.
type FreeSample<const N: usize> = (f64, SVector<f64, N>, [bool; N]);

/// Per joint, its spread at rest and moving (`[rest, moving]`), on the free samples `kept`
/// marks (one flag per sample of `free`).
fn spreads<const N: usize>(free: &[FreeSample<N>], bar: Bar, kept: &[bool]) -> [[Spread; 2]; N] {
    let mut column: Vec<f64> = Vec::with_capacity(free.len());
    let kept_samples = || free.iter().zip(kept).filter(|(_, k)| **k).map(|(s, _)| s);
    core::array::from_fn(|j| {
        column.clear();
        column.extend(kept_samples().map(|(_, r, _)| r[j]));
        let both = Spread::of(&mut column, bar.sigmas).unwrap_or(Spread {
            centre: 0.0,
            sigma: 0.0,
            level: EVENT_FLOOR,
        });
        core::array::from_fn(|state| {
            column.clear();
            column.extend(
                kept_samples()
                    .filter(|(_, _, moving)| usize::from(moving[j]) == state)
                    .map(|(_, r, _)| r[j]),
            );
            let sigmas = if state == 1 {
                bar.sigmas
            } else {
                bar.sigmas_at_rest
            };
            Spread::of(&mut column, sigmas).unwrap_or(both)
        })
    })
}

/// The runs beyond `bar` of every log outside its labels, on `setup`'s observers (the
/// corrected model). A joint's residual is held against its spread in its state (settled
/// moving, or not, as `states` tells them): at rest a joint holds any torque up to its
/// breakaway, a spread twenty times its moving one on the vendored friction session.
///
/// # Errors
/// [`WorkflowError::Observer`] for an invalid period.
pub fn find_events<const N: usize>(
    setup: &CalibrationSetup<N>,
    logs: &[(&[Sample<N>], &[Label])],
    states: JointStateOptions<f64>,
    bar: Bar,
    trimmed: &[FoundEvent<N>],
) -> Result<Vec<FoundEvent<N>>, WorkflowError> {
    let mut found: Vec<FoundEvent<N>> = Vec::new();
    for (index, (log, labels)) in logs.iter().enumerate() {
        let mut m = setup.residuals()?;
        if let Some(first) = log.first() {
            m.set_start_time(first.t)
                .map_err(filters::paper::ObserverError::from)?;
        }
        // The free samples' LPOB, joint by joint (the first 0.1 s left to the start).
        let t0 = log.first().map_or(0.0, |s| s.t);
        let mut js = JointStates::<f64, N>::new(states);
        let mut free: Vec<FreeSample<N>> = Vec::with_capacity(log.len());
        m.step_block(log, |s, out| {
            if out.gap.is_some() {
                js.reset();
            }
            js.step(s.t, &s.qd);
            if out.fault.is_none()
                && s.t - t0 >= 0.1
                && role_at(s.t, labels, PUSH_GUARD_S) == SampleRole::CollisionFree
            {
                free.push((s.t, out.lpob, js.settled()));
            }
        });
        if free.is_empty() {
            continue;
        }
        // The spread without the runs an earlier round trimmed (a trimmed scale): pushes
        // nobody labelled, at rest, are a third of a push log's resting samples on a
        // generated draw (seed 1000), and widened its spread there 1.65× over the free log's.
        let mine: Vec<&FoundEvent<N>> = trimmed.iter().filter(|e| e.log == index).collect();
        let kept: Vec<bool> = free
            .iter()
            .map(|(t, _, _)| {
                !mine
                    .iter()
                    .any(|e| *t >= e.t_start && *t <= e.t_end + PUSH_GUARD_S)
            })
            .collect();
        let spread = spreads(&free, bar, &kept);
        // Runs beyond the level, merged across short dips, as index ranges of `free`.
        let mut runs: Vec<(usize, usize)> = Vec::new();
        for (k, (t, r, moving)) in free.iter().enumerate() {
            let over = (0..N).any(|j| {
                let at = spread[j][usize::from(moving[j])];
                (r[j] - at.centre).abs() > at.level
            });
            if !over {
                continue;
            }
            match runs.last_mut() {
                Some((_, last)) if *t - free[*last].0 <= EVENT_MERGE_S => *last = k,
                _ => runs.push((k, k)),
            }
        }
        for (first, last) in runs {
            let e = event_on(&free[first..=last], &spread, index);
            let strong = (0..N).any(|j| e.peak[j].abs() >= bar.evidence * e.level[j]);
            if e.t_end - e.t_start >= EVENT_MIN_S && strong {
                let (first, last) = widened(&free, &spread, &e, first, last);
                let e = FoundEvent {
                    t_start: free[first].0,
                    t_end: free[last].0,
                    beyond_s: e.t_end - e.t_start,
                    ..e
                };
                // Two runs of one force widen to overlapping spans: one event.
                match found.last_mut() {
                    Some(p) if p.log == index && p.t_end >= e.t_start => p.merge(&e),
                    _ => found.push(e),
                }
            }
        }
    }
    Ok(found)
}

/// The event of log `log` over these free samples: its ends, and per joint the sample that
/// stood out most over its state's level.
fn event_on<const N: usize>(
    run: &[FreeSample<N>],
    spread: &[[Spread; 2]; N],
    log: usize,
) -> FoundEvent<N> {
    let mut peak = SVector::<f64, N>::zeros();
    let mut level = SVector::<f64, N>::from_element(f64::INFINITY);
    for (_, r, moving) in run {
        for j in 0..N {
            let at = spread[j][usize::from(moving[j])];
            if (r[j] - at.centre).abs() / at.level > (peak[j] - at.centre).abs() / level[j] {
                peak[j] = r[j];
                level[j] = at.level;
            }
        }
    }
    FoundEvent {
        log,
        t_start: run.first().map_or(0.0, |s| s.0),
        t_end: run.last().map_or(0.0, |s| s.0),
        beyond_s: run.last().map_or(0.0, |s| s.0) - run.first().map_or(0.0, |s| s.0),
        peak,
        level,
    }
}

/// The run `first..=last` widened to the whole force: a push rises and falls through the
/// level, so on either side the run goes on while a joint beyond its level in the event
/// stays beyond one robust σ of its state on the same side (and no gap in the free samples
/// longer than [`EVENT_MERGE_S`] intervenes). Only then is its ramp kept out of the
/// thresholds: on the vendored friction session an unlabelled push's ramp below the level
/// raised joint 2's N1 at rest 5×.
fn widened<const N: usize>(
    free: &[FreeSample<N>],
    spread: &[[Spread; 2]; N],
    e: &FoundEvent<N>,
    first: usize,
    last: usize,
) -> (usize, usize) {
    let beyond = |k: usize| {
        let (_, r, moving) = &free[k];
        (0..N).any(|j| {
            let at = spread[j][usize::from(moving[j])];
            let side = (e.peak[j] - at.centre).signum();
            (e.peak[j] - at.centre).abs() > e.level[j] && (r[j] - at.centre) * side > at.sigma
        })
    };
    let (mut a, mut b) = (first, last);
    while a > 0 && free[a].0 - free[a - 1].0 <= EVENT_MERGE_S && beyond(a - 1) {
        a -= 1;
    }
    while b + 1 < free.len() && free[b + 1].0 - free[b].0 <= EVENT_MERGE_S && beyond(b + 1) {
        b += 1;
    }
    (a, b)
}

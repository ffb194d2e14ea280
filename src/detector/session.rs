//! One detector running on one stream of samples: the one runtime every front end steps.
//!
//! A [`Session`] owns what a run changes — the monitor (observers, thresholds, supervisor),
//! the arm's channel correction and torque delay, and the admission of the samples' times —
//! while its [`Detector`](super::Detector) stays immutable. It steps time-first samples, so a
//! live stream is held to what a log reader holds a file to:
//! - a sample at the time of the last one (a repeat) is dropped and counted as a duplicate,
//!   and one before it or off the sample grid (a step that is not a whole number of periods
//!   within `[input] dt_tolerance`) is dropped and counted as off the grid;
//! - a gap of at most [`MAX_GAP_PERIODS`] periods is filled by linear interpolation, as the
//!   reader fills a file's, and a longer one ends a segment, after which the observers
//!   restart ([`MonitorOutput::gap`]);
//! - each repair is counted in [`Session::repairs`].
//!
//! `tauwatch observe`, Python's `observe`, `observe_file` and `step` all run it, so a log
//! gives the same events through each; [`Session::step`] and [`Session::step_block`] give
//! the same outputs bit for bit.

use nalgebra::SVector;
use observer_core::Episode;

use super::DetectorError;
use super::STEP_BLOCK;
use crate::log::{ChannelCorrection, Gap, Repairs, Sample, TorqueDelay, MAX_GAP_PERIODS};
use crate::report::{ReportError, Sink};
use crate::workflow::Monitor;

/// The running state of one detector on one stream.
#[derive(Clone, Debug)]
pub struct Session<const N: usize> {
    monitor: Monitor<N>,
    /// Whether the monitor's clock has been set (at the first state it steps).
    started: bool,
    admission: Admission<N>,
    /// The samples of a block waiting for the monitor (allocated once).
    block: Vec<Sample<N>>,
}

/// What a sample goes through before the monitor.
#[derive(Clone, Debug)]
struct Admission<const N: usize> {
    correction: ChannelCorrection<N>,
    /// The correction changes nothing (most arms): the values pass as they are.
    identity: bool,
    delay: TorqueDelay<N>,
    /// The delay moves the torque (at least half a period): states wait for it.
    delayed: bool,
    /// The sample period, s.
    dt: f64,
    /// How far off the grid a time may be, relative to `dt`.
    tolerance: f64,
    /// The last sample admitted, corrected (what a gap is filled from).
    last: Option<Sample<N>>,
    repairs: Repairs,
}

impl<const N: usize> Session<N> {
    /// A session of `monitor` at period `dt` s, correcting samples by `correction` and
    /// taking a time off the grid by up to `tolerance`·`dt`.
    pub(super) fn new(
        monitor: Monitor<N>,
        correction: ChannelCorrection<N>,
        dt: f64,
        tolerance: f64,
    ) -> Self {
        Self {
            monitor,
            started: false,
            admission: Admission {
                delay: TorqueDelay::new(correction.delay(), Some(dt)),
                identity: correction.is_identity(),
                delayed: correction.delay_periods(dt) > 0,
                correction,
                dt,
                tolerance,
                last: None,
                repairs: Repairs::default(),
            },
            block: Vec::with_capacity(STEP_BLOCK),
        }
    }

    /// The sample period, s.
    pub fn dt(&self) -> f64 {
        self.admission.dt
    }

    /// What the session repaired in its input so far: duplicates, samples off the grid, gaps
    /// and the samples filled in.
    pub fn repairs(&self) -> &Repairs {
        &self.admission.repairs
    }

    /// The monitor, for what it reports between samples (the open episode, its time).
    pub fn monitor(&self) -> &Monitor<N> {
        &self.monitor
    }

    /// One sample as it comes (in SI units, not yet corrected), stepped at once. `sink` gets
    /// each state the monitor stepped with its output ([`Sink::output`]): none while the
    /// torque delay holds the state or when the sample is dropped, one in the common case,
    /// and the filled samples first after a short gap. Returns how many were stepped. The
    /// session allocates nothing. After a sink's error the monitor still steps every state
    /// (its state stays that of the stream), and the error is returned.
    ///
    /// # Errors
    /// [`DetectorError::SampleTime`] for a time that is not finite (the sample is dropped
    /// and the session goes on); [`DetectorError::Report`] for the sink's first error.
    pub fn step(&mut self, s: &Sample<N>, sink: &mut impl Sink<N>) -> Result<usize, DetectorError> {
        let mut n = 0;
        let mut failed = Ok(());
        let Self {
            monitor,
            started,
            admission,
            ..
        } = self;
        admission.admit(s, &mut |x| {
            start(monitor, started, x.t);
            monitor.step_block(core::slice::from_ref(x), |x, o| {
                feed(sink, &mut failed, x, o)
            });
            n += 1;
        })?;
        failed?;
        Ok(n)
    }

    /// Samples as they come, stepped in blocks ([`STEP_BLOCK`]: the dynamics of several
    /// samples at once in SIMD lanes): the outputs of [`Session::step`] on each in turn, bit
    /// for bit.
    ///
    /// # Errors
    /// As [`Session::step`], at the first bad time (the samples before it are stepped).
    pub fn step_block(
        &mut self,
        samples: &[Sample<N>],
        sink: &mut impl Sink<N>,
    ) -> Result<(), DetectorError> {
        let mut block = core::mem::take(&mut self.block);
        let mut result = Ok(());
        let mut failed = Ok(());
        let Self {
            monitor,
            started,
            admission,
            ..
        } = self;
        let mut flush = |monitor: &mut Monitor<N>, block: &mut Vec<Sample<N>>| {
            monitor.step_block(block, |x, o| feed(sink, &mut failed, x, o));
            block.clear();
        };
        for s in samples {
            let queued = admission.admit(s, &mut |x| {
                if block.len() == STEP_BLOCK {
                    flush(monitor, &mut block);
                }
                start(monitor, started, x.t);
                block.push(*x);
            });
            if let Err(e) = queued {
                result = Err(e);
                break;
            }
        }
        flush(monitor, &mut block);
        self.block = block;
        failed?;
        result
    }

    /// Samples a log reader already corrected and put on the grid, stepped as they are (the
    /// reader counted its repairs).
    pub(super) fn step_read(
        &mut self,
        samples: &[Sample<N>],
        sink: &mut impl Sink<N>,
    ) -> Result<(), ReportError> {
        if let Some(first) = samples.first() {
            start(&mut self.monitor, &mut self.started, first.t);
        }
        self.monitor
            .try_step_block(samples, |x, o| sink.output(x, o, None))
    }

    /// Ends the stream: the episode still open, closed at the last sample.
    pub fn finish(&mut self) -> Option<Episode<f64, N>> {
        self.monitor.finish()
    }
}

/// One output to `sink`, until its first error (kept in `failed`).
fn feed<const N: usize>(
    sink: &mut impl Sink<N>,
    failed: &mut Result<(), ReportError>,
    s: &Sample<N>,
    o: &observer_core::MonitorOutput<f64, N>,
) {
    if failed.is_ok() {
        *failed = sink.output(s, o, None);
    }
}

/// The monitor's clock set at the first state it steps (a finite time: admitted).
fn start<const N: usize>(monitor: &mut Monitor<N>, started: &mut bool, t: f64) {
    if !*started {
        // Only a time that is not finite is refused: admission refuses it, and a log reader
        // refuses a row whose time is not finite.
        let _ = monitor.set_start_time(t);
        *started = true;
    }
}

impl<const N: usize> Admission<N> {
    /// One sample's admission: its time checked against the last one's, its values
    /// corrected, a short gap before it filled, and each state handed to `step` once its
    /// delayed torque has come.
    fn admit(
        &mut self,
        s: &Sample<N>,
        step: &mut impl FnMut(&Sample<N>),
    ) -> Result<(), DetectorError> {
        let Self {
            correction,
            identity,
            delay,
            delayed,
            dt,
            tolerance,
            last,
            repairs,
        } = self;
        let (dt, tolerance) = (*dt, *tolerance);
        if !s.t.is_finite() {
            return Err(DetectorError::SampleTime {
                t: s.t,
                last: last.map(|l| l.t),
            });
        }
        let x = if *identity { *s } else { correction.values(s) };
        let mut ready = |y: Sample<N>| {
            if !*delayed {
                return step(&y);
            }
            delay.push(y);
            while let Some(state) = delay.pop(Some(dt)) {
                step(&state);
            }
        };
        // The common case, the next sample on the grid, needs no more checks.
        let next = last.is_some_and(|p| (x.t - p.t - dt).abs() <= tolerance * dt);
        if let Some(prev) = last.filter(|_| !next) {
            let gap = x.t - prev.t;
            let periods = (gap / dt).round();
            if gap.abs() <= tolerance * dt {
                repairs.duplicates += 1;
                return Ok(());
            }
            if periods < 1.0 || (gap - periods * dt).abs() > tolerance * dt {
                repairs.off_grid += 1;
                return Ok(());
            }
            if periods > 1.0 {
                let missing = periods as u64 - 1;
                let filled = missing as f64 <= MAX_GAP_PERIODS;
                repairs.add_gap(Gap {
                    t_before: prev.t,
                    t_after: x.t,
                    missing,
                    filled,
                });
                if filled {
                    repairs.filled += missing;
                    for k in 1..=missing {
                        let w = k as f64 / periods;
                        let lerp = |a: &SVector<f64, N>, b: &SVector<f64, N>| a + (b - a) * w;
                        ready(Sample {
                            t: prev.t + k as f64 * dt,
                            q: lerp(&prev.q, &x.q),
                            qd: lerp(&prev.qd, &x.qd),
                            tau: lerp(&prev.tau, &x.tau),
                        });
                    }
                }
            }
        }
        *last = Some(x);
        ready(x);
        Ok(())
    }
}

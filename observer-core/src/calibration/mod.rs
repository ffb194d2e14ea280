//! Threshold calibration from collision-free and labeled push logs (paper Sect. 5.2, 5.5, made
//! a documented rule).
//!
//! The user replays logs recorded on their own arm through the monitor and hands every sample to
//! a [`Calibrator`] with its role: collision-free, inside a labeled push, or to be ignored (the
//! decay just after a push). The rule, per joint i and joint state s (rest or moving, see
//! [`crate::thresholds`]):
//!
//! * N1\[s\]\[i\] = max(`lpob_margin` · peak |LPOB_i| over the collision-free samples in state s,
//!   `lpob_floor`): normal work never triggers, with a margin for logs not seen;
//! * N2\[s\]\[i\] = max(`impact_margin` · peak |impact band_i| over the collision-free *and* push
//!   samples in state s, `impact_floor`): neither normal work (noise, stick-slip at a joint's
//!   start or stop) nor a calibrated push reaches it.
//!
//! The floors keep a noise-free log from setting thresholds at its numerical noise. The impact
//! floor is physical: a push whose torque rises as a raised cosine over D/2 puts the most into
//! the impact band at its onset, where its shape is that of an impact's onset too, ≈
//! A·(2π/D)²/(2·K2·ω_h); with the shape test ρ = 0.25, a 100 N·m push rising over 0.5 s stays
//! below 0.7 N·m there, while an impact with only 3 N·m on its strongest joint reaches ≥ 1 N·m
//! (both tested in `tests/distinction.rs`). A state a joint never visited in the logs takes the
//! other state's threshold. Nothing here looks at test logs: a test log is only replayed.
//!
//! # Thresholds that grow with the motion (with `std`)
//! With [`CalibrationOptions::envelope`], N1 is also bounded by the tightest upper envelope of
//! the collision-free LPOB in the arm's state ([`crate::envelope`]: a constant per joint state
//! plus slopes in the speed, the held dynamic torque, the model torque's change and the gravity
//! torque), fitted as a linear program over every collision-free sample (`envelope_fit`) and
//! multiplied by the margin; N1 is the larger of it and the peak rule. On motions like the
//! calibrated ones the peak rule decides, as before; where the residual grows with the state
//! (an inertial error, a late torque channel) a motion faster than the calibrated ones gets a
//! threshold that grows with it instead of a false alarm. The fit stores the samples, so it
//! needs `std`; without it N1 is the peak rule alone.
//!
//! [`Calibration::margins`] reports what the thresholds leave on the calibration data.

#[cfg(feature = "std")]
mod envelope_fit;

use nalgebra::SVector;

use crate::scalar::Scalar;
use crate::supervisor::SupervisorOptions;
#[cfg(feature = "std")]
use crate::thresholds::MAX_DYNAMIC_SLOPE;
use crate::thresholds::{JointStateOptions, JointStates, JointThresholds};
use crate::thresholds::{Motion, MotionTracker, ThresholdEnvelope};
use crate::validate::{non_negative, positive, ConfigError};

/// The calibration rule's constants.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct CalibrationOptions<T: Scalar> {
    /// N1 = this × the collision-free LPOB peak (2).
    pub lpob_margin: T,
    /// N2 = this × the collision-free and push impact-band peak (2).
    pub impact_margin: T,
    /// Smallest N1, N·m (0.1: a hundred steps of a 1e-3 N·m torque resolution).
    pub lpob_floor: T,
    /// Smallest N2, N·m (0.7: see the module documentation).
    pub impact_floor: T,
    /// When a joint counts as resting.
    pub joint_states: JointStateOptions<T>,
    /// The first samples of each log are not used, s (the supervisor's warm-up, 0.05).
    pub warmup: T,
    /// Fit N1 as an envelope in the arm's state (see the module documentation; true). Needs
    /// `std`; without it N1 is the peak rule.
    pub envelope: bool,
    /// The hold time constant of the dynamic torque for the envelope, s (0.1).
    pub envelope_hold: T,
    /// The least dynamic-torque slope of the envelope, before the margin (0: none). The model's
    /// inertial parameters that the calibration motions did not excite keep their prior
    /// uncertainty, and a motion faster than those shows it as a residual growing with the
    /// dynamic torque that the calibration samples never had; the calibration sets this to
    /// that relative uncertainty (see `tauwatch::workflow::calibrate`).
    pub envelope_dynamic_floor: T,
    /// The least slope of the envelope on the model torque's change Δ, before the margin (0:
    /// none). The logged torque of a row stands for the whole row while the model's torque
    /// changes within it, so the residual carries up to one row's change of the model torque;
    /// Δ is the change over `envelope_hold`, and the calibration sets this to dt / hold (0.1 at
    /// 100 Hz, see `tauwatch::workflow::calibrate`), so that a motion starting faster than the
    /// calibration's still lifts N1 by its own change.
    pub envelope_change_floor: T,
    /// u: N1 grows by this many standard deviations of the model's rest torque at the pose,
    /// on the joints whose spread the calibration replay saw (a model that reports one); 0
    /// (the default): not at all. [`crate::thresholds::SPREAD_SIGMAS`] (4) for calibration logs
    /// that do not cover the poses the arm works in: it trades sensitivity where the model is
    /// uncertain for no false alarm there (see that constant). `tauwatch::workflow::calibrate`
    /// sets it from its setup's `spread_sigmas` (by default, 4 on the joints where the spread
    /// matters).
    pub envelope_spread: T,
}

impl<T: Scalar> Default for CalibrationOptions<T> {
    fn default() -> Self {
        Self {
            lpob_margin: T::of_f64(2.0),
            impact_margin: T::of_f64(2.0),
            lpob_floor: T::of_f64(0.1),
            impact_floor: T::of_f64(0.7),
            joint_states: JointStateOptions::default(),
            warmup: T::of_f64(0.05),
            envelope: true,
            envelope_hold: ThresholdEnvelope::<T, 1>::default().hold,
            envelope_dynamic_floor: T::zero(),
            envelope_change_floor: T::zero(),
            envelope_spread: T::zero(),
        }
    }
}

impl<T: Scalar> CalibrationOptions<T> {
    /// Checks margins ≥ 1 and floors > 0, all finite.
    ///
    /// # Errors
    /// [`ConfigError`] naming the field and the value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (field, m) in [
            ("lpob_margin", self.lpob_margin),
            ("impact_margin", self.impact_margin),
        ] {
            if !(m >= T::one()) || !m.is_finite() {
                return Err(ConfigError::OutOfRange {
                    field,
                    value: m.as_f64(),
                    expected: "a finite margin ≥ 1",
                });
            }
        }
        positive("lpob_floor", self.lpob_floor)?;
        positive("impact_floor", self.impact_floor)?;
        non_negative("warmup", self.warmup)?;
        non_negative("envelope_hold", self.envelope_hold)?;
        non_negative("envelope_dynamic_floor", self.envelope_dynamic_floor)?;
        non_negative("envelope_change_floor", self.envelope_change_floor)?;
        non_negative("envelope_spread", self.envelope_spread)?;
        self.joint_states.validate()
    }
}

/// What a calibration sample is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SampleRole {
    /// Normal, collision-free work.
    CollisionFree,
    /// Inside a labeled intentional push.
    Push,
    /// Not used (e.g. the residual's decay right after a push).
    Ignore,
}

/// Per-joint peaks of |x| in each joint state, with sample counts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StatePeaks<T: Scalar, const N: usize> {
    /// Peak over samples where the joint rests or has just started or stopped.
    pub rest: SVector<T, N>,
    /// Peak over samples where the joint has been moving.
    pub moving: SVector<T, N>,
    /// Samples seen at rest, per joint.
    pub rest_samples: [u64; N],
    /// Samples seen moving, per joint.
    pub moving_samples: [u64; N],
}

impl<T: Scalar, const N: usize> StatePeaks<T, N> {
    fn new() -> Self {
        Self {
            rest: SVector::zeros(),
            moving: SVector::zeros(),
            rest_samples: [0; N],
            moving_samples: [0; N],
        }
    }

    fn observe(&mut self, states: &JointStates<T, N>, x: &SVector<T, N>) {
        for i in 0..N {
            let a = x[i].abs();
            if states.settled_moving(i) {
                self.moving_samples[i] += 1;
                if a > self.moving[i] {
                    self.moving[i] = a;
                }
            } else {
                self.rest_samples[i] += 1;
                if a > self.rest[i] {
                    self.rest[i] = a;
                }
            }
        }
    }

    fn max(&self, other: &Self) -> Self {
        let mut out = *self;
        for i in 0..N {
            out.rest[i] = self.rest[i].max(other.rest[i]);
            out.moving[i] = self.moving[i].max(other.moving[i]);
            out.rest_samples[i] += other.rest_samples[i];
            out.moving_samples[i] += other.moving_samples[i];
        }
        out
    }

    /// The rule: margin × peak, at least `floor`; a state never seen takes the other's.
    fn thresholds(&self, margin: T, floor: T) -> JointThresholds<T, N> {
        let mut rest = SVector::zeros();
        let mut moving = SVector::zeros();
        for i in 0..N {
            let (r, m) = match (self.rest_samples[i] > 0, self.moving_samples[i] > 0) {
                (true, true) => (self.rest[i], self.moving[i]),
                (true, false) => (self.rest[i], self.rest[i]),
                (false, true) => (self.moving[i], self.moving[i]),
                (false, false) => (T::zero(), T::zero()),
            };
            rest[i] = (r * margin).max(floor);
            moving[i] = (m * margin).max(floor);
        }
        JointThresholds { rest, moving }
    }
}

/// Why calibration could not produce thresholds.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CalibrationError {
    /// No collision-free sample was given.
    #[error("no collision-free samples: give at least one collision-free log")]
    NoCollisionFreeSamples,
    /// A residual handed to the calibrator was not finite.
    #[error("a residual was not finite at t = {t} s (joint {joint}); the log or model is broken")]
    NotFinite {
        /// When.
        t: f64,
        /// Which joint, 1-based.
        joint: usize,
    },
    /// The options are invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
}

/// Accumulates residual peaks over calibration logs (allocation-free), and with `std` and
/// [`CalibrationOptions::envelope`] the collision-free samples of the envelope fit.
#[derive(Clone, Debug)]
pub struct Calibrator<T: Scalar, const N: usize> {
    options: CalibrationOptions<T>,
    states: JointStates<T, N>,
    motion: MotionTracker<T, N>,
    #[cfg(feature = "std")]
    samples: [std::vec::Vec<envelope_fit::EnvelopeSample>; N],
    free_lpob: StatePeaks<T, N>,
    free_impact: StatePeaks<T, N>,
    push_lpob: StatePeaks<T, N>,
    push_impact: StatePeaks<T, N>,
    broken: Option<(f64, usize)>,
    log_start: Option<T>,
    /// The joints whose N1 grows with the rest torque's spread (all by default).
    spread_joints: [bool; N],
}

impl<T: Scalar, const N: usize> Calibrator<T, N> {
    /// An empty calibrator.
    ///
    /// # Errors
    /// [`ConfigError`] from [`CalibrationOptions::validate`].
    pub fn new(options: CalibrationOptions<T>) -> Result<Self, ConfigError> {
        options.validate()?;
        Ok(Self {
            options,
            states: JointStates::new(options.joint_states),
            motion: MotionTracker::new(options.envelope_hold),
            #[cfg(feature = "std")]
            samples: core::array::from_fn(|_| std::vec::Vec::new()),
            free_lpob: StatePeaks::new(),
            free_impact: StatePeaks::new(),
            push_lpob: StatePeaks::new(),
            push_impact: StatePeaks::new(),
            broken: None,
            log_start: None,
            spread_joints: [true; N],
        })
    }

    /// The same calibrator, growing N1 with the rest torque's spread
    /// ([`CalibrationOptions::envelope_spread`]) on the joints `joints` marks only: where the
    /// model's uncertainty matters against that joint's own thresholds. A joint's N1 raised
    /// without need hides the share of a collision it sees, which isolation, scanning from the
    /// tip, depends on.
    pub fn with_spread_joints(mut self, joints: [bool; N]) -> Self {
        self.spread_joints = joints;
        self
    }

    /// Call before each log: the joint states restart at rest.
    pub fn start_log(&mut self) {
        self.states.reset();
        self.motion.reset();
        self.log_start = None;
    }

    /// One monitor sample at time `t` with the arm's motion (velocities, dynamic and gravity
    /// torques), the LPOB residual and the impact band.
    pub fn observe(
        &mut self,
        t: T,
        motion: &Motion<'_, T, N>,
        lpob: &SVector<T, N>,
        impact: &SVector<T, N>,
        role: SampleRole,
    ) {
        self.states.step(t, motion.qd);
        #[cfg_attr(not(feature = "std"), allow(unused_variables))]
        let features = *self.motion.step(t, motion, None);
        let start = *self.log_start.get_or_insert(t);
        if role == SampleRole::Ignore || t - start < self.options.warmup {
            return;
        }
        for i in 0..N {
            if (!lpob[i].is_finite() || !impact[i].is_finite()) && self.broken.is_none() {
                self.broken = Some((t.as_f64(), i + 1));
            }
        }
        match role {
            SampleRole::CollisionFree => {
                self.free_lpob.observe(&self.states, lpob);
                self.free_impact.observe(&self.states, impact);
                #[cfg(feature = "std")]
                if self.options.envelope {
                    for i in 0..N {
                        if lpob[i].is_finite() {
                            self.samples[i].push(envelope_fit::EnvelopeSample {
                                moving: self.states.settled_moving(i),
                                speed: features.speed[i].as_f64(),
                                dynamic: features.dynamic[i].as_f64(),
                                change: features.change[i].as_f64(),
                                gravity: features.gravity[i].as_f64(),
                                spread: features.spread[i].as_f64(),
                                residual: lpob[i].abs().as_f64(),
                            });
                        }
                    }
                }
            }
            SampleRole::Push => {
                self.push_lpob.observe(&self.states, lpob);
                self.push_impact.observe(&self.states, impact);
            }
            SampleRole::Ignore => {}
        }
    }

    /// The thresholds by the rule of the module documentation.
    ///
    /// # Errors
    /// [`CalibrationError`] without collision-free samples or after a non-finite residual.
    pub fn finish(&self) -> Result<Calibration<T, N>, CalibrationError> {
        if let Some((t, joint)) = self.broken {
            return Err(CalibrationError::NotFinite { t, joint });
        }
        if self.free_lpob.rest_samples.iter().all(|&n| n == 0)
            && self.free_lpob.moving_samples.iter().all(|&n| n == 0)
        {
            return Err(CalibrationError::NoCollisionFreeSamples);
        }
        let o = &self.options;
        let lpob = self.free_lpob.thresholds(o.lpob_margin, o.lpob_floor);
        #[cfg_attr(not(feature = "std"), allow(unused_mut))]
        let mut lpob_envelope = ThresholdEnvelope {
            hold: o.envelope_hold,
            ..ThresholdEnvelope::default()
        };
        #[cfg_attr(not(feature = "std"), allow(unused_mut))]
        let mut lpob_margins = ratio(&lpob, &self.free_lpob);
        #[cfg(feature = "std")]
        if o.envelope {
            lpob_margins = self.fit_envelope(&lpob, &mut lpob_envelope);
        }
        let impact_source = self.free_impact.max(&self.push_impact);
        let impact = impact_source.thresholds(o.impact_margin, o.impact_floor);
        Ok(Calibration {
            lpob,
            lpob_envelope,
            lpob_margins,
            impact,
            free_lpob: self.free_lpob,
            free_impact: self.free_impact,
            push_lpob: self.push_lpob,
            push_impact: self.push_impact,
            joint_states: o.joint_states,
            warmup: o.warmup,
        })
    }
}

#[cfg(feature = "std")]
impl<T: Scalar, const N: usize> Calibrator<T, N> {
    /// Sets each joint's envelope to margin × its fit where the fit succeeds (its constants
    /// floored as the peak rule's are); a joint whose fit fails has none. Returns the margins
    /// left: per joint and state, the smallest N1 ÷ |r| over the samples, N1 the larger of the
    /// peak rule and the envelope.
    fn fit_envelope(
        &self,
        lpob: &JointThresholds<T, N>,
        env: &mut ThresholdEnvelope<T, N>,
    ) -> JointThresholds<T, N> {
        let o = &self.options;
        let margin = o.lpob_margin.as_f64();
        let floor = o.lpob_floor.as_f64();
        let mut left = ratio(lpob, &self.free_lpob);
        for i in 0..N {
            let cap = MAX_DYNAMIC_SLOPE / margin;
            let Some(mut e) = envelope_fit::fit_joint(&self.samples[i], cap) else {
                continue;
            };
            // Raising a slope keeps the envelope above every sample; the cap on c + e holds.
            let raised = |slope: f64, floor: T, other: f64| {
                slope.max(floor.as_f64().min(cap - other).max(0.0))
            };
            e.dynamic = raised(e.dynamic, o.envelope_dynamic_floor, e.change);
            e.change = raised(e.change, o.envelope_change_floor, e.dynamic);
            let of = |x: f64| T::of_f64(x * margin);
            env.rest[i] = of(e.rest).max(o.lpob_floor);
            env.moving[i] = of(e.moving).max(o.lpob_floor);
            env.speed[i] = of(e.speed);
            env.dynamic[i] = of(e.dynamic);
            env.change[i] = of(e.change);
            env.gravity[i] = of(e.gravity);
            let u = o.envelope_spread.as_f64();
            let spread = if self.spread_joints[i] && self.samples[i].iter().any(|s| s.spread > 0.0)
            {
                u
            } else {
                0.0
            };
            env.spread[i] = T::of_f64(spread);
            let (mut rest, mut moving) = (f64::MAX, f64::MAX);
            for s in &self.samples[i] {
                if s.residual > 0.0 {
                    let constant = if s.moving {
                        lpob.moving[i]
                    } else {
                        lpob.rest[i]
                    };
                    let n1 = (margin * e.at(s) + spread * s.spread)
                        .max(floor)
                        .max(constant.as_f64());
                    let m = if s.moving { &mut moving } else { &mut rest };
                    *m = m.min(n1 / s.residual);
                }
            }
            left.rest[i] = T::of_f64(rest);
            left.moving[i] = T::of_f64(moving);
        }
        left
    }
}

/// The calibrated thresholds and the peaks they came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration<T: Scalar, const N: usize> {
    /// N1 per joint and state by the peak rule (N1 is the larger of it and the envelope).
    pub lpob: JointThresholds<T, N>,
    /// How N1 grows with the arm's state.
    pub lpob_envelope: ThresholdEnvelope<T, N>,
    /// The smallest N1 ÷ |LPOB| over the collision-free samples, per joint and state.
    pub lpob_margins: JointThresholds<T, N>,
    /// N2 per joint and state.
    pub impact: JointThresholds<T, N>,
    /// LPOB peaks on the collision-free samples.
    pub free_lpob: StatePeaks<T, N>,
    /// Impact-band peaks on the collision-free samples.
    pub free_impact: StatePeaks<T, N>,
    /// LPOB peaks inside the labeled pushes.
    pub push_lpob: StatePeaks<T, N>,
    /// Impact-band peaks inside the labeled pushes.
    pub push_impact: StatePeaks<T, N>,
    /// The joint-state rule the thresholds were computed with.
    pub joint_states: JointStateOptions<T>,
    /// The warm-up the calibration skipped.
    pub warmup: T,
}

/// Threshold ÷ the largest calibration value below it, per joint and state: how far the
/// calibration data stayed from triggering (∞ where a state had no data).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Margins<T: Scalar, const N: usize> {
    /// N1 ÷ collision-free LPOB peak.
    pub lpob: JointThresholds<T, N>,
    /// N2 ÷ the larger of the collision-free and push impact-band peaks.
    pub impact: JointThresholds<T, N>,
}

impl<T: Scalar, const N: usize> Calibration<T, N> {
    /// The supervisor's defaults with these thresholds and joint-state rule.
    pub fn supervisor_options(&self) -> SupervisorOptions<T, N> {
        let mut o = SupervisorOptions::scheduled(self.lpob, self.impact);
        o.lpob_envelope = self.lpob_envelope;
        o.joint_states = self.joint_states;
        o.warmup = self.warmup;
        o
    }

    /// The margins the thresholds leave on the calibration data.
    pub fn margins(&self) -> Margins<T, N> {
        Margins {
            lpob: self.lpob_margins,
            impact: ratio(&self.impact, &self.free_impact.max(&self.push_impact)),
        }
    }
}

/// Threshold ÷ peak per joint and state (∞ where a state had no data).
fn ratio<T: Scalar, const N: usize>(
    n: &JointThresholds<T, N>,
    p: &StatePeaks<T, N>,
) -> JointThresholds<T, N> {
    let f = |a: T, b: T| {
        if b > T::zero() {
            a / b
        } else {
            T::max_value().unwrap_or(a)
        }
    };
    JointThresholds {
        rest: SVector::from_fn(|i, _| f(n.rest[i], p.rest[i])),
        moving: SVector::from_fn(|i, _| f(n.moving[i], p.moving[i])),
    }
}

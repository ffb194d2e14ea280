//! Contact/collision distinction with three priorities (paper Sect. 4.3, Fig. 2, Sect. 5.5),
//! organised in episodes.
//!
//! # The paper's principle, made robust to strong pushes
//! The LPOB (threshold N1) sees every external force; the BPOB sees fast ones, since an
//! intentional human touch has its energy below ~4.6 Hz. But the BPOB's first-order high-pass
//! s/(s+K2) passes a slow force as its *rate*: for a push τ(t) the BPOB is ≈ τ̇/K2, so a push
//! stronger or faster than the calibrated ones exceeds any absolute BPOB threshold (a 40 N·m push
//! rising in 0.5 s reaches ≈ 4 N·m on the BPOB, as much as a weak impact). The decision here
//! uses the **impact band**: the BPOB followed by one more high-pass section at ω_h
//! (10 Hz by default, [`crate::monitor::CollisionMonitor`] applies it). For a push it is
//! ≈ τ̈/(K2·ω_h), which grows with the push's *curvature* A·(2π/D)²/2 and stays ≈ 2 % of the push
//! amplitude for a rise over D/2 = 0.5 s; an impact (10–25 ms, content at 20–50 Hz, above every
//! corner) keeps ≈ 60 % of its LPOB peak. A sample is a **collision** when, on some joint i,
//!
//! * the impact band exceeds its threshold N2_i (set above the collision-free and push
//!   calibration data, so above noise, stick-slip and push leakage), and
//! * the LPOB exceeds N1_i on that joint (there is a force, not only a fast wiggle), and
//! * the impact band is at least `impact_ratio` (ρ, 0.25 by default) of the LPOB there: the
//!   *shape* test, which rejects the leakage of a strong push late in its rise (ratio ≈ 0.05
//!   there) while an impact's ratio stays ≥ 0.5 through its rise; and
//! * the force is rising: the BPOB and the impact band have the LPOB's sign. A push being let
//!   go ends with a jump of its curvature that reaches the impact band, but its BPOB (≈ τ̇/K2)
//!   then has the opposite sign.
//!
//! Otherwise an LPOB exceedance is a **contact**.
//!
//! # Priorities (Sect. 4.3)
//! * **collision** (high): an immediate reaction (stop, or retreat the collided joint) at the
//!   detecting sample; latched until [`Supervisor::reset`];
//! * **contact** (medium): the task pauses once the contact has lasted `pause_after` (0.5 s)
//!   and resumes `resume_after` (2 s) after it has gone;
//! * **normal** (low) otherwise.
//!
//! # Episodes and hysteresis
//! One push is one contact episode however its residual wiggles: an episode starts when the
//! LPOB exceeds N1 on some joint and ends only once every joint has stayed below
//! `release_fraction`·N1 for `release_time`. A collision during a contact closes the contact
//! and opens a collision episode. Each closed episode is returned once, as an [`Episode`].
//!
//! # Isolation after the peak (Eq. 32–33)
//! The reaction never waits. The link is decided over a window: for a collision from detection
//! until the LPOB has fallen to half its peak or `isolation.window` has passed (at the first
//! crossing only the proximal joints have risen, since the LPOB lags the force by its 8 ms time
//! constant); for a contact over the whole episode. A joint *carries* the event when its LPOB
//! exceeded `isolation.margin`·N1_i at some sample of the window and its peak is at least
//! `isolation.relative` of the largest joint's (`isolation.collision_relative` for a collision)
//! and at least `isolation.min_torque` (model error couples a few % of the torque of an impact
//! into every joint through ΔM·M⁻¹·τ_ext); the link is the most distal joint that
//! carries it, scanning from the tip (Eq. 32). A force whose line passes through a joint's axis
//! produces no torque on that joint: the joint sees nothing and the link is then named as the
//! most distal one whose joint does see it. The direction is the sign of each carrying joint's
//! peak (Eq. 33).

use nalgebra::SVector;

use crate::episode::{Episode, EpisodeKind, Reaction};
use crate::scalar::Scalar;
use crate::thresholds::{JointStateOptions, JointStates, JointThresholds};
use crate::validate::{in_range, non_negative, ConfigError};

/// The three priority levels of Sect. 4.3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Priority {
    /// No external force: normal work.
    Normal,
    /// An intentional contact is present or the task is paused for one.
    Contact,
    /// A collision was detected; latched until reset.
    Collision,
}

/// What the supervisor does about a collision.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum CollisionReaction {
    /// Stop the arm.
    #[default]
    Stop,
    /// Move the collided joint the way the external torque pushes it, i.e. away from the
    /// obstacle, opposite to the direction in which the arm struck it (paper Sect. 5.4).
    Retreat,
}

/// How the link is decided (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct IsolationOptions<T> {
    /// Longest isolation window after a collision's detection, s (0.03).
    pub window: T,
    /// A joint carries the event when its LPOB exceeded this multiple of N1 (1.0).
    pub margin: T,
    /// … and its peak is at least this fraction of the largest joint's peak (0.1 for a
    /// contact, whose LPOB follows the force) …
    pub relative: T,
    /// … (for a collision, 0.1: the same as the "≥ 10 % of the peak" by which a blind hit joint
    /// is excused; on the simulated suite 0.07 named more hit links, on the MuJoCo sessions it
    /// named a joint carrying 8 % of the peak) …
    pub collision_relative: T,
    /// … and at least this torque, N·m (1.0): below it a joint's share cannot be told from the
    /// model error at the accelerations of a hit.
    pub min_torque: T,
}

impl<T: Scalar> Default for IsolationOptions<T> {
    fn default() -> Self {
        Self {
            window: T::of_f64(0.03),
            margin: T::one(),
            relative: T::of_f64(0.1),
            collision_relative: T::of_f64(0.1),
            min_torque: T::one(),
        }
    }
}

/// Settings of a [`Supervisor`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SupervisorOptions<T: Scalar, const N: usize> {
    /// N1: LPOB thresholds per joint and joint state, N·m.
    pub lpob_thresholds: JointThresholds<T, N>,
    /// N2: impact-band thresholds per joint and joint state, N·m.
    pub impact_thresholds: JointThresholds<T, N>,
    /// ρ: a collision needs impact band ≥ ρ·LPOB on the joint (0.25).
    pub impact_ratio: T,
    /// A contact episode detected less than this long before a collision is that collision's
    /// own rise (the LPOB crosses N1 a few ms before the impact band crosses N2): it becomes the
    /// collision episode instead of being closed, s (0.05).
    pub upgrade_window: T,
    /// An episode ends once every joint's LPOB has stayed below this fraction of N1 … (0.5)
    pub release_fraction: T,
    /// … for this long, s (0.1).
    pub release_time: T,
    /// A collision's onset ([`Episode::t_start`]) is the first sample of the run in which the
    /// impact band exceeded this fraction of N2 (0.5): the band of an impact rises within a few
    /// ms, so half its threshold dates the start without the noise floor's early crossings.
    pub onset_fraction: T,
    /// When a joint counts as resting (selects the thresholds).
    pub joint_states: JointStateOptions<T>,
    /// Detection is armed this long after the first sample (and after a restart), s (0.05).
    /// The steady-state start takes the first sample as the constant past, measurement noise
    /// included; that noise decays with the LPOB's 8 ms time constant, to 0.2 % in 0.05 s.
    pub warmup: T,
    /// How the link is decided.
    pub isolation: IsolationOptions<T>,
    /// A contact pauses the task once it has lasted this long, s (paper: 0.5).
    pub pause_after: T,
    /// A paused task resumes this long after the contact has gone, s (paper: 2).
    pub resume_after: T,
    /// Stop or retreat on a collision.
    pub reaction: CollisionReaction,
}

impl<T: Scalar, const N: usize> SupervisorOptions<T, N> {
    /// The defaults with the same N1 (LPOB) and N2 (impact band) in every joint state.
    pub fn new(lpob_thresholds: SVector<T, N>, impact_thresholds: SVector<T, N>) -> Self {
        Self::scheduled(
            JointThresholds::uniform(lpob_thresholds),
            JointThresholds::uniform(impact_thresholds),
        )
    }

    /// The defaults with state-scheduled thresholds.
    pub fn scheduled(lpob: JointThresholds<T, N>, impact: JointThresholds<T, N>) -> Self {
        Self {
            lpob_thresholds: lpob,
            impact_thresholds: impact,
            impact_ratio: T::of_f64(0.25),
            upgrade_window: T::of_f64(0.05),
            release_fraction: T::of_f64(0.5),
            release_time: T::of_f64(0.1),
            onset_fraction: T::of_f64(0.5),
            joint_states: JointStateOptions::default(),
            warmup: T::of_f64(0.05),
            isolation: IsolationOptions::default(),
            pause_after: T::of_f64(0.5),
            resume_after: T::of_f64(2.0),
            reaction: CollisionReaction::Stop,
        }
    }

    /// Checks every field: thresholds finite and > 0, timings finite and ≥ 0, fractions in
    /// their ranges.
    ///
    /// # Errors
    /// [`ConfigError`] naming the field and the value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.lpob_thresholds
            .validate("lpob_thresholds.rest", "lpob_thresholds.moving")?;
        self.impact_thresholds
            .validate("impact_thresholds.rest", "impact_thresholds.moving")?;
        in_range(
            "impact_ratio",
            self.impact_ratio,
            0.0,
            10.0,
            "a ratio in [0, 10]",
        )?;
        in_range(
            "release_fraction",
            self.release_fraction,
            0.0,
            1.0,
            "a fraction in [0, 1]",
        )?;
        non_negative("release_time", self.release_time)?;
        in_range(
            "onset_fraction",
            self.onset_fraction,
            0.0,
            1.0,
            "a fraction in [0, 1]",
        )?;
        non_negative("upgrade_window", self.upgrade_window)?;
        self.joint_states.validate()?;
        non_negative("warmup", self.warmup)?;
        non_negative("isolation.window", self.isolation.window)?;
        in_range(
            "isolation.margin",
            self.isolation.margin,
            0.0,
            1e3,
            "a factor in [0, 1000]",
        )?;
        in_range(
            "isolation.relative",
            self.isolation.relative,
            0.0,
            1.0,
            "a fraction in [0, 1]",
        )?;
        in_range(
            "isolation.collision_relative",
            self.isolation.collision_relative,
            0.0,
            1.0,
            "a fraction in [0, 1]",
        )?;
        non_negative("isolation.min_torque", self.isolation.min_torque)?;
        non_negative("pause_after", self.pause_after)?;
        non_negative("resume_after", self.resume_after)
    }
}

/// The kind of a supervisor event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum EventKind {
    /// The LPOB exceeded N1 without the impact shape: a contact began.
    ContactStart,
    /// The contact has lasted `pause_after`: pause the task.
    ContactPause,
    /// The contact has been gone for `resume_after`: resume the task.
    ContactResume,
    /// A contact that had not paused the task ended.
    ContactEnd,
    /// An impact: react now.
    Collision,
    /// The collided link has been decided over the isolation window.
    CollisionIsolated,
    /// The collision's residual has decayed (the latch stays until reset).
    CollisionEnd,
}

impl EventKind {
    /// Lower-case name used in JSON.
    pub fn name(self) -> &'static str {
        match self {
            EventKind::ContactStart => "contact_start",
            EventKind::ContactPause => "contact_pause",
            EventKind::ContactResume => "contact_resume",
            EventKind::ContactEnd => "contact_end",
            EventKind::Collision => "collision",
            EventKind::CollisionIsolated => "collision_isolated",
            EventKind::CollisionEnd => "collision_end",
        }
    }
}

/// A typed supervisor event: what the controller acts on, sample by sample.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: serde::Serialize",
        deserialize = "T: serde::Deserialize<'de>"
    ))
)]
pub struct Event<T: Scalar, const N: usize> {
    /// What happened.
    pub kind: EventKind,
    /// The episode's estimated onset, s (see [`Episode::t_start`]).
    pub start_time: T,
    /// When this event was decided, s.
    pub detection_time: T,
    /// The link, 1-based, as known at this sample (final from `CollisionIsolated` on).
    pub link: Option<usize>,
    /// Eq. 33 direction per joint (±1, 0 where the joint does not carry the event).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array"))]
    pub direction: [i8; N],
    /// Largest-magnitude LPOB residual per joint over the episode so far, signed, N·m.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub peak_lpob: SVector<T, N>,
    /// Largest-magnitude BPOB residual per joint over the episode so far, signed, N·m.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub peak_bpob: SVector<T, N>,
    /// What to do.
    pub reaction: Reaction,
}

/// What one supervisor step produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupervisorOutput<T: Scalar, const N: usize> {
    /// The event decided at this sample, if any.
    pub event: Option<Event<T, N>>,
    /// An episode that closed at this sample, if any.
    pub closed: Option<Episode<T, N>>,
}

/// Windowed isolation state of one episode.
#[derive(Clone, Copy, Debug)]
struct Isolator<T: Scalar, const N: usize> {
    /// Largest |r_i| / N1_i seen per joint.
    score: SVector<T, N>,
    /// Signed LPOB value per joint at its largest magnitude.
    peak: SVector<T, N>,
    /// Largest max_i |r_i| in the window, for the end-of-rise test.
    norm_peak: T,
    frozen: bool,
}

impl<T: Scalar, const N: usize> Isolator<T, N> {
    fn new() -> Self {
        Self {
            score: SVector::zeros(),
            peak: SVector::zeros(),
            norm_peak: T::zero(),
            frozen: false,
        }
    }

    fn update(&mut self, lpob: &SVector<T, N>, n1: &SVector<T, N>) {
        if self.frozen {
            return;
        }
        let mut norm = T::zero();
        for i in 0..N {
            let a = lpob[i].abs();
            if a / n1[i] > self.score[i] {
                self.score[i] = a / n1[i];
            }
            if a > self.peak[i].abs() {
                self.peak[i] = lpob[i];
            }
            if a > norm {
                norm = a;
            }
        }
        if norm > self.norm_peak {
            self.norm_peak = norm;
        }
    }

    /// Has the LPOB fallen to half its window peak (the rise is over)?
    fn past_peak(&self, lpob: &SVector<T, N>) -> bool {
        let norm = lpob.iter().fold(T::zero(), |m, x| m.max(x.abs()));
        norm < self.norm_peak * T::of_f64(0.5)
    }

    /// Eq. 32 from the tip over the window; Eq. 33 signs of the carrying joints.
    fn decide(&self, o: &IsolationOptions<T>, kind: EpisodeKind) -> (Option<usize>, [i8; N]) {
        let largest = self.peak.iter().fold(T::zero(), |m, x| m.max(x.abs()));
        let relative = match kind {
            EpisodeKind::Contact => o.relative,
            EpisodeKind::Collision => o.collision_relative,
        };
        let mut direction = [0i8; N];
        let mut link = None;
        for i in 0..N {
            let p = self.peak[i].abs();
            let carries = self.score[i] > o.margin && p >= relative * largest && p >= o.min_torque;
            if carries {
                direction[i] = if self.peak[i] > T::zero() { 1 } else { -1 };
                link = Some(i + 1);
            }
        }
        if link.is_none() {
            // Nothing reached the isolation margin (an impact seen first in the impact band):
            // the joint with the largest score.
            let mut best = T::zero();
            for i in 0..N {
                if self.score[i] > best {
                    best = self.score[i];
                    link = Some(i + 1);
                }
            }
        }
        (link, direction)
    }
}

#[derive(Clone, Copy, Debug)]
struct Active<T: Scalar, const N: usize> {
    episode: Episode<T, N>,
    isolator: Isolator<T, N>,
    paused: bool,
    /// First sample of the current run below the release level.
    release_since: Option<T>,
    /// When a paused contact went away (waiting for the resume).
    gone_since: Option<T>,
}

impl<T: Scalar, const N: usize> Active<T, N> {
    fn new(kind: EpisodeKind, t_start: T, t: T) -> Self {
        Self {
            episode: Episode::new(kind, t_start, t),
            isolator: Isolator::new(),
            paused: false,
            release_since: None,
            gone_since: None,
        }
    }
}

/// The LPOB + BPOB supervisor: episodes, distinction, isolation and reactions. `step`
/// allocates nothing.
#[derive(Clone, Copy, Debug)]
pub struct Supervisor<T: Scalar, const N: usize> {
    options: SupervisorOptions<T, N>,
    states: JointStates<T, N>,
    active: Option<Active<T, N>>,
    latched: bool,
    /// Per joint, the first sample of the current run above the release level.
    lpob_onset: [Option<T>; N],
    impact_onset: Option<T>,
    /// Detection is armed from this time on (set at the first sample).
    armed_from: Option<T>,
}

fn track_peak<T: Scalar, const N: usize>(peak: &mut SVector<T, N>, x: &SVector<T, N>) {
    for i in 0..N {
        if x[i].abs() > peak[i].abs() {
            peak[i] = x[i];
        }
    }
}

impl<T: Scalar, const N: usize> Supervisor<T, N> {
    /// A supervisor in the normal state.
    ///
    /// # Errors
    /// [`ConfigError`] from [`SupervisorOptions::validate`].
    pub fn new(options: SupervisorOptions<T, N>) -> Result<Self, ConfigError> {
        options.validate()?;
        Ok(Self {
            options,
            states: JointStates::new(options.joint_states),
            active: None,
            latched: false,
            lpob_onset: [None; N],
            impact_onset: None,
            armed_from: None,
        })
    }

    /// The settings.
    pub fn options(&self) -> &SupervisorOptions<T, N> {
        &self.options
    }

    /// The current priority level.
    pub fn priority(&self) -> Priority {
        if self.latched {
            Priority::Collision
        } else if self.active.is_some() {
            Priority::Contact
        } else {
            Priority::Normal
        }
    }

    /// The episode in progress, if any.
    pub fn current_episode(&self) -> Option<&Episode<T, N>> {
        self.active.as_ref().map(|a| &a.episode)
    }

    /// Clears a latched collision and any episode in progress (after the operator has made the
    /// cell safe).
    pub fn reset(&mut self) {
        self.states.reset();
        self.active = None;
        self.latched = false;
        self.lpob_onset = [None; N];
        self.impact_onset = None;
        self.armed_from = None;
    }

    /// Disarms detection for the warm-up from `t` on (after the observers restarted).
    pub fn rearm(&mut self, t: T) {
        self.armed_from = Some(t + self.options.warmup);
    }

    /// Closes the episode in progress at `t` (the end of a log), deciding its link; the latch
    /// is kept.
    pub fn close_episode(&mut self, t: T) -> Option<Episode<T, N>> {
        self.close(t)
    }

    /// The LPOB thresholds N1 in force now.
    pub fn lpob_thresholds(&self) -> SVector<T, N> {
        self.options.lpob_thresholds.select(&self.states)
    }

    fn event(a: &Active<T, N>, kind: EventKind, t: T, reaction: Reaction) -> Event<T, N> {
        Event {
            kind,
            start_time: a.episode.t_start,
            detection_time: t,
            link: a.episode.link,
            direction: a.episode.direction,
            peak_lpob: a.episode.peak_lpob,
            peak_bpob: a.episode.peak_bpob,
            reaction,
        }
    }

    /// Closes the active episode; a contact that has already gone ended when it went.
    fn close(&mut self, t: T) -> Option<Episode<T, N>> {
        let mut a = self.active.take()?;
        let t_end = a.gone_since.unwrap_or(t);
        let (link, direction) = a.isolator.decide(&self.options.isolation, a.episode.kind);
        a.episode.link = link;
        a.episode.direction = direction;
        a.episode.t_end = Some(t_end);
        Some(a.episode)
    }

    fn open_contact(
        &mut self,
        t: T,
        onset: T,
        lpob: &SVector<T, N>,
        bpob: &SVector<T, N>,
        n1: &SVector<T, N>,
        paused: bool,
    ) -> Event<T, N> {
        let mut a = Active::new(EpisodeKind::Contact, onset, t);
        a.paused = paused;
        track_peak(&mut a.episode.peak_lpob, lpob);
        track_peak(&mut a.episode.peak_bpob, bpob);
        a.isolator.update(lpob, n1);
        let (link, direction) = a
            .isolator
            .decide(&self.options.isolation, EpisodeKind::Contact);
        a.episode.link = link;
        a.episode.direction = direction;
        self.active = Some(a);
        Self::event(&a, EventKind::ContactStart, t, Reaction::None)
    }

    fn open_collision(
        &mut self,
        t: T,
        lpob: &SVector<T, N>,
        bpob: &SVector<T, N>,
        n1: &SVector<T, N>,
        rise: Option<Active<T, N>>,
    ) -> Event<T, N> {
        let onset = self.impact_onset.unwrap_or(t);
        let mut a = match rise {
            Some(mut c) => {
                // The contact was this collision's rise: one episode, from the contact's onset.
                c.episode.kind = EpisodeKind::Collision;
                c.episode.t_start = c.episode.t_start.min(onset);
                c.episode.t_detect = t;
                c.paused = false;
                c.release_since = None;
                c.gone_since = None;
                c.isolator = Isolator::new();
                c
            }
            None => Active::new(EpisodeKind::Collision, onset, t),
        };
        track_peak(&mut a.episode.peak_lpob, lpob);
        track_peak(&mut a.episode.peak_bpob, bpob);
        a.isolator.update(lpob, n1);
        // The reaction cannot wait for the window: the instantaneous Eq. 32 scan names the
        // joint to retreat; the episode's link is decided after the window.
        let (link, direction) = a
            .isolator
            .decide(&self.options.isolation, EpisodeKind::Collision);
        a.episode.link = link;
        a.episode.direction = direction;
        let reaction = match (self.options.reaction, link) {
            (CollisionReaction::Retreat, Some(l)) if direction[l - 1] != 0 => Reaction::Retreat {
                joint: l,
                direction: direction[l - 1],
            },
            _ => Reaction::Stop,
        };
        a.episode.push_action(reaction, t);
        self.latched = true;
        let e = Self::event(&a, EventKind::Collision, t, reaction);
        self.active = Some(a);
        e
    }

    /// One sample at time `t` (s): joint velocities (for the joint states), the LPOB and BPOB
    /// residuals and the impact band. Returns the event decided at this sample and the episode
    /// that closed at it, if any. Samples with NaN never exceed a threshold and never release
    /// an episode.
    pub fn step(
        &mut self,
        t: T,
        qd: &SVector<T, N>,
        lpob: &SVector<T, N>,
        bpob: &SVector<T, N>,
        impact: &SVector<T, N>,
    ) -> SupervisorOutput<T, N> {
        self.states.step(qd, t);
        let armed_from = *self.armed_from.get_or_insert(t + self.options.warmup);
        if t < armed_from {
            return SupervisorOutput {
                event: None,
                closed: None,
            };
        }
        let n1 = self.options.lpob_thresholds.select(&self.states);
        let n2 = self.options.impact_thresholds.select(&self.states);
        // Two settings read in the loop; the options are copied only once an episode is open.
        let (release_fraction, impact_ratio, onset_fraction) = (
            self.options.release_fraction,
            self.options.impact_ratio,
            self.options.onset_fraction,
        );
        let mut above = false;
        let mut below_release = true;
        // The onset of a contact: of the joints above N1, the most recent start of a run above
        // the release level (a joint that has hovered there for long says nothing of this force).
        let mut onset: Option<T> = None;
        let mut impact_half = false;
        let mut impact_hit = false;
        // Nearly every sample has every joint below the release level (release_fraction ≤ 1,
        // so also below N1): then a pass without branches or `Option`s decides it. Otherwise
        // the full pass below, which gives the same flags.
        let mut any_over_release = false;
        for i in 0..N {
            let (l, y) = (lpob[i].abs(), impact[i].abs());
            let release = release_fraction * n1[i];
            any_over_release |= l > release;
            below_release &= l < release;
            impact_half |= y > onset_fraction * n2[i];
        }
        if !any_over_release {
            self.lpob_onset = [None; N];
        } else {
            for i in 0..N {
                let (l, y) = (lpob[i].abs(), impact[i].abs());
                above |= l > n1[i];
                self.lpob_onset[i] = if l > release_fraction * n1[i] {
                    Some(self.lpob_onset[i].unwrap_or(t))
                } else {
                    None
                };
                if l > n1[i] {
                    let s = self.lpob_onset[i].unwrap_or(t);
                    onset = Some(onset.map_or(s, |o: T| o.max(s)));
                }
                // A rising force: the BPOB (≈ τ̇/K2 for slow forces) and the impact band push the
                // same way as the LPOB. A push being let go falls, and its curvature jump at the
                // end reaches the impact band with the BPOB of the opposite sign.
                let rising = bpob[i] * lpob[i] > T::zero() && impact[i] * lpob[i] > T::zero();
                impact_hit |= rising && y > n2[i] && l > n1[i] && y >= impact_ratio * l;
            }
        }
        self.impact_onset = if impact_half {
            Some(self.impact_onset.unwrap_or(t))
        } else {
            None
        };
        let mut out = SupervisorOutput {
            event: None,
            closed: None,
        };

        let Some(mut a) = self.active else {
            if impact_hit {
                out.event = Some(self.open_collision(t, lpob, bpob, &n1, None));
            } else if above {
                out.event = Some(self.open_contact(t, onset.unwrap_or(t), lpob, bpob, &n1, false));
            }
            return out;
        };

        let o = self.options;
        track_peak(&mut a.episode.peak_lpob, lpob);
        track_peak(&mut a.episode.peak_bpob, bpob);
        match a.episode.kind {
            EpisodeKind::Contact => {
                if impact_hit {
                    if t - a.episode.t_detect <= o.upgrade_window {
                        out.event = Some(self.open_collision(t, lpob, bpob, &n1, Some(a)));
                    } else {
                        self.active = Some(a);
                        out.closed = self.close(t);
                        out.event = Some(self.open_collision(t, lpob, bpob, &n1, None));
                    }
                    return out;
                }
                a.isolator.update(lpob, &n1);
                let (link, direction) = a.isolator.decide(&o.isolation, EpisodeKind::Contact);
                a.episode.link = link;
                a.episode.direction = direction;
                if above && a.gone_since.is_some() {
                    // A new touch while the task waits to resume: the last contact ended when
                    // it went; this one is a new episode, and the task stays paused.
                    self.active = Some(a);
                    out.closed = self.close(t);
                    out.event =
                        Some(self.open_contact(t, onset.unwrap_or(t), lpob, bpob, &n1, true));
                    return out;
                }
                if above {
                    a.release_since = None;
                } else if below_release {
                    let since = a.release_since.unwrap_or(t);
                    a.release_since = Some(since);
                    if a.gone_since.is_none() && t - since >= o.release_time {
                        if a.paused {
                            a.gone_since = Some(since);
                        } else {
                            self.active = Some(a);
                            out.event =
                                Some(Self::event(&a, EventKind::ContactEnd, t, Reaction::None));
                            out.closed = self.close(since);
                            return out;
                        }
                    }
                } else {
                    a.release_since = None;
                }
                if let Some(gone) = a.gone_since {
                    if t - gone >= o.resume_after {
                        a.episode.push_action(Reaction::Resume, t);
                        self.active = Some(a);
                        out.event = Some(Self::event(
                            &a,
                            EventKind::ContactResume,
                            t,
                            Reaction::Resume,
                        ));
                        out.closed = self.close(gone);
                        let _ = gone;
                        return out;
                    }
                } else if !a.paused && !self.latched && t - a.episode.t_detect >= o.pause_after {
                    a.paused = true;
                    a.episode.push_action(Reaction::Pause, t);
                    out.event = Some(Self::event(&a, EventKind::ContactPause, t, Reaction::Pause));
                }
                self.active = Some(a);
            }
            EpisodeKind::Collision => {
                if !a.isolator.frozen {
                    a.isolator.update(lpob, &n1);
                    if t - a.episode.t_detect >= o.isolation.window || a.isolator.past_peak(lpob) {
                        a.isolator.frozen = true;
                        let (link, direction) =
                            a.isolator.decide(&o.isolation, EpisodeKind::Collision);
                        a.episode.link = link;
                        a.episode.direction = direction;
                        out.event = Some(Self::event(
                            &a,
                            EventKind::CollisionIsolated,
                            t,
                            Reaction::None,
                        ));
                    }
                }
                if below_release {
                    let since = a.release_since.unwrap_or(t);
                    a.release_since = Some(since);
                    if a.isolator.frozen && t - since >= o.release_time {
                        self.active = Some(a);
                        if out.event.is_none() {
                            out.event =
                                Some(Self::event(&a, EventKind::CollisionEnd, t, Reaction::None));
                        }
                        out.closed = self.close(since);
                        return out;
                    }
                } else {
                    a.release_since = None;
                }
                self.active = Some(a);
            }
        }
        out
    }
}

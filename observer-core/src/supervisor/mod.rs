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

//!
//! # A warm-up never hides a force
//! Detection is disarmed for `warmup` (0.05 s) after the first sample, after a restart of the
//! observers (a gap, an outage) and after a held sample, because each can leave a transient
//! in the residuals that is no external force. It suppresses only what those transients can
//! produce: a joint whose |LPOB| exceeds [`WARMUP_OVERRIDE`] × N1 plus what holds left
//! (below) arms detection at that sample, and the episode is decided as ever.
//! * **Start and restart.** An arm at rest starts in the steady state of its first sample,
//!   which takes that sample's noise as the constant past: a transient of at most the noise's
//!   peak, under N1 by construction. An arm in motion starts the convolutions at the sample
//!   with the −f·P(0) term of Eq. 11, which is exact for its momentum: the restarted LPOB is
//!   the uninterrupted one less the filter's free response from the state it had then, which
//!   for the first-order LPOB is e^(−Kt) times the residual at the restart, under N1 unless a
//!   force was acting. The two together stay under 2·N1; 3·N1 leaves a margin.
//! * **A hold** (n ≤ `max_bridged` rejected samples replaced by the last valid one) is an
//!   error in every input for n samples. Once samples return, what it left in the LPOB is at
//!   most n × Σ over the inputs (P, G + F − Cᵀq̇, τ) of the path's impulse-response peak after
//!   the pulse ([`HoldGains`](crate::HoldGains)) × the input's change across the hold. The
//!   monitor adds twice that bound (the change across the hold stands for the change at each
//!   held sample, which noise can exceed) to the override level of each joint.
//! * **A saturated torque** (a finite reading beyond its limit) is evidence of a force, not
//!   noise: after one the override level is N1 itself plus the hold's bound.

mod event;
pub mod isolation;
mod options;
mod transitions;

pub use event::{Event, EventKind, Priority, SupervisorOutput};
pub use isolation::{detect, directions, isolate, Detection};
pub use options::{CollisionReaction, IsolationOptions, SupervisorOptions};

use nalgebra::SVector;

use crate::elapsed::reached;
use crate::episode::{Episode, EpisodeKind, Reaction};
use crate::scalar::Scalar;
use crate::thresholds::JointStates;
use crate::thresholds::{ContactGate, Motion, MotionTracker};
use crate::validate::ConfigError;
use isolation::Isolator;
use transitions::Residuals;

/// During a warm-up, an LPOB beyond this multiple of N1 (plus what holds left) arms
/// detection at once: a start or restart leaves under 2·N1 (module docs).
pub const WARMUP_OVERRIDE: f64 = 3.0;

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
    /// Keeps the episode's signed peaks.
    fn track(&mut self, r: &Residuals<'_, T, N>) {
        track_peak(&mut self.episode.peak_lpob, r.lpob);
        track_peak(&mut self.episode.peak_bpob, r.bpob);
    }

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
    /// The state features the envelope of N1 scales with.
    motion: MotionTracker<T, N>,
    /// Whether N1 has a state-dependent part at all (else the tracker is skipped).
    enveloped: bool,
    active: Option<Active<T, N>>,
    latched: bool,
    /// Per joint, the first sample of the current run above the release level.
    lpob_onset: [Option<T>; N],
    impact_onset: Option<T>,
    /// Detection is armed from this time on (set at the first sample).
    armed_from: Option<T>,
    /// N1 for the joint states of the last sample.
    n1: SVector<T, N>,
    /// The constant N1 of those joint states, without the envelope: what a collision's
    /// isolation compares with, since the envelope grows with an impact's own torque (the
    /// dynamic torque of the deceleration it causes). A contact, slow, moves it little, and its
    /// isolation compares with the whole N1, which covers the model's error on the way.
    n1_constant: SVector<T, N>,
    /// While detection is disarmed (a warm-up), the multiple of N1 a joint's LPOB must exceed
    /// to arm it at once ([`WARMUP_OVERRIDE`], or 1 after a torque reading beyond its limit).
    warmup_ratio: T,
    /// … plus this per joint, N·m: what the holds within the warm-up can have left in the
    /// LPOB ([`hold_ended`](Self::hold_ended)).
    warmup_allowance: SVector<T, N>,
    /// The warm-up's override is in force (reset when detection arms).
    warming: bool,
    /// This sample is a held one standing in for a rejected one: no episode opens on it.
    holding: bool,
    /// N1 without the rest torque's spread (`ThresholdEnvelope::spread`): what a contact's
    /// isolation compares with. The spread bounds the model's error at poses the calibration
    /// did not visit by several standard deviations, to keep detection from false alarms
    /// there; once a contact is detected, a joint's residual above the fitted envelope is more
    /// likely the contact's share than that error, and isolation, scanning from the tip, needs
    /// the distal joints' shares (on `simulate --suite 900` with the spread in N1, 7 more of
    /// 492 contacts were named a link too proximal).
    n1_contact: SVector<T, N>,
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
        let states = JointStates::new(options.joint_states);
        Ok(Self {
            options,
            n1: options.lpob_thresholds.select(&states),
            n1_constant: options.lpob_thresholds.select(&states),
            n1_contact: options.lpob_thresholds.select(&states),
            states,
            motion: MotionTracker::new(options.lpob_envelope.hold),
            enveloped: !options.lpob_envelope.is_constant()
                || options.lpob_envelope.rest.iter().any(|a| *a > T::zero())
                || options.lpob_envelope.moving.iter().any(|a| *a > T::zero()),
            active: None,
            latched: false,
            lpob_onset: [None; N],
            impact_onset: None,
            armed_from: None,
            warmup_ratio: T::of_f64(WARMUP_OVERRIDE),
            warmup_allowance: SVector::zeros(),
            warming: true,
            holding: false,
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
        self.motion.reset();
        self.active = None;
        self.latched = false;
        self.lpob_onset = [None; N];
        self.impact_onset = None;
        self.armed_from = None;
        self.end_warmup();
        self.warming = true;
        self.n1 = self.options.lpob_thresholds.select(&self.states);
        self.n1_constant = self.n1;
        self.n1_contact = self.n1;
    }

    /// Disarms detection for the warm-up from `t` on, at a held sample (one standing in for a
    /// rejected one): no episode opens on this sample, and until the warm-up ends only an LPOB
    /// beyond [`WARMUP_OVERRIDE`] × N1 plus what the hold can leave
    /// ([`hold_ended`](Self::hold_ended)) arms detection at once.
    pub fn rearm(&mut self, t: T) {
        self.armed_from = Some(t + self.options.warmup);
        self.warming = true;
        self.holding = true;
    }

    /// The held sample stood in for a torque reading beyond its limit (finite): a channel at
    /// its rating is evidence of a force, so until the warm-up ends an LPOB beyond N1 itself
    /// plus what the hold can leave arms detection.
    pub fn saturated(&mut self) {
        self.warmup_ratio = T::one();
    }

    /// Samples are back after a hold: `transient` bounds, per joint, what it can have left in
    /// the LPOB, N·m ([`crate::monitor`] derives it from the filter). It is added to the
    /// warm-up's override level until detection arms.
    pub fn hold_ended(&mut self, transient: &SVector<T, N>) {
        self.warmup_allowance += transient;
    }

    /// The observers restarted at `t` (after a gap or an outage): detection is disarmed for
    /// the warm-up, and the envelope's model-torque change ignores the filters' start over it
    /// ([`MotionTracker::restarted`]). A restart leaves no hold in the filters: until the
    /// warm-up ends, an LPOB beyond [`WARMUP_OVERRIDE`] × N1 arms detection at once.
    pub fn restarted(&mut self, t: T) {
        self.armed_from = Some(t + self.options.warmup);
        self.end_warmup();
        self.warming = true;
        self.motion.restarted(t + self.options.warmup);
    }

    /// The warm-up's override back to its rest: [`WARMUP_OVERRIDE`] × N1, no allowance.
    fn end_warmup(&mut self) {
        self.warming = false;
        self.holding = false;
        self.warmup_ratio = T::of_f64(WARMUP_OVERRIDE);
        self.warmup_allowance = SVector::zeros();
    }

    /// Whether some joint's LPOB is beyond what a warm-up may suppress. NaN never is.
    fn overrides_warmup(&self, lpob: &SVector<T, N>) -> bool {
        (0..N).any(|i| lpob[i].abs() > self.warmup_ratio * self.n1[i] + self.warmup_allowance[i])
    }

    /// A gap in the samples after `t`: the episode in progress is closed at `t` (nothing is
    /// known of it after), and the onsets and joint states start again; the latch is kept.
    pub fn interrupt(&mut self, t: T) -> Option<Episode<T, N>> {
        self.states.reset();
        self.motion.reset();
        self.n1 = self.options.lpob_thresholds.select(&self.states);
        self.n1_constant = self.n1;
        self.n1_contact = self.n1;
        self.lpob_onset = [None; N];
        self.impact_onset = None;
        self.close(t)
    }

    /// Closes the episode in progress at `t` (the end of a log), deciding its link; the latch
    /// is kept.
    pub fn close_episode(&mut self, t: T) -> Option<Episode<T, N>> {
        self.close(t)
    }

    /// Whether N1 has a part that grows with the arm's state (then the monitor feeds it the
    /// model's dynamic torque).
    pub fn is_enveloped(&self) -> bool {
        self.enveloped
    }

    /// The state features of the last sample (all zero unless N1 has an envelope).
    pub fn motion_features(&self) -> &crate::thresholds::MotionFeatures<T, N> {
        self.motion.features()
    }

    /// The LPOB thresholds N1 in force now.
    pub fn lpob_thresholds(&self) -> SVector<T, N> {
        self.n1
    }

    fn event(a: &Active<T, N>, kind: EventKind, t: T, reaction: Reaction) -> Event<T, N> {
        Event {
            kind,
            t_start: a.episode.t_start,
            t_detect: t,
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

    /// One sample at time `t` (s): the arm's motion (velocities for the joint states, the
    /// dynamic and gravity torques for the envelope of N1), the LPOB and BPOB residuals and the
    /// impact band. Returns the event decided at this sample and the episode that closed at
    /// it, if any. Samples with NaN never exceed a threshold and never release an episode.
    pub fn step(
        &mut self,
        t: T,
        motion: &Motion<'_, T, N>,
        lpob: &SVector<T, N>,
        bpob: &SVector<T, N>,
        impact: &SVector<T, N>,
    ) -> SupervisorOutput<T, N> {
        self.states.step(t, motion.qd);
        let moving = self.states.settled();
        self.n1 = self.options.lpob_thresholds.select_settled(&moving);
        self.n1_constant = self.n1;
        self.n1_contact = self.n1;
        if self.enveloped {
            let gate = ContactGate {
                residual: lpob,
                threshold: &self.n1_constant,
            };
            let features = self.motion.step(t, motion, Some(&gate));
            let e = &self.options.lpob_envelope;
            let envelope = e.evaluate(&moving, features);
            self.n1 = self.n1.sup(&envelope);
            let unspread = envelope - e.spread.component_mul(&features.spread);
            self.n1_contact = self.n1_constant.sup(&unspread);
        }
        let armed_from = *self.armed_from.get_or_insert(t + self.options.warmup);
        let held = core::mem::replace(&mut self.holding, false);
        if !reached(t, armed_from) {
            // The warm-up suppresses what a start, a restart or a hold can produce, never a
            // force beyond it (issue 37: a saturated row at an impact hid the impact).
            if held || !self.overrides_warmup(lpob) {
                return SupervisorOutput::NOTHING;
            }
            self.armed_from = Some(t);
        }
        if self.warming {
            self.end_warmup();
        }
        let s = self.scan(t, lpob, bpob, impact);
        let r = Residuals { lpob, bpob };
        match self.active {
            None => self.step_normal(t, &r, &s),
            Some(a) => match a.episode.kind {
                EpisodeKind::Contact => self.step_contact(a, t, &r, &s),
                EpisodeKind::Collision => self.step_collision(a, t, &r, &s),
            },
        }
    }
}

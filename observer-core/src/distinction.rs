//! Contact/collision distinction with three priorities (paper Sect. 4.3, Fig. 2, Sect. 5.5).
//!
//! The LPOB (threshold N1) sees every external force; the BPOB (threshold N2) sees only fast
//! ones, since an intentional human touch has its energy below ~4.6 Hz:
//!
//! * **collision** (high priority): the BPOB exceeds N2 → an immediate reaction (stop, or
//!   retreat the collided joint), latched until [`Supervisor::reset`];
//! * **contact** (medium): the LPOB exceeds N1 and the BPOB does not → the task pauses once the
//!   contact has lasted `pause_after` (0.5 s) and resumes `resume_after` (2 s) after it is gone;
//! * **normal** (low) otherwise.

use core::fmt;

use nalgebra::SVector;

use crate::detection::detect;
use crate::Scalar;

/// The three priority levels of Sect. 4.3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Priority {
    /// No external force: normal work.
    Normal,
    /// An intentional contact is present or the task is paused for one.
    Contact,
    /// A collision was detected; latched until reset.
    Collision,
}

/// What the supervisor decided to do about a collision.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CollisionReaction {
    /// Stop the arm.
    #[default]
    Stop,
    /// Move the collided joint the way the external torque pushes it, i.e. away from the
    /// obstacle, opposite to the direction in which the arm struck it (paper Sect. 5.4).
    Retreat,
}

/// Settings of a [`Supervisor`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupervisorOptions<T: Scalar, const N: usize> {
    /// N1: LPOB thresholds per joint, N·m.
    pub lpob_thresholds: SVector<T, N>,
    /// N2: BPOB thresholds per joint, N·m.
    pub bpob_thresholds: SVector<T, N>,
    /// A contact pauses the task once it has lasted this long, s (paper: 0.5).
    pub pause_after: T,
    /// A paused task resumes this long after the contact has gone, s (paper: 2).
    pub resume_after: T,
    /// Stop or retreat on a collision.
    pub reaction: CollisionReaction,
}

impl<T: Scalar, const N: usize> SupervisorOptions<T, N> {
    /// The paper's timings (0.5 s, 2 s) with the given thresholds; reaction: stop.
    pub fn new(lpob_thresholds: SVector<T, N>, bpob_thresholds: SVector<T, N>) -> Self {
        Self {
            lpob_thresholds,
            bpob_thresholds,
            pause_after: T::of_f64(0.5),
            resume_after: T::of_f64(2.0),
            reaction: CollisionReaction::Stop,
        }
    }
}

/// The kind of a supervisor event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// The LPOB exceeded N1 (BPOB quiet): a contact began.
    ContactStart,
    /// The contact has lasted `pause_after`: pause the task.
    ContactPause,
    /// The contact has been gone for `resume_after`: resume the task.
    ContactResume,
    /// A contact shorter than `pause_after` ended without pausing the task.
    ContactEnd,
    /// The BPOB exceeded N2.
    Collision,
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
        }
    }
}

/// The action requested together with an event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reaction {
    /// Nothing to do.
    None,
    /// Pause the task.
    Pause,
    /// Resume the task.
    Resume,
    /// Stop the arm.
    Stop,
    /// Move joint `joint` (1-based) in `direction` (±1).
    Retreat {
        /// The collided joint.
        joint: usize,
        /// The sign of the external torque on it.
        direction: i8,
    },
}

/// A typed supervisor event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Event<T: Scalar, const N: usize> {
    /// What happened.
    pub kind: EventKind,
    /// When the force began, s: for contact events the first LPOB exceedance of the episode;
    /// for a collision the onset of the fast component, the first sample of the current run in
    /// which the BPOB exceeded half its threshold N2/2 on some joint.
    pub start_time: T,
    /// When this event was decided, s.
    pub detection_time: T,
    /// The collided/touched link, 1-based (Eq. 32), if known.
    pub link: Option<usize>,
    /// Eq. 33 direction per joint at detection (±1, 0 below threshold).
    pub direction: [i8; N],
    /// Largest-magnitude LPOB residual per joint over the episode, signed, N·m.
    pub peak_lpob: SVector<T, N>,
    /// Largest-magnitude BPOB residual per joint over the episode, signed, N·m.
    pub peak_bpob: SVector<T, N>,
    /// What to do.
    pub reaction: Reaction,
}

impl<T: Scalar, const N: usize> Event<T, N> {
    /// Writes the event as one JSON object (no allocation; `core::fmt::Write`).
    ///
    /// # Errors
    /// Whatever the writer returns.
    pub fn write_json<W: fmt::Write>(&self, w: &mut W) -> fmt::Result {
        write!(
            w,
            "{{\"kind\":\"{}\",\"start_time\":{},\"detection_time\":{},\"link\":",
            self.kind.name(),
            self.start_time.as_f64(),
            self.detection_time.as_f64()
        )?;
        match self.link {
            Some(l) => write!(w, "{l}")?,
            None => w.write_str("null")?,
        }
        w.write_str(",\"direction\":[")?;
        for (i, d) in self.direction.iter().enumerate() {
            write!(w, "{}{d}", if i > 0 { "," } else { "" })?;
        }
        for (name, v) in [
            ("peak_lpob", &self.peak_lpob),
            ("peak_bpob", &self.peak_bpob),
        ] {
            write!(w, "],\"{name}\":[")?;
            for (i, x) in v.iter().enumerate() {
                write!(w, "{}{}", if i > 0 { "," } else { "" }, x.as_f64())?;
            }
        }
        w.write_str("],\"reaction\":")?;
        match self.reaction {
            Reaction::None => w.write_str("\"none\"")?,
            Reaction::Pause => w.write_str("\"pause\"")?,
            Reaction::Resume => w.write_str("\"resume\"")?,
            Reaction::Stop => w.write_str("\"stop\"")?,
            Reaction::Retreat { joint, direction } => write!(
                w,
                "{{\"retreat\":{{\"joint\":{joint},\"direction\":{direction}}}}}"
            )?,
        }
        w.write_str("}")
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Mode<T> {
    Normal,
    /// In contact since `since`, not yet paused.
    Contact {
        since: T,
    },
    /// Task paused; `clear_since` is when the contact went away (None while it lasts).
    Paused {
        clear_since: Option<T>,
    },
    Collision,
}

/// The LPOB + BPOB supervisor state machine. `step` allocates nothing.
#[derive(Clone, Copy, Debug)]
pub struct Supervisor<T: Scalar, const N: usize> {
    options: SupervisorOptions<T, N>,
    mode: Mode<T>,
    episode_start: Option<T>,
    bpob_onset: Option<T>,
    peak_lpob: SVector<T, N>,
    peak_bpob: SVector<T, N>,
    link: Option<usize>,
    direction: [i8; N],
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
    pub fn new(options: SupervisorOptions<T, N>) -> Self {
        Self {
            options,
            mode: Mode::Normal,
            episode_start: None,
            bpob_onset: None,
            peak_lpob: SVector::zeros(),
            peak_bpob: SVector::zeros(),
            link: None,
            direction: [0; N],
        }
    }

    /// The current priority level.
    pub fn priority(&self) -> Priority {
        match self.mode {
            Mode::Normal => Priority::Normal,
            Mode::Contact { .. } | Mode::Paused { .. } => Priority::Contact,
            Mode::Collision => Priority::Collision,
        }
    }

    /// Clears a latched collision (after the operator has made the cell safe).
    pub fn reset(&mut self) {
        *self = Self::new(self.options);
    }

    fn event(&self, kind: EventKind, t: T, reaction: Reaction) -> Event<T, N> {
        Event {
            kind,
            start_time: self.episode_start.unwrap_or(t),
            detection_time: t,
            link: self.link,
            direction: self.direction,
            peak_lpob: self.peak_lpob,
            peak_bpob: self.peak_bpob,
            reaction,
        }
    }

    fn end_episode(&mut self) {
        self.episode_start = None;
        self.peak_lpob = SVector::zeros();
        self.peak_bpob = SVector::zeros();
        self.link = None;
        self.direction = [0; N];
    }

    /// One sample at time `t` (s) with the LPOB and BPOB residuals; returns the event decided
    /// at this sample, if any.
    pub fn step(
        &mut self,
        t: T,
        lpob: &SVector<T, N>,
        bpob: &SVector<T, N>,
    ) -> Option<Event<T, N>> {
        if self.mode == Mode::Collision {
            return None;
        }
        let low = detect(lpob, &self.options.lpob_thresholds);
        let high = detect(bpob, &self.options.bpob_thresholds);
        let half = detect(bpob, &(self.options.bpob_thresholds * T::of_f64(0.5)));
        if !half.any() {
            self.bpob_onset = None;
        } else if self.bpob_onset.is_none() {
            self.bpob_onset = Some(t);
        }
        if low.any() || high.any() {
            if self.episode_start.is_none() {
                self.episode_start = Some(t);
            }
            track_peak(&mut self.peak_lpob, lpob);
            track_peak(&mut self.peak_bpob, bpob);
        }
        if high.any() {
            // Isolate on the LPOB when it sees the force (it carries its full amplitude), else
            // on the BPOB.
            let d = if low.any() { low } else { high };
            self.link = d.link;
            self.direction = d.direction;
            self.mode = Mode::Collision;
            let reaction = match (self.options.reaction, d.link) {
                (CollisionReaction::Retreat, Some(link)) => Reaction::Retreat {
                    joint: link,
                    direction: d.direction[link - 1],
                },
                _ => Reaction::Stop,
            };
            let mut e = self.event(EventKind::Collision, t, reaction);
            e.start_time = self.bpob_onset.unwrap_or(t);
            return Some(e);
        }
        match self.mode {
            Mode::Normal => {
                if low.any() {
                    self.link = low.link;
                    self.direction = low.direction;
                    self.mode = Mode::Contact { since: t };
                    return Some(self.event(EventKind::ContactStart, t, Reaction::None));
                }
                self.end_episode();
                None
            }
            Mode::Contact { since } => {
                if low.any() {
                    self.link = low.link;
                    self.direction = low.direction;
                    if t - since >= self.options.pause_after {
                        self.mode = Mode::Paused { clear_since: None };
                        return Some(self.event(EventKind::ContactPause, t, Reaction::Pause));
                    }
                    return None;
                }
                let e = self.event(EventKind::ContactEnd, t, Reaction::None);
                self.mode = Mode::Normal;
                self.end_episode();
                Some(e)
            }
            Mode::Paused { clear_since } => {
                if low.any() {
                    self.mode = Mode::Paused { clear_since: None };
                    return None;
                }
                let since = clear_since.unwrap_or(t);
                if t - since >= self.options.resume_after {
                    let e = self.event(EventKind::ContactResume, t, Reaction::Resume);
                    self.mode = Mode::Normal;
                    self.end_episode();
                    return Some(e);
                }
                self.mode = Mode::Paused {
                    clear_since: Some(since),
                };
                None
            }
            Mode::Collision => None,
        }
    }
}

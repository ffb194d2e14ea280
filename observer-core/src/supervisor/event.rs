//! What the supervisor tells the controller, sample by sample.

use nalgebra::SVector;

use crate::episode::{Episode, Reaction};
use crate::scalar::Scalar;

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
    pub t_start: T,
    /// When this event was decided, s.
    pub t_detect: T,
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

impl<T: Scalar, const N: usize> Event<T, N> {
    /// Moves the event's times by `offset` s (onto a log's clock).
    pub fn shift_time(&mut self, offset: T) {
        self.t_start += offset;
        self.t_detect += offset;
    }
}

/// What one supervisor step produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupervisorOutput<T: Scalar, const N: usize> {
    /// The event decided at this sample, if any.
    pub event: Option<Event<T, N>>,
    /// An episode that closed at this sample, if any.
    pub closed: Option<Episode<T, N>>,
}

impl<T: Scalar, const N: usize> SupervisorOutput<T, N> {
    /// No event, no closed episode.
    pub const NOTHING: Self = Self {
        event: None,
        closed: None,
    };
}

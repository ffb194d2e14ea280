//! Episodes: one detected incident from its start to its end, with everything a log tool prints
//! about it (kind, start, detection and end times, link, direction, per-joint peaks, and the
//! supervisor's actions), as one record.

use core::fmt;

use nalgebra::SVector;

use crate::scalar::Scalar;

/// Contact (intentional, slow) or collision (impact, fast), Sect. 4.3.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum EpisodeKind {
    /// The LPOB exceeded N1 and the force was slow.
    Contact,
    /// The force had the shape of an impact.
    Collision,
}

impl EpisodeKind {
    /// `contact` or `collision`.
    pub fn name(self) -> &'static str {
        match self {
            EpisodeKind::Contact => "contact",
            EpisodeKind::Collision => "collision",
        }
    }
}

/// What the supervisor asked the controller to do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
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

/// One action and when it was taken (`{"action": …, "t": …}` in JSON).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Action<T> {
    /// What.
    #[cfg_attr(feature = "serde", serde(rename = "action"))]
    pub reaction: Reaction,
    /// When, s.
    #[cfg_attr(feature = "serde", serde(rename = "t"))]
    pub time: T,
}

/// Most actions one episode can carry: a contact pauses and resumes; a collision stops.
pub const MAX_ACTIONS: usize = 4;

/// One incident.
///
/// With the `serde` feature it is the object
/// `{"kind","t_start","t_detect","t_end","link","direction","peak_lpob","peak_bpob","actions"}`,
/// `actions` a list of [`Action`]s (at most [`MAX_ACTIONS`] are read back). In JSON a
/// non-finite number is `null` (serde_json's rule), so the text is always valid JSON.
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
pub struct Episode<T: Scalar, const N: usize> {
    /// Contact or collision.
    pub kind: EpisodeKind,
    /// Estimated onset of the force, s: for a contact the start of the LPOB's rise above the
    /// release level that led to detection; for a collision the first sample of the run in which
    /// the impact band exceeded half its threshold.
    pub t_start: T,
    /// When it was detected (the reaction time of a collision), s.
    pub t_detect: T,
    /// When it ended (the residual fell below the release level and stayed there), s; `None`
    /// while it lasts.
    pub t_end: Option<T>,
    /// The link named by isolation (Eq. 32), 1-based.
    pub link: Option<usize>,
    /// Eq. 33: per joint, the sign of the external torque (±1) on the joints that carry the
    /// event, 0 elsewhere.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array"))]
    pub direction: [i8; N],
    /// Largest-magnitude LPOB residual per joint over the episode, signed, N·m.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub peak_lpob: SVector<T, N>,
    /// Largest-magnitude BPOB residual per joint over the episode, signed, N·m.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub peak_bpob: SVector<T, N>,
    #[cfg_attr(feature = "serde", serde(with = "actions_serde"))]
    actions: [Option<Action<T>>; MAX_ACTIONS],
}

/// The episode's actions as a list of the ones taken (no `null` slots).
#[cfg(feature = "serde")]
mod actions_serde {
    use core::fmt;
    use core::marker::PhantomData;

    use serde::de::{Error, SeqAccess, Visitor};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use super::{Action, MAX_ACTIONS};

    pub fn serialize<S: Serializer, T: Serialize>(
        v: &[Option<Action<T>>; MAX_ACTIONS],
        s: S,
    ) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().flatten())
    }

    pub fn deserialize<'de, D, T>(d: D) -> Result<[Option<Action<T>>; MAX_ACTIONS], D::Error>
    where
        D: Deserializer<'de>,
        T: Deserialize<'de> + Copy,
    {
        struct Actions<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de> + Copy> Visitor<'de> for Actions<T> {
            type Value = [Option<Action<T>>; MAX_ACTIONS];
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "a list of at most {MAX_ACTIONS} actions")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut out = [None; MAX_ACTIONS];
                let mut n = 0;
                while let Some(a) = seq.next_element::<Action<T>>()? {
                    if n == MAX_ACTIONS {
                        return Err(A::Error::invalid_length(n + 1, &self));
                    }
                    out[n] = Some(a);
                    n += 1;
                }
                Ok(out)
            }
        }
        d.deserialize_seq(Actions(PhantomData))
    }
}

impl<T: Scalar, const N: usize> Episode<T, N> {
    /// A new episode detected at `t_detect`.
    pub fn new(kind: EpisodeKind, t_start: T, t_detect: T) -> Self {
        Self {
            kind,
            t_start,
            t_detect,
            t_end: None,
            link: None,
            direction: [0; N],
            peak_lpob: SVector::zeros(),
            peak_bpob: SVector::zeros(),
            actions: [None; MAX_ACTIONS],
        }
    }

    /// Records an action (ignored beyond [`MAX_ACTIONS`]).
    pub fn push_action(&mut self, reaction: Reaction, time: T) {
        if let Some(slot) = self.actions.iter_mut().find(|a| a.is_none()) {
            *slot = Some(Action { reaction, time });
        }
    }

    /// The actions taken, in order.
    pub fn actions(&self) -> impl Iterator<Item = &Action<T>> {
        self.actions.iter().flatten()
    }

    /// Moves every time of the episode by `offset` s (from the supervisor's clock, which counts
    /// from 0, onto a log's).
    pub fn shift_time(&mut self, offset: T) {
        self.t_start += offset;
        self.t_detect += offset;
        if let Some(t) = self.t_end.as_mut() {
            *t += offset;
        }
        for a in self.actions.iter_mut().flatten() {
            a.time += offset;
        }
    }

    /// Duration, s, if ended.
    pub fn duration(&self) -> Option<T> {
        self.t_end.map(|e| e - self.t_start)
    }
}

impl<T: Scalar, const N: usize> fmt::Display for Episode<T, N> {
    /// One line per incident: kind, start, detection and end times, link, direction, the
    /// largest LPOB peak and the actions.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:<9} start {:8.3} s  detect {:8.3} s  end ",
            self.kind.name(),
            self.t_start.as_f64(),
            self.t_detect.as_f64()
        )?;
        match self.t_end {
            Some(t) => write!(f, "{:8.3} s", t.as_f64())?,
            None => f.write_str("    open")?,
        }
        match self.link {
            Some(l) => write!(f, "  link {l}")?,
            None => f.write_str("  link ?")?,
        }
        f.write_str("  direction [")?;
        for (i, d) in self.direction.iter().enumerate() {
            let c = match d {
                1 => '+',
                -1 => '-',
                _ => '0',
            };
            write!(f, "{}{c}", if i > 0 { " " } else { "" })?;
        }
        f.write_str("]  peak LPOB [")?;
        for (i, x) in self.peak_lpob.iter().enumerate() {
            write!(f, "{}{:.2}", if i > 0 { " " } else { "" }, x.as_f64())?;
        }
        f.write_str("] N·m")?;
        for a in self.actions() {
            let name = match a.reaction {
                Reaction::None => "none",
                Reaction::Pause => "pause",
                Reaction::Resume => "resume",
                Reaction::Stop => "stop",
                Reaction::Retreat { .. } => "retreat",
            };
            write!(f, "  {name}@{:.3}", a.time.as_f64())?;
        }
        Ok(())
    }
}

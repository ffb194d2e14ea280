//! Episodes: one detected incident from its start to its end, with everything a log tool prints
//! about it (kind, start, detection and end times, link, direction, per-joint peaks, and the
//! supervisor's actions), as one record.

use core::fmt;

use nalgebra::SVector;

use crate::Scalar;

/// Contact (intentional, slow) or collision (impact, fast), Sect. 4.3.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

impl Reaction {
    fn write_json<W: fmt::Write>(&self, w: &mut W) -> fmt::Result {
        match *self {
            Reaction::None => w.write_str("\"none\""),
            Reaction::Pause => w.write_str("\"pause\""),
            Reaction::Resume => w.write_str("\"resume\""),
            Reaction::Stop => w.write_str("\"stop\""),
            Reaction::Retreat { joint, direction } => write!(
                w,
                "{{\"retreat\":{{\"joint\":{joint},\"direction\":{direction}}}}}"
            ),
        }
    }
}

/// One action and when it was taken.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Action<T> {
    /// What.
    pub reaction: Reaction,
    /// When, s.
    pub time: T,
}

/// Most actions one episode can carry: a contact pauses and resumes; a collision stops.
pub const MAX_ACTIONS: usize = 4;

/// One incident.
#[derive(Clone, Copy, Debug, PartialEq)]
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
    pub direction: [i8; N],
    /// Largest-magnitude LPOB residual per joint over the episode, signed, N·m.
    pub peak_lpob: SVector<T, N>,
    /// Largest-magnitude BPOB residual per joint over the episode, signed, N·m.
    pub peak_bpob: SVector<T, N>,
    actions: [Option<Action<T>>; MAX_ACTIONS],
}

fn write_number<W: fmt::Write>(w: &mut W, x: f64) -> fmt::Result {
    // JSON has no NaN or infinity: such a value is written as null, never as `NaN` or `inf`.
    if x.is_finite() {
        write!(w, "{x}")
    } else {
        w.write_str("null")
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

    /// Moves every time of the episode by `offset` s (the monitor counts from 0; a log may
    /// start at any time stamp).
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

    /// Writes the episode as one JSON object (no allocation):
    /// `{"kind","t_start","t_detect","t_end","link","direction","peak_lpob","peak_bpob","actions"}`
    /// with `actions` a list of `{"action": …, "t": …}`. Always valid JSON: non-finite numbers
    /// and unknown values are `null`.
    ///
    /// # Errors
    /// Whatever the writer returns.
    pub fn write_json<W: fmt::Write>(&self, w: &mut W) -> fmt::Result {
        write!(w, "{{\"kind\":\"{}\",\"t_start\":", self.kind.name())?;
        write_number(w, self.t_start.as_f64())?;
        w.write_str(",\"t_detect\":")?;
        write_number(w, self.t_detect.as_f64())?;
        w.write_str(",\"t_end\":")?;
        match self.t_end {
            Some(t) => write_number(w, t.as_f64())?,
            None => w.write_str("null")?,
        }
        w.write_str(",\"link\":")?;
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
                if i > 0 {
                    w.write_str(",")?;
                }
                write_number(w, x.as_f64())?;
            }
        }
        w.write_str("],\"actions\":[")?;
        for (i, a) in self.actions().enumerate() {
            if i > 0 {
                w.write_str(",")?;
            }
            w.write_str("{\"action\":")?;
            a.reaction.write_json(w)?;
            w.write_str(",\"t\":")?;
            write_number(w, a.time.as_f64())?;
            w.write_str("}")?;
        }
        w.write_str("]}")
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

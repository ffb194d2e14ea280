//! External forces on the links: where, which way, and how they vary in time.

use nalgebra::Vector3;

/// The time course of an external force's magnitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ForceProfile {
    /// peak·½(1 − cos(2π(t − start)/duration)) on [start, start + duration]: a smooth push whose
    /// spectrum lies below ~2/duration Hz (a hand).
    RaisedCosine {
        /// Onset, s.
        start: f64,
        /// Length, s.
        duration: f64,
        /// Peak force, N.
        peak: f64,
    },
    /// peak·sin(π(t − start)/duration) on [start, start + duration]: an impact (10–30 ms).
    HalfSine {
        /// Onset, s.
        start: f64,
        /// Length, s.
        duration: f64,
        /// Peak force, N.
        peak: f64,
    },
}

impl ForceProfile {
    /// The magnitude at time t, N.
    pub fn at(&self, t: f64) -> f64 {
        use core::f64::consts::PI;
        let (start, duration, peak, shape): (f64, f64, f64, fn(f64) -> f64) = match *self {
            ForceProfile::RaisedCosine {
                start,
                duration,
                peak,
            } => (start, duration, peak, |s| {
                0.5 * (1.0 - (2.0 * PI * s).cos())
            }),
            ForceProfile::HalfSine {
                start,
                duration,
                peak,
            } => (start, duration, peak, |s| (PI * s).sin()),
        };
        let s = (t - start) / duration;
        if (0.0..=1.0).contains(&s) {
            peak * shape(s)
        } else {
            0.0
        }
    }
}

/// A force on a point of a link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExternalForce {
    /// The link, 1-based.
    pub link: usize,
    /// The point of application in the link's frame, m.
    pub point: Vector3<f64>,
    /// Unit direction in the world frame.
    pub direction: Vector3<f64>,
    /// Magnitude over time.
    pub profile: ForceProfile,
}

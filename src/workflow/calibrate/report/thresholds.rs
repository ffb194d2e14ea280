//! The findings about the thresholds: their values per joint, what the collision-free
//! residual is made of, the start-of-motion correction, and what the detector can see.

use std::fmt;

use serde::Serialize;

use super::{header, lines, row};

/// N1 growing with the arm's state (`observer_core::thresholds`): the larger of N1 and
/// A + the slopes × the state.
#[derive(Clone, Debug, Serialize)]
pub struct Envelope {
    /// A at rest, N·m.
    pub rest: Vec<f64>,
    /// A moving, N·m.
    pub moving: Vec<f64>,
    /// Per rad/s.
    pub speed: Vec<f64>,
    /// Per N·m of the model's dynamic torque.
    pub dynamic: Vec<f64>,
    /// Per N·m of its change.
    pub change: Vec<f64>,
    /// Per N·m of gravity.
    pub gravity: Vec<f64>,
}

/// The thresholds per joint, and the margins they leave on the calibration logs.
#[derive(Clone, Debug, Serialize)]
pub struct Thresholds {
    /// N1 at rest, N·m.
    pub lpob_rest: Vec<f64>,
    /// N1 moving, N·m.
    pub lpob_moving: Vec<f64>,
    /// Its envelope, where N1 grows with the state.
    pub envelope: Option<Envelope>,
    /// N2 at rest, N·m.
    pub impact_rest: Vec<f64>,
    /// N2 moving, N·m.
    pub impact_moving: Vec<f64>,
    /// N1 ÷ the collision-free LPOB peak at rest (1e9 where there was none).
    pub margin_rest: Vec<f64>,
    /// Moving.
    pub margin_moving: Vec<f64>,
}

impl fmt::Display for Thresholds {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut out = vec![
            header("joint", self.lpob_rest.len()),
            row("N1 rest (N·m)", &self.lpob_rest),
            row("N1 moving (N·m)", &self.lpob_moving),
        ];
        if let Some(e) = &self.envelope {
            out.push(row("envelope A rest (N·m)", &e.rest));
            out.push(row("envelope A moving", &e.moving));
            out.push(row("+ per rad/s", &e.speed));
            out.push(row("+ per N·m dynamic", &e.dynamic));
            out.push(row("+ per N·m change", &e.change));
            out.push(row("+ per N·m gravity", &e.gravity));
        }
        out.push(row("N2 rest (N·m)", &self.impact_rest));
        out.push(row("N2 moving (N·m)", &self.impact_moving));
        out.push(row("margin N1 rest", &self.margin_rest));
        out.push(row("margin N1 moving", &self.margin_moving));
        lines(f, out)
    }
}

/// What the collision-free LPOB is made of on the calibrated model, N·m RMS per joint.
#[derive(Clone, Debug, Serialize)]
pub struct ResidualBudget {
    /// Moving.
    pub moving: Vec<f64>,
    /// Of it, noise.
    pub noise: Vec<f64>,
    /// Of it, the model's error.
    pub model_error: Vec<f64>,
    /// At rest.
    pub rest: Vec<f64>,
    /// The friction compensated.
    pub friction: Vec<f64>,
}

impl fmt::Display for ResidualBudget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        lines(
            f,
            [
                "  residual budget, collision-free LPOB (N·m RMS):".to_string(),
                row("moving", &self.moving),
                row("  of it noise", &self.noise),
                row("  of it model error", &self.model_error),
                row("at rest", &self.rest),
                row("friction compensated", &self.friction),
            ],
        )
    }
}

/// The start-of-motion correction (Eq. 34).
#[derive(Clone, Debug, Serialize)]
pub struct StartupCorrection {
    /// The motion onsets it was fitted on.
    pub onsets: usize,
    /// a.
    pub a: f64,
    /// b, rad/s².
    pub b: f64,
}

impl fmt::Display for StartupCorrection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "Eq. 34 from {} onsets: a = {:.3}, b = {:.4} rad/s²",
            self.onsets, self.a, self.b
        )
    }
}

/// The smallest external torque each joint detects, and the smallest force at the tool
/// flange detected in every direction ([`crate::estimate::detectable`]).
#[derive(Clone, Debug, Serialize)]
pub struct Detectable {
    /// Per joint, N1 moving, N·m.
    pub moving: Vec<f64>,
    /// At rest.
    pub rest: Vec<f64>,
    /// Whether N1 grows with the motion (the envelope).
    pub grows: bool,
    /// The force, N, at the first log's mean pose, moving.
    pub flange_force: Option<f64>,
}

impl fmt::Display for Detectable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let joints: Vec<String> = (self.moving.iter().zip(&self.rest).enumerate())
            .map(|(j, (m, r))| format!("joint {} {m:.2}; {r:.2} N·m", j + 1))
            .collect();
        let mut out = vec![format!(
            "smallest detectable external torque (N1 moving; at rest): {}{}",
            joints.join(", "),
            if self.grows {
                " (N1 grows with the motion by the envelope above)"
            } else {
                ""
            }
        )];
        out.extend(self.flange_force.map(|n| format!(
            "smallest force at the tool flange detected in every direction (moving, at the mean pose of the first log): {n:.1} N"
        )));
        lines(f, out)
    }
}

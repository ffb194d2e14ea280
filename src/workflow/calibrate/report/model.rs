//! The findings about the arm's model: its correction, a payload, the drives' rotor inertia
//! and ripple, the friction, how well the logs determine each body, and what they leave
//! uncertain of the torque at rest.

use std::fmt;

use serde::Serialize;

use super::{header, lines, row};

/// The inertial correction's effect.
#[derive(Clone, Debug, Serialize)]
pub struct ModelCorrection {
    /// The model's residual RMS on moving joints before and after, N·m.
    pub rms: (f64, f64),
    /// The rows fitted.
    pub rows: usize,
    /// How far the URDF's inertial parameters were allowed to move, %.
    pub prior_percent: f64,
}

impl fmt::Display for ModelCorrection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "model correction: residual RMS on moving joints {:.3} -> {:.3} N·m ({} rows); the URDF's inertial parameters held to ±{:.0} % (the prior the held-out blocks of the logs chose)",
            self.rms.0, self.rms.1, self.rows, self.prior_percent
        )
    }
}

/// The payload looked for on the last body (`identify_payload`).
#[derive(Clone, Debug, Serialize)]
pub struct Payload {
    /// Its mass, kg, where more than 0.5 kg was found.
    pub mass: Option<f64>,
    /// Its centre of mass in the last body's frame, m.
    pub com: [f64; 3],
    /// The last body's mass change, kg.
    pub change: f64,
    /// The model's residual RMS before and after, N·m.
    pub rms: (f64, f64),
}

impl fmt::Display for Payload {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = self.com;
        match self.mass {
            Some(dm) => write!(
                f,
                "an unmodelled payload of {dm:.2} kg on body 6, centre of mass ({:.3}, {:.3}, {:.3}) m in its frame (model residual RMS {:.3} -> {:.3} N·m)",
                c[0], c[1], c[2], self.rms.0, self.rms.1
            ),
            None => write!(
                f,
                "no payload found on body 6 (mass change {:.2} kg)",
                self.change
            ),
        }
    }
}

/// The rotor inertia per joint, kg·m² (`identify_armature`).
#[derive(Clone, Debug, Serialize)]
pub struct Armature {
    /// Per joint.
    pub armature: Vec<f64>,
}

impl fmt::Display for Armature {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a: Vec<String> = self.armature.iter().map(|v| format!("{v:.3}")).collect();
        write!(
            f,
            "rotor inertia (armature) per joint: {} kg·m², written in [model] armature",
            a.join(", ")
        )
    }
}

/// The drives' torque ripple at once and twice per motor revolution (`ripple_gear_ratio`).
#[derive(Clone, Debug, Serialize)]
pub struct Ripple {
    /// Per joint, its amplitude, N·m.
    pub amplitude: Vec<f64>,
}

impl fmt::Display for Ripple {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let shown: Vec<String> = (self.amplitude.iter().enumerate())
            .filter(|(_, a)| **a > 0.0)
            .map(|(j, a)| format!("joint {} {a:.3} N·m", j + 1))
            .collect();
        if shown.is_empty() {
            f.write_str("no torque ripple at once or twice per motor revolution shows in the logs")
        } else {
            write!(
                f,
                "torque ripple at once and twice per motor revolution (amplitude, written as [ripple]): {}",
                shown.join(", ")
            )
        }
    }
}

/// A joint's Stribeck excess over Coulomb + viscous friction.
#[derive(Clone, Debug, Serialize)]
pub struct StribeckExcess {
    /// 1-based.
    pub joint: usize,
    /// Its level, N·m.
    pub level: f64,
    /// The speed it decays over, rad/s.
    pub velocity: f64,
    /// Its standard deviations.
    pub evidence: f64,
}

/// The friction identified from the collision-free motion.
#[derive(Clone, Debug, Serialize)]
pub struct FrictionIdentified {
    /// Per joint, Coulomb level, N·m.
    pub coulomb: Vec<f64>,
    /// Viscous coefficient, N·m·s/rad.
    pub viscous: Vec<f64>,
    /// Offset, N·m.
    pub offset: Vec<f64>,
    /// The Stribeck excesses the logs show.
    pub stribeck: Vec<StribeckExcess>,
    /// The joints whose friction turns over a broader speed, with that speed (rad/s).
    pub broad: Vec<(usize, f64)>,
    /// The compensation's sign scale ε, rad/s.
    pub sign_scale: f64,
    /// The joints that moved one way only.
    pub one_way: Vec<usize>,
    /// The least time the other way that tells the Coulomb level from an offset, s.
    pub min_direction_time: f64,
}

impl fmt::Display for FrictionIdentified {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut out = vec![format!(
            "friction identified from the collision-free motion: Coulomb [{}] N·m, viscous [{}] N·m·s/rad, offset [{}] N·m",
            list(&self.coulomb),
            list(&self.viscous),
            list(&self.offset)
        )];
        if self.stribeck.is_empty() {
            out.push(
                "no Stribeck excess shown by the logs on any joint (Coulomb + viscous)".into(),
            );
        }
        out.extend(self.stribeck.iter().map(|s| format!(
            "joint {}: a Stribeck excess of {:.3} N·m decaying over {} rad/s ({:.0} standard deviations), compensated",
            s.joint, s.level, s.velocity, s.evidence
        )));
        if !self.broad.is_empty() {
            let broad: Vec<String> = (self.broad.iter())
                .map(|(j, e)| format!("joint {j} ({e} rad/s)"))
                .collect();
            out.push(format!(
                "the friction turns from one direction to the other over a broader speed than the compensation's sign scale ε = {} rad/s assumes, on {}: compensated so (a sharp Coulomb step there would read the difference at every start and stop as external torque, and set the thresholds by it)",
                self.sign_scale,
                broad.join(", ")
            ));
        }
        if !self.one_way.is_empty() {
            let joints: Vec<String> = self.one_way.iter().map(|j| format!("joint {j}")).collect();
            out.push(format!(
                "  {} moved one way only in these logs (under {} s the other way): the friction's Coulomb level and offset cannot be told apart, so it is taken as symmetric (offset 0); a motion the other way shows any asymmetry as external torque (calibrate on motions both ways)",
                joints.join(", "),
                self.min_direction_time
            ));
        }
        lines(f, out)
    }
}

/// One body's posterior ÷ prior standard deviation per inertial coordinate.
#[derive(Clone, Debug, Serialize)]
pub struct BodyExcitation {
    /// The mass.
    pub mass: f64,
    /// The first moment x, y, z.
    pub first_moment: [f64; 3],
    /// The rotational inertia xx, yy, zz, xy, xz, yz.
    pub inertia: [f64; 6],
}

/// How well the logs determine each body's inertial parameters (1: not excited, URDF kept).
#[derive(Clone, Debug, Serialize)]
pub struct Excitation {
    /// The parameter directions the logs determine, of the fit's.
    pub determined: (usize, usize),
    /// Per body.
    pub bodies: Vec<BodyExcitation>,
}

impl Excitation {
    /// Whether the logs hardly excite any rotational inertia (posterior ≥ 0.5 × prior σ on
    /// every body's best-seen coordinate).
    pub fn hardly_excited(&self) -> bool {
        self.bodies.iter().all(|b| fold(b, true) > 0.5)
    }
}

/// A body's best (smallest) or least (largest) seen inertia ratio.
fn fold(b: &BodyExcitation, best: bool) -> f64 {
    b.inertia.iter().copied().fold(
        if best { f64::INFINITY } else { 0.0 },
        if best { f64::min } else { f64::max },
    )
}

impl fmt::Display for Excitation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let body =
            |g: &dyn Fn(&BodyExcitation) -> f64| self.bodies.iter().map(g).collect::<Vec<f64>>();
        let mut out = vec![
            format!(
                "  excitation: the logs determine {} of the fit's {} parameter directions; posterior ÷ prior σ per body (1: not excited, URDF kept):",
                self.determined.0, self.determined.1
            ),
            header("body", self.bodies.len()),
            row("mass", &body(&|b| b.mass)),
        ];
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            out.push(row(
                &format!("first moment {axis}"),
                &body(&|b| b.first_moment[k]),
            ));
        }
        out.push(row("inertia, best seen", &body(&|b| fold(b, true))));
        out.push(row("inertia, least seen", &body(&|b| fold(b, false))));
        if self.hardly_excited() {
            out.push("the logs hardly excite any rotational inertia (posterior ≥ 0.5 × prior σ on every body): motions faster than these will show the URDF's inertia errors; record faster calibration motions, or rely on the thresholds' envelope".into());
        }
        lines(f, out)
    }
}

/// What the logs leave uncertain of the model's torque at rest, and whether N1 grows by it.
#[derive(Clone, Debug, Serialize)]
pub struct RestTorqueSpread {
    /// Per joint, its 1σ at the logs' poses, N·m.
    pub at_logs: Vec<f64>,
    /// And at the quantile of poses across the joints' turns.
    pub elsewhere: Vec<f64>,
    /// That quantile.
    pub quantile: f64,
    /// The σ N1 grows by on the joints of `grown` (0: none).
    pub sigmas: f64,
    /// The σ that matter: `sigmas`, or the default where N1 does not grow.
    pub matter_sigmas: f64,
    /// The joints where that many σ elsewhere exceed the smallest N1: (joint, that torque,
    /// the smallest N1), N·m.
    pub exceeding: Vec<(usize, f64, f64)>,
    /// The joints N1 grows on.
    pub grown: Vec<usize>,
}

impl fmt::Display for RestTorqueSpread {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let fmt = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut out = vec![format!(
            "the model's torque at rest is uncertain by (1σ, N·m per joint) [{}] at the logs' poses and up to [{}] at {:.0} % of poses across the joints' turns",
            fmt(&self.at_logs),
            fmt(&self.elsewhere),
            100.0 * self.quantile
        )];
        let short: Vec<String> = (self.exceeding.iter())
            .map(|(j, t, n1)| format!("joint {j} ({t:.2} against its smallest N1 {n1:.2} N·m)"))
            .collect();
        let u = self.matter_sigmas;
        if self.sigmas > 0.0 {
            let most = if short.is_empty() {
                String::new()
            } else {
                format!(": most on {}", short.join(", "))
            };
            let on: Vec<String> = self.grown.iter().map(|j| j.to_string()).collect();
            let joints = if on.len() == 1 { "joint" } else { "joints" };
            out.push(format!(
                "N1 grows by {} σ of it on {joints} {} where the arm leaves the logs' poses{most}",
                self.sigmas,
                on.join(", ")
            ));
        } else if !short.is_empty() {
            out.push(format!(
                "the logs do not cover the poses where {u} σ of it exceeds the smallest N1: {}; a motion there may raise false alarms: record calibration motions there, or calibrate with --spread-sigmas auto (N1 then grows by {u} σ of it on those joints)",
                short.join(", ")
            ));
        }
        lines(f, out)
    }
}

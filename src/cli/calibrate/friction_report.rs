//! `calibrate`'s report of the friction it identified from the collision-free motion
//! (issue 16, item 1): the coefficients, each joint's Stribeck excess and sign scale where the
//! logs show one, and the joints whose friction cannot be told from an offset.

use crate::workflow::{Calibrated, FRICTION_SIGN_SCALE};

/// Prints the identified friction of `cal`.
pub(super) fn report(cal: &Calibrated<6>) {
    let list = |f: fn(&robots::friction::StribeckParams<f64>) -> f64| -> String {
        let v: Vec<String> = cal
            .friction
            .joints
            .iter()
            .map(|j| format!("{:.3}", f(j)))
            .collect();
        v.join(", ")
    };
    say!(
            "friction identified from the collision-free motion: Coulomb [{}] N·m, viscous [{}] N·m·s/rad, offset [{}] N·m",
            list(|j| j.coulomb),
            list(|j| j.viscous),
            list(|j| j.offset)
        );
    let excess = cal
        .inertial
        .as_ref()
        .and_then(|g| g.friction_delta)
        .map(|d| d.map(|d| d.stribeck));
    match excess.filter(|e| e.iter().any(Option::is_some)) {
        Some(e) => {
            for (j, s) in e.iter().enumerate() {
                if let Some(s) = s {
                    say!(
                            "joint {}: a Stribeck excess of {:.3} N·m decaying over {} rad/s ({:.0} standard deviations), compensated",
                            j + 1,
                            s.level,
                            s.velocity,
                            s.evidence
                        );
                }
            }
        }
        None => say!("no Stribeck excess shown by the logs on any joint (Coulomb + viscous)"),
    }
    let broad: Vec<String> = cal
        .inertial
        .as_ref()
        .and_then(|g| g.friction_delta)
        .map(|d| {
            (0..6)
                .filter_map(|j| {
                    d[j].sign_scale
                        .map(|e| format!("joint {} ({e} rad/s)", j + 1))
                })
                .collect()
        })
        .unwrap_or_default();
    if !broad.is_empty() {
        say!(
            "the friction turns from one direction to the other over a broader speed than the compensation's sign scale ε = {} rad/s assumes, on {}: compensated so (a sharp Coulomb step there would read the difference at every start and stop as external torque, and set the thresholds by it)",
            FRICTION_SIGN_SCALE,
            broad.join(", ")
        );
    }
    let one_way: Vec<String> = cal
        .inertial
        .as_ref()
        .and_then(|g| g.friction_delta)
        .map(|d| {
            (0..6)
                .filter(|&j| d[j].one_way)
                .map(|j| format!("joint {}", j + 1))
                .collect()
        })
        .unwrap_or_default();
    if !one_way.is_empty() {
        say!(
                "  {} moved one way only in these logs (under {} s the other way): the friction's Coulomb level and offset cannot be told apart, so it is taken as symmetric (offset 0); a motion the other way shows any asymmetry as external torque (calibrate on motions both ways)",
                one_way.join(", "),
                robots::inertial_id::MIN_DIRECTION_TIME
            );
    }
}

//! `calibrate`'s report of the friction it identified from the collision-free motion
//! (issue 16, item 1): the coefficients, each joint's Stribeck excess and sign scale where the
//! logs show one, and the joints whose friction cannot be told from an offset.

use robots::inertial_id::FrictionDelta;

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
    let delta = cal.inertial.as_ref().and_then(|g| g.friction_delta);
    // The joints `name` says something of, each as it names them.
    let joints = |name: &dyn Fn(usize, &FrictionDelta) -> Option<String>| -> Vec<String> {
        delta.map_or_else(Vec::new, |d| {
            d.iter()
                .enumerate()
                .filter_map(|(j, d)| name(j, d))
                .collect()
        })
    };
    let excess = joints(&|j, d| {
        d.stribeck.map(|s| {
            format!(
                "joint {}: a Stribeck excess of {:.3} N·m decaying over {} rad/s ({:.0} standard deviations), compensated",
                j + 1,
                s.level,
                s.velocity,
                s.evidence
            )
        })
    });
    if excess.is_empty() {
        say!("no Stribeck excess shown by the logs on any joint (Coulomb + viscous)");
    }
    for line in &excess {
        say!("{line}");
    }
    let broad = joints(&|j, d| d.sign_scale.map(|e| format!("joint {} ({e} rad/s)", j + 1)));
    if !broad.is_empty() {
        say!(
            "the friction turns from one direction to the other over a broader speed than the compensation's sign scale ε = {} rad/s assumes, on {}: compensated so (a sharp Coulomb step there would read the difference at every start and stop as external torque, and set the thresholds by it)",
            FRICTION_SIGN_SCALE,
            broad.join(", ")
        );
    }
    let one_way = joints(&|j, d| d.one_way.then(|| format!("joint {}", j + 1)));
    if !one_way.is_empty() {
        say!(
            "  {} moved one way only in these logs (under {} s the other way): the friction's Coulomb level and offset cannot be told apart, so it is taken as symmetric (offset 0); a motion the other way shows any asymmetry as external torque (calibrate on motions both ways)",
            one_way.join(", "),
            robots::inertial_id::MIN_DIRECTION_TIME
        );
    }
}

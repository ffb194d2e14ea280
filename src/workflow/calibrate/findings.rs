//! The findings of a finished calibration, built from its result.

use nalgebra::SVector;
use robots::identify::inertial::{MIN_DIRECTION_TIME, PRIOR_SCALE};

use super::report::*;
use crate::log::Sample;
use crate::settings::IdentificationOptions;
use crate::workflow::{
    smallest_n1, spread_coverage, spread_matters, Calibrated, JointBudget, COVERAGE_QUANTILE,
    FRICTION_SIGN_SCALE,
};
use observer_core::thresholds::SPREAD_SIGMAS;

/// The model's findings: its correction, the payload, the armature, the ripple, the torque
/// gain, the friction.
pub(super) fn model(
    say: &mut impl FnMut(Finding),
    base: &robots::SerialChain<f64, 6>,
    cal: &Calibrated<6>,
    options: &IdentificationOptions,
    identified_friction: bool,
) {
    if let Some(i) = &cal.inertial {
        say(Finding::ModelCorrection(ModelCorrection {
            rms: (i.rms_before, i.rms_after),
            rows: i.rows,
            prior_percent: 100.0 * PRIOR_SCALE * i.prior_widening,
        }));
        if options.identify_payload {
            let added = super::added_payload(base, &cal.model);
            say(Finding::Payload(Payload {
                mass: added.map(|(dm, _)| dm),
                com: added.map_or([0.0; 3], |(_, c)| c.into()),
                change: cal.model.joints[5].mass - base.joints[5].mass,
                rms: (i.rms_before, i.rms_after),
            }));
        }
    }
    if let Some(a) = cal.inertial.as_ref().and_then(|i| i.armature) {
        say(Finding::Armature(Armature {
            armature: a.as_slice().to_vec(),
        }));
    }
    if let (Some(r), Some(_)) = (&cal.ripple, &options.ripple_gear_ratio) {
        say(Finding::Ripple(Ripple {
            amplitude: r.amplitude().iter().copied().collect(),
        }));
    }
    if let Some(k) = &cal.torque_gain {
        let gains: Vec<f64> = k.iter().copied().collect();
        for g in JointGain::notable(&gains) {
            say(Finding::TorqueGain(g));
        }
    }
    if identified_friction {
        say(Finding::Friction(friction(cal)));
    }
}

/// The friction identified from the collision-free motion.
fn friction(cal: &Calibrated<6>) -> FrictionIdentified {
    let list = |f: fn(&robots::model::friction::StribeckParams<f64>) -> f64| -> Vec<f64> {
        cal.friction.joints.iter().map(f).collect()
    };
    let delta = cal.inertial.as_ref().and_then(|g| g.friction_delta);
    let each = delta.iter().flat_map(|d| d.iter().enumerate());
    FrictionIdentified {
        coulomb: list(|j| j.coulomb),
        viscous: list(|j| j.viscous),
        offset: list(|j| j.offset),
        stribeck: (each.clone())
            .filter_map(|(j, d)| {
                d.stribeck.map(|s| StribeckExcess {
                    joint: j + 1,
                    level: s.level,
                    velocity: s.velocity,
                    evidence: s.evidence,
                })
            })
            .collect(),
        broad: (each.clone())
            .filter_map(|(j, d)| d.sign_scale.map(|e| (j + 1, e)))
            .collect(),
        sign_scale: FRICTION_SIGN_SCALE,
        one_way: each
            .filter(|(_, d)| d.one_way)
            .map(|(j, _)| j + 1)
            .collect(),
        min_direction_time: MIN_DIRECTION_TIME,
    }
}

/// The thresholds' table.
pub(super) fn thresholds(say: &mut impl FnMut(Finding), cal: &Calibrated<6>) {
    let c = &cal.calibration;
    let v = |x: &SVector<f64, 6>| x.iter().copied().collect::<Vec<f64>>();
    let e = &c.lpob_envelope;
    let [rest, moving, _, _] = super::file::margins(cal);
    say(Finding::Thresholds(Thresholds {
        lpob_rest: v(&c.lpob.rest),
        lpob_moving: v(&c.lpob.moving),
        envelope: (!e.is_constant()).then(|| Envelope {
            rest: v(&e.rest),
            moving: v(&e.moving),
            speed: v(&e.speed),
            dynamic: v(&e.dynamic),
            change: v(&e.change),
            gravity: v(&e.gravity),
        }),
        impact_rest: v(&c.impact.rest),
        impact_moving: v(&c.impact.moving),
        margin_rest: v(&rest),
        margin_moving: v(&moving),
    }));
}

/// The residual budget's table.
pub(super) fn budget(b: &[JointBudget]) -> ResidualBudget {
    let column = |f: fn(&JointBudget) -> f64| b.iter().map(f).collect::<Vec<f64>>();
    ResidualBudget {
        moving: column(|b| b.moving),
        noise: column(|b| b.noise),
        model_error: column(|b| b.model_error),
        rest: column(|b| b.rest),
        friction: column(|b| b.friction),
    }
}

/// The fit's excitation per body.
pub(super) fn excitation(e: &robots::identify::inertial::Excitation<6>) -> Excitation {
    Excitation {
        determined: e.determined,
        bodies: (e.bodies.iter())
            .map(|b| BodyExcitation {
                mass: b.mass,
                first_moment: b.first_moment,
                inertia: b.inertia,
            })
            .collect(),
    }
}

/// Where the logs leave the model's rest torque uncertain: per joint, its spread σ at the logs'
/// poses and elsewhere, and the joints where U σ elsewhere (the U N1 grows by, else
/// [`SPREAD_SIGMAS`]) exceeds the smallest N1, which a motion to those poses may then cross.
pub(super) fn spread(
    spread: &robots::dynamics::rest_torque_spread::RestTorqueSpread<f64, 6>,
    cal: &Calibrated<6>,
    logs: &[&[Sample<6>]],
) -> RestTorqueSpread {
    let c = &cal.calibration;
    let cov = spread_coverage(spread, &cal.model, logs);
    let sigmas = c.lpob_envelope.spread.max();
    let u = if sigmas > 0.0 { sigmas } else { SPREAD_SIGMAS };
    let matters = spread_matters(&cov, c, u);
    RestTorqueSpread {
        at_logs: cov.at_logs.to_vec(),
        elsewhere: cov.elsewhere.to_vec(),
        quantile: COVERAGE_QUANTILE,
        sigmas,
        matter_sigmas: u,
        exceeding: (0..6)
            .filter(|&i| matters[i])
            .map(|i| (i + 1, u * cov.elsewhere[i], smallest_n1(c, i)))
            .collect(),
        grown: (0..6)
            .filter(|&i| c.lpob_envelope.spread[i] > 0.0)
            .map(|i| i + 1)
            .collect(),
    }
}

/// The smallest external torque each joint can detect (N1 moving and at rest), and the
/// smallest force at the tool flange that is detected whatever its direction, at the mean
/// pose of `log`.
pub(super) fn detectable(cal: &Calibrated<6>, log: &[Sample<6>]) -> Detectable {
    let c = &cal.calibration;
    let q = log.iter().fold(SVector::<f64, 6>::zeros(), |a, s| a + s.q) / log.len().max(1) as f64;
    Detectable {
        moving: c.lpob.moving.iter().copied().collect(),
        rest: c.lpob.rest.iter().copied().collect(),
        grows: !c.lpob_envelope.is_constant(),
        flange_force: crate::estimate::smallest_flange_force(&cal.model, &q, &c.lpob.moving),
    }
}

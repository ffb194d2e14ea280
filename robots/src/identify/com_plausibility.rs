//! A URDF's centres of mass checked against the links that carry them.
//!
//! A link's mass lies along the link: between its joint and the next one, give or take a drive
//! housing or a wrist offset. A URDF can still put a centre of mass far outside its link, when
//! its inertial origins were written in another frame than the link's (a base frame at the
//! zero pose, a CAD frame): a published description of a 6 kg-payload cobot has its wrist
//! bodies' centres 1.1–1.4 m from their joints, on an arm that reaches 0.9 m. Such a body's
//! gravity torque is wrong by its mass × metres, far beyond any prior a model correction can
//! be given around it (the correction holds the URDF's values where the logs are silent): a
//! simulated arm with those inertial origins as its model kept a residual of 6.2 N·m after
//! the correction, thresholds of 16–43 N·m, and found 1 of 4 forces. Started instead from its
//! links' midpoints, the same correction left 0.06 N·m and found what the true model finds.
//! So a centre of mass farther from its link's segment than [`COM_REACH`] + half the segment
//! is reported and, for the fit, moved to the segment's midpoint; the mass and the inertia
//! about the centre are kept.

use nalgebra::Vector3;

use crate::model::chain::SerialChain;

/// How far beyond half its link's segment a centre of mass may lie, m: a drive housing, a
/// flange or a wrist offset (the UR5's and UR10's centres lie within 0.08 m of their
/// segments, the PUMA 560's shoulder body 0.23 m from its 0.43 m segment; a cobot's wrist body
/// whose next joint sits at its own origin has its centre 0.15 m out).
pub const COM_REACH: f64 = 0.2;

/// One body whose centre of mass its link cannot carry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImplausibleCom {
    /// The body, 1-based (link i, moved by joint i).
    pub body: usize,
    /// Its centre of mass as the model has it, in its frame, m.
    pub com: Vector3<f64>,
    /// Its distance from the segment between the body's joint and the next joint, m.
    pub distance: f64,
    /// The largest distance taken as plausible there ([`COM_REACH`] + half the segment), m.
    pub limit: f64,
    /// The segment's midpoint, in the body's frame: where the fit starts it instead, m.
    pub midpoint: Vector3<f64>,
}

/// The bodies of `model` whose centre of mass lies farther from their link's segment (from
/// the body's joint to the next joint's origin; for the last body, its joint alone) than
/// [`COM_REACH`] + half the segment's length, in order.
pub fn implausible_coms<const N: usize>(model: &SerialChain<f64, N>) -> Vec<ImplausibleCom> {
    (0..N)
        .filter_map(|i| {
            let j = &model.joints[i];
            let next = if i + 1 < N {
                model.joints[i + 1].translation
            } else {
                Vector3::zeros()
            };
            let length = next.norm();
            let along = if length > 0.0 {
                (j.com.dot(&next) / (length * length)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let distance = (j.com - next * along).norm();
            let limit = COM_REACH + 0.5 * length;
            // Not finite is for the URDF's own checks to refuse, not this one to move.
            (distance.is_finite() && distance > limit).then(|| ImplausibleCom {
                body: i + 1,
                com: j.com,
                distance,
                limit,
                midpoint: next * 0.5,
            })
        })
        .collect()
}

/// `model` with every [`implausible_coms`] body's centre of mass at its segment's midpoint
/// (mass and inertia about the centre kept), and those bodies.
pub fn recentred<const N: usize>(
    model: &SerialChain<f64, N>,
) -> (SerialChain<f64, N>, Vec<ImplausibleCom>) {
    let doubts = implausible_coms(model);
    let mut out = *model;
    for d in &doubts {
        out.joints[d.body - 1].com = d.midpoint;
    }
    (out, doubts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::data::ChainData;
    use crate::dynamics::kinematics::forward_kinematics;
    use crate::model::builtin;
    use nalgebra::SVector;

    /// The built-in arms' descriptions (UR5, UR10, PUMA 560) have no implausible centre, and
    /// recentring leaves them exactly as they are.
    #[test]
    fn the_builtin_arms_are_plausible() {
        for model in [builtin::UR5, builtin::UR10, builtin::puma560()] {
            assert_eq!(implausible_coms(&model), Vec::new());
            assert_eq!(recentred(&model).0, model);
        }
    }

    /// A UR5 whose inertial origins were written in the base frame at the zero pose (each
    /// centre's base-frame position taken as its body-frame one) has implausible centres on
    /// its forearm and wrist bodies (3–6, 0.68–0.82 m from their segments against limits of
    /// 0.20–0.40 m); recentring moves
    /// exactly those to their midpoints and keeps every mass and inertia.
    #[test]
    fn inertial_origins_in_the_base_frame_are_found_and_recentred() {
        let ur5 = builtin::UR5;
        let mut data = ChainData::new();
        forward_kinematics(&ur5, &mut data, &SVector::<f64, 6>::zeros());
        let mut wrong = ur5;
        for (b, j) in wrong.joints.iter_mut().enumerate() {
            j.com = data.position[b] + data.rotation[b] * j.com;
        }
        let doubts = implausible_coms(&wrong);
        println!("{doubts:?}");
        let bodies: Vec<usize> = doubts.iter().map(|d| d.body).collect();
        assert!(
            [3, 4, 5, 6].iter().all(|b| bodies.contains(b)),
            "{bodies:?}"
        );
        let (fixed, same) = recentred(&wrong);
        assert_eq!(same, doubts);
        for (i, (f, w)) in fixed.joints.iter().zip(&wrong.joints).enumerate() {
            assert_eq!((f.mass, f.inertia), (w.mass, w.inertia));
            match doubts.iter().find(|d| d.body == i + 1) {
                Some(d) => {
                    assert!(d.distance > d.limit && d.distance.is_finite());
                    assert_eq!(f.com, d.midpoint);
                }
                None => assert_eq!(f.com, w.com),
            }
        }
        assert_eq!(implausible_coms(&fixed), Vec::new());
    }
}

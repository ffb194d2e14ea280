//! Correction of the model's inertial parameters from collision-free logs.
//!
//! A URDF's inertial parameters are rarely those of the real arm (cables, motors, a tool, a few
//! percent of manufacturing spread), and the observer reports the difference as external
//! torque: a pose-dependent gravity offset and, during motion, inertial errors ΔM·q̈ that a
//! threshold calibrated on a few motions does not cover on others.
//!
//! The observer is linear in the inertial parameters. Each body has ten, in the basis
//! θ_b = (m, h = m·c, I_o) (mass, first moment, rotational inertia about the body frame's
//! origin): P = M(q)q̇, Cᵀq̇ and G are linear in them, and so is the residual
//! r(θ) = ḟ*P + f(0⁺)P + f*(G − Cᵀq̇) − f*(τ − F). On a collision-free log the true parameters
//! give r ≈ 0, so the model's residual is r = −R·δθ, where column k of the *filtered
//! regressor* R is the residual of the same observer run on a unit model (parameters e_k, no
//! torque, no friction). The correction δθ is its least-squares fit: no acceleration is
//! differentiated, since the observer's own filtering does the work (Eq. 10–13).
//!
//! Only rows of joints that have been moving for a while are used: a resting joint is held by
//! static friction with any torque up to its breakaway value, which no inertial parameter
//! explains. The parameters are scaled (a mass by the body's mass, a first moment by the mass
//! times 0.1 m, an inertia by the mass times 0.01 m²) and the fit is the maximum a posteriori
//! estimate under a prior that the URDF is right to within `PRIOR_SCALE` (10 %) of those
//! scales: the ridge weight is λ = σ_r²/(c·σ_θ²), with σ_r² the residual variance left by the
//! fit (a first, lightly regularized pass), σ_θ = `PRIOR_SCALE` and c = ω_f·dt/2 the share of
//! samples that are independent after the observer's filter (bandwidth ω_f). So a direction is
//! corrected only as far as the data outweighs the prior: directions the data cannot see (some
//! parameters appear only in combinations; the first joint's vertical axis carries no gravity)
//! stay at the URDF's values, and so do those one calibration motion barely excites — fitting
//! those to noise makes the model worse on other motions, and moves the residual an impact
//! leaves on the distal joints, on which isolation depends. Each column is one parameter on its
//! own (a mass, a first moment, an inertia entry about the origin), so a prior on one does not
//! hold back another. A body whose corrected mass is not physical (≤ half the URDF's) keeps its
//! URDF parameters; one whose inertia about the centre of mass is not (not positive definite,
//! or against the triangle inequality) keeps its fitted mass and centre of mass with the URDF's
//! inertia scaled with the mass, or, for a body that gained a payload, the nearest physical
//! inertia to the fit; a body kept at the URDF's is refitted without, so that no other body
//! makes up for it.
//!
//! The prior's width is chosen from the logs: σ_θ = w·`PRIOR_SCALE` for w in
//! [`PRIOR_WIDENINGS`] (10 % to 100 %), by blocked cross-validation. The logs' samples are
//! dealt out in blocks of [`CV_BLOCK`] s to [`CV_FOLDS`] folds; each fold is predicted by the
//! physical model fitted on the others, and the narrowest w whose prediction error is within
//! one standard error of the best w's is kept. A URDF 50–100 % off, or a payload it lacks, is
//! then corrected as far as the logs show it, and a URDF that is right keeps 10 %; held-out
//! blocks, unlike the fit's own residual, see through model errors that stay correlated over
//! a motion.

mod basis;
mod bodies;
mod excitation;
use crate::identify::friction_columns as friction;
mod normal;
mod physical;
mod rows;
mod solve;

pub use excitation::{BodyExcitation, Excitation};
pub use friction::{
    FrictionDelta, StribeckExcess, FRICTION_PRIOR, OFFSET_PRIOR, SIGN_SCALES, SIGN_SCALE_EVIDENCE,
    STRIBECK_EVIDENCE, STRIBECK_MAX_RATIO, STRIBECK_PRIOR, STRIBECK_VELOCITIES,
};

use nalgebra::{DMatrix, Matrix3, SVector, Vector3};
use observer_core::{
    ConfigError, ConvolutionFilter, Discretization, ObserverStart, ResidualFilter,
};

use crate::dynamics::data::ChainData;
use crate::identify::torque_fit::TorqueFit;
use crate::identify::torque_gain::GainFit;
use crate::identify::unit_observers::unit_observers;
use crate::model::chain::SerialChain;
use crate::model::friction::SmoothStribeck;
use crate::model::ripple::{TorqueRipple, RIPPLE_HARMONICS};
use basis::{scale, unit};
use normal::Normal;

/// Parameters per body.
pub const PER_BODY: usize = 10;

/// The first columns of a body that G(q) depends on: m, h_x, h_y, h_z.
pub const GRAVITY_COLUMNS: usize = 4;

/// The widenings of the inertial prior the fit chooses among (× [`PRIOR_SCALE`]: the URDF
/// within 10, 20, 50 or 100 %), by blocked cross-validation: a URDF 50–100 % off, or a
/// payload it lacks, is corrected as far as the logs show, and a URDF that is right keeps the
/// narrow prior.
pub const PRIOR_WIDENINGS: [f64; 4] = [1.0, 2.0, 5.0, 10.0];

/// Folds of the cross-validation: the logs' blocks of [`CV_BLOCK`] s, dealt out in turn.
pub const CV_FOLDS: usize = 5;

/// A cross-validation block, s: long against the observer filter's memory (8 ms) and the
/// time over which a model error stays correlated in a motion, so that a held-out block
/// tests the fit on motion it has not seen, not on the neighbours of its own rows.
pub const CV_BLOCK: f64 = 1.0;

/// Prior standard deviation of each scaled parameter about the URDF's value (10 % of a body's
/// mass, of its mass × 0.1 m, of its mass × 0.01 m²).
pub const PRIOR_SCALE: f64 = 0.1;

/// How far from the last body's origin an unmodelled payload's centre of mass may lie, m: the
/// prior scale of its first moment (× its mass) and of its inertia about the origin (× its
/// mass × this squared), which a tool 0.1–0.2 m out on the flange mostly is.
pub const PAYLOAD_REACH: f64 = 0.2;

/// Prior standard deviation of a joint's rotor inertia, kg·m²: wide (a drive's reflected
/// rotor inertia is 0.1–2 kg·m² on a 5–10 kg payload arm), so the logs decide.
pub const ARMATURE_PRIOR: f64 = 1.0;

/// Scale of a torque-gain column (a unit of the fit is this change of gain).
pub const GAIN_PRIOR: f64 = 1.0;

/// Prior standard deviation of a ripple coefficient, N·m: wide (real drives ripple by up to a
/// few N·m), so the logs decide.
pub const RIPPLE_PRIOR: f64 = 2.0;

/// A joint's ripple harmonic is kept when its amplitude is at least this many of its posterior
/// standard deviations (else it is noise the fit followed, and the joint gets none).
pub const RIPPLE_EVIDENCE: f64 = 5.0;

/// A joint's friction offset is fitted only where its rows cover this long, s, in each
/// direction of motion. Moving one way only, the Coulomb level (odd in q̇) and the offset (even)
/// enter every row as their sum, and what splits them is the low-speed ends of the moves, where
/// the smoothed sign is below 1, and the model's own errors there: on the reallike `gaps` arm,
/// whose shoulder (joint 2) moved up only in its 20 s `calib_free`, the fit gave F_c = 1.11 N·m
/// and an offset of −1.15, so that a test motion down met a compensation 2.3 N·m wrong and 13
/// false alarms. Without the other direction the friction is taken as symmetric: the offset
/// stays 0 and the Coulomb level takes the sum.
pub const MIN_DIRECTION_TIME: f64 = 0.5;

/// A joint's logged torque must correlate this well with the model's for its gain to be
/// identified (below it the gain stays 1: the joint's torques say too little).
pub const MIN_GAIN_CORRELATION: f64 = 0.9;

/// A corrected body up to this multiple of its URDF mass is taken as the URDF's body when its
/// fitted inertia is not physical (see [`InertialFit::solve`]); beyond it, as the body plus a
/// payload.
const SAME_BODY_MASS_RATIO: f64 = 1.5;

/// The friction columns of a fit.
#[derive(Clone, Debug)]
struct FrictionColumns<F, const O: usize, const N: usize> {
    /// Per joint, the unit observers of its columns ([`friction::PER_JOINT`] each).
    filters: Vec<ResidualFilter<f64, F, O, N>>,
    /// The compensation's sign smoothing ε of each joint, rad/s.
    epsilon: SVector<f64, N>,
    /// The Coulomb level of the compensation the logs are replayed with, N·m.
    coulomb: [f64; N],
    /// Per joint, the rows used with q̇ > 0 and with q̇ < 0.
    directions: [[usize; 2]; N],
}

/// Accumulates the normal equations of the fit, sample by sample.
#[derive(Clone, Debug)]
pub struct InertialFit<F, const O: usize, const N: usize> {
    base: SerialChain<f64, N>,
    units: Vec<(SerialChain<f64, N>, ResidualFilter<f64, F, O, N>)>,
    /// With friction identification, its columns' observers and what they start from.
    friction: Option<FrictionColumns<F, O, N>>,
    /// With ripple identification: the unit observers of the four harmonics of each joint
    /// (sin θ, cos θ, sin 2θ, cos 2θ, θ the motor angle), and the gears.
    ripple: Option<(Vec<ResidualFilter<f64, F, O, N>>, TorqueRipple<N>)>,
    /// With armature identification: per joint, the unit observer of a rotor inertia (a
    /// momentum q̇_j on its own joint).
    armature: Option<Vec<ResidualFilter<f64, F, O, N>>>,
    /// With torque-gain identification: the logged torque against the model's, at no delay,
    /// and against the model's and the joint's friction together.
    gain: Option<(TorqueFit<F, O, N>, GainFit<F, O, N>)>,
    /// Prior scale of the last body's mass, kg, when a payload is looked for (else its own).
    payload: Option<f64>,
    /// The scale of each inertial column (see `column_scale`), kept for the per-sample loop.
    scales: Vec<f64>,
    data: ChainData<f64, N>,
    /// The normal equations of each cross-validation fold ([`CV_FOLDS`]).
    folds: Vec<Normal>,
    /// Samples given in the current block, and blocks begun.
    block: (usize, usize),
    /// Samples per block ([`CV_BLOCK`] s).
    block_len: usize,
    /// Share of samples independent after the observer's filter, ω_f·dt/2 (at most 1).
    independent: f64,
}

/// The fitted correction.
#[derive(Clone, Debug, PartialEq)]
pub struct InertialCorrection<const N: usize> {
    /// The corrected model.
    pub model: SerialChain<f64, N>,
    /// δm per body, kg (0 for a body kept at its URDF values).
    pub delta_mass: [f64; N],
    /// Bodies whose correction was not physical and was dropped.
    pub kept_urdf: [bool; N],
    /// RMS of the residual rows used, before the correction, N·m.
    pub rms_before: f64,
    /// RMS predicted by the fit after it, N·m.
    pub rms_after: f64,
    /// With friction identification, the change of each joint's Coulomb, viscous and offset
    /// coefficients that the logs ask for, to add to the compensation the logs were replayed
    /// with.
    pub friction_delta: Option<[FrictionDelta; N]>,
    /// With armature identification, each joint's rotor inertia the logs show, kg·m² (≥ 0;
    /// the corrected model carries it).
    pub armature: Option<[f64; N]>,
    /// With torque-gain identification, the factor κ_j by which each joint's logged torque
    /// must be multiplied to be the torque the model explains (−1: the sign is flipped).
    pub torque_gain: Option<[f64; N]>,
    /// Rows used.
    pub rows: usize,
    /// The widening of the inertial prior the logs chose ([`PRIOR_WIDENINGS`]; 1: the URDF
    /// within [`PRIOR_SCALE`]).
    pub prior_widening: f64,
    /// Which parameters the logs determined and which stayed at the prior.
    pub excitation: Option<Excitation<N>>,
    /// With ripple identification, the ripple the logs show (harmonics without evidence
    /// zero), to add to the model's.
    pub ripple: Option<TorqueRipple<N>>,
    /// The posterior covariance of what sets the torque at rest, G(q) + F_o: per body its
    /// mass and first moment about its frame's origin in its frame (m, h_x, h_y, h_z; kg,
    /// kg·m), bodies in order, then per joint its friction offset F_o (N·m), then per joint
    /// the relative error δκ_j/κ_j of its identified torque gain (zero without gain
    /// identification): (4N + 2N)². All are linear, so the rest torque's uncertainty at a
    /// pose is yᵀ Σ y with y the gravity regressor ([`crate::identify::gravity_spread`]), the joint's
    /// offset unit and −G_j(q) for its gain.
    pub rest_covariance: DMatrix<f64>,
}

impl<F: ConvolutionFilter<f64, O> + Copy, const O: usize, const N: usize> InertialFit<F, O, N> {
    /// An empty fit around `model`, with the observer filter `filter` discretized as the
    /// monitor does it (model terms `method`, steady-state start).
    ///
    /// # Errors
    /// [`ConfigError`] for an unstable filter or a bad period.
    pub fn new(
        model: &SerialChain<f64, N>,
        filter: F,
        dt: f64,
        method: Discretization<f64>,
    ) -> Result<Self, ConfigError> {
        let mut units = Vec::with_capacity(N * PER_BODY);
        for i in 0..N {
            for k in 0..PER_BODY {
                let mut m = *model;
                for j in m.joints.iter_mut() {
                    j.mass = 0.0;
                    j.com = Vector3::zeros();
                    j.inertia = Matrix3::zeros();
                }
                let (mass, com, inertia) = unit(k);
                m.joints[i].mass = mass;
                m.joints[i].com = com;
                m.joints[i].inertia = inertia;
                let f = ResidualFilter::new(
                    filter,
                    dt,
                    method,
                    Discretization::ZeroOrderHold,
                    ObserverStart::SteadyState,
                )?;
                units.push((m, f));
            }
        }
        let p = N * PER_BODY;
        // The filter's bandwidth: the geometric mean of its pole magnitudes, |a_O|^(1/O).
        let den = filter.denominator();
        let bandwidth = if O == 0 {
            1.0 / dt
        } else {
            den[O - 1].abs().powf(1.0 / O as f64)
        };
        let independent = (bandwidth * dt / 2.0).clamp(1e-6, 1.0);
        let mut fit = Self {
            independent,
            base: *model,
            units,
            friction: None,
            ripple: None,
            armature: None,
            gain: None,
            payload: None,
            scales: Vec::new(),
            data: ChainData::new(),
            folds: vec![Normal::zeros(p); CV_FOLDS],
            block: (0, 0),
            block_len: ((CV_BLOCK / dt).round() as usize).max(1),
        };
        fit.scales = fit.inertial_scales();
        Ok(fit)
    }

    /// Also identifies each joint's Coulomb and viscous friction and a constant offset, jointly
    /// with the inertial parameters, from ordinary motion (no sweeps), as changes to `given`,
    /// the compensation the logs are replayed with: three more columns per joint, the
    /// observer's response to the compensation's own smoothed sign (its scale ε), to q̇ and to
    /// a unit torque. The first two have a weak prior ([`FRICTION_PRIOR`] N·m per unit), since
    /// a URDF says nothing of friction; the offset a narrower one ([`OFFSET_PRIOR`]), since a
    /// joint that moves one way only in the logs cannot tell it from its Coulomb level, and the
    /// Coulomb level is what the other direction needs. Each joint also gets a Stribeck excess
    /// (Eq. 36) where the logs show one: one candidate column per velocity of
    /// [`STRIBECK_VELOCITIES`], of which the solve keeps at most one (see
    /// [`FrictionDelta::stribeck`]); and a joint that `given` compensates for no Coulomb
    /// friction may instead have its Coulomb level smoothed over a broader sign scale, one
    /// candidate column per scale of [`SIGN_SCALES`] above the joint's own ε (see
    /// [`FrictionDelta::sign_scale`]).
    ///
    /// # Errors
    /// [`ConfigError`] for an unstable filter, a bad period or a `given` that does not
    /// validate.
    pub fn with_friction(
        mut self,
        filter: F,
        dt: f64,
        method: Discretization<f64>,
        given: &SmoothStribeck<f64, N>,
    ) -> Result<Self, ConfigError> {
        given.validate()?;
        let filters = unit_observers(filter, dt, method, friction::PER_JOINT * N)?;
        self.friction = Some(FrictionColumns {
            filters,
            epsilon: given.epsilon,
            coulomb: given.joints.map(|j| j.coulomb),
            directions: [[0; 2]; N],
        });
        self.resize();
        Ok(self)
    }

    /// Also identifies a gain κ_j per joint of the logged torque (a wrong or sign-flipped
    /// current constant): the logged torque, filtered as the observer does, against the
    /// torque the URDF model explains and the joint's friction ([`crate::identify::torque_gain`]). The
    /// URDF's masses fix the scale; the other parameters are then fitted on the corrected
    /// torques. `epsilon` is the friction compensation's sign smoothing per joint, rad/s.
    ///
    /// # Errors
    /// [`ConfigError`] for an unstable filter, a bad period or smoothing.
    pub fn with_torque_gain(
        mut self,
        filter: F,
        dt: f64,
        method: Discretization<f64>,
        epsilon: SVector<f64, N>,
    ) -> Result<Self, ConfigError> {
        self.gain = Some((
            TorqueFit::new(filter, dt, method, 0.0)?,
            GainFit::new(filter, dt, method, epsilon)?,
        ));
        self.resize();
        Ok(self)
    }

    /// Also identifies each joint's torque ripple at once and twice per motor revolution
    /// ([`crate::model::ripple`], gears `gear_ratio`), jointly with the rest: four more columns per
    /// joint, the observer's response to each unit harmonic as a position-dependent torque of
    /// the model. Prior [`RIPPLE_PRIOR`] N·m.
    ///
    /// # Errors
    /// [`ConfigError`] for an unstable filter, a bad period or a zero or non-finite gear.
    pub fn with_ripple(
        mut self,
        filter: F,
        dt: f64,
        method: Discretization<f64>,
        gear_ratio: SVector<f64, N>,
    ) -> Result<Self, ConfigError> {
        let gears = TorqueRipple::zero(gear_ratio);
        gears.validate()?;
        let filters = unit_observers(filter, dt, method, 2 * RIPPLE_HARMONICS * N)?;
        self.ripple = Some((filters, gears));
        self.resize();
        Ok(self)
    }

    /// Also identifies each joint's rotor inertia (armature: gear ratio² × the motor's rotor
    /// inertia, which a URDF lacks and a real drive adds to M(q)'s diagonal), jointly with the
    /// rest: one more column per joint, the observer's response to a momentum q̇_j on joint j.
    /// Prior [`ARMATURE_PRIOR`] kg·m² (wide: the logs decide wherever the joint accelerates).
    ///
    /// # Errors
    /// [`ConfigError`] for an unstable filter or a bad period.
    pub fn with_armature(
        mut self,
        filter: F,
        dt: f64,
        method: Discretization<f64>,
    ) -> Result<Self, ConfigError> {
        self.armature = Some(unit_observers(filter, dt, method, N)?);
        self.resize();
        Ok(self)
    }

    /// Also looks for an unmodelled payload: the last body's mass, first moment and inertia get
    /// a prior of `mass` kg, `mass` × [`PAYLOAD_REACH`] and `mass` × `PAYLOAD_REACH`² instead
    /// of 10 % of the URDF's, so a tool of a few kg is corrected where the logs see it
    /// ([`InertialCorrection::delta_mass`] of the last body is its estimate).
    pub fn with_payload(mut self, mass: f64) -> Self {
        self.payload = Some(mass).filter(|m| m.is_finite() && *m > 0.0);
        self.scales = self.inertial_scales();
        self
    }

    /// Empty normal equations of the columns the fit now has.
    fn resize(&mut self) {
        self.folds = vec![Normal::zeros(self.columns()); CV_FOLDS];
    }

    fn inertial_scales(&self) -> Vec<f64> {
        (0..N * PER_BODY)
            .map(|c| self.column_scale(c / PER_BODY, c % PER_BODY))
            .collect()
    }

    /// The scale of column k of body i (a unit of the fit; its prior is `PRIOR_SCALE` units).
    fn column_scale(&self, i: usize, k: usize) -> f64 {
        match self.payload {
            Some(m) if i + 1 == N => {
                let base = match k {
                    0 => m,
                    1..=3 => m * PAYLOAD_REACH,
                    _ => m * PAYLOAD_REACH * PAYLOAD_REACH,
                };
                base / PRIOR_SCALE
            }
            _ => scale(k, self.base.joints[i].mass),
        }
    }

    fn columns(&self) -> usize {
        self.gain_column() + self.gain.as_ref().map_or(0, |_| N)
    }

    /// The first ripple column.
    fn ripple_column(&self) -> usize {
        N * PER_BODY
            + self
                .friction
                .as_ref()
                .map_or(0, |_| friction::PER_JOINT * N)
    }

    /// The first armature column.
    fn armature_column(&self) -> usize {
        self.ripple_column() + self.ripple.as_ref().map_or(0, |_| 2 * RIPPLE_HARMONICS * N)
    }

    /// The first gain column.
    fn gain_column(&self) -> usize {
        self.armature_column() + self.armature.as_ref().map_or(0, |_| N)
    }

    /// Call before each log: the unit observers restart.
    pub fn start_log(&mut self) {
        self.restart(ObserverStart::SteadyState);
    }

    /// Call where the monitor's observers restart within a log (after a gap that ends a
    /// segment), with the start they restart with ([`ObserverStart::restart`]): every filter of
    /// the fit restarts alike, and the segment starts a block of its own, as a log does.
    pub fn restart(&mut self, start: ObserverStart) {
        for (_, f) in self.units.iter_mut() {
            f.reset_with(start);
        }
        if let Some(c) = self.friction.as_mut() {
            for f in c.filters.iter_mut() {
                f.reset_with(start);
            }
        }
        if let Some((filters, _)) = self.ripple.as_mut() {
            for f in filters.iter_mut() {
                f.reset_with(start);
            }
        }
        if let Some(filters) = self.armature.as_mut() {
            for f in filters.iter_mut() {
                f.reset_with(start);
            }
        }
        if let Some((g, beyond)) = self.gain.as_mut() {
            g.restart(start);
            beyond.restart(start);
        }
        self.block.0 = self.block_len;
    }

    /// Rows added so far.
    pub fn rows(&self) -> usize {
        self.folds.iter().map(|f| f.rows).sum()
    }
}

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
//! inertia to the fit.

mod excitation;
mod physical;

pub use excitation::{BodyExcitation, Excitation};
use physical::nearest_physical;

use nalgebra::{DMatrix, DVector, Matrix3, SVector, Vector3};
use observer_core::{
    ConfigError, ConvolutionFilter, Discretization, ObserverStart, ObserverTerms, ResidualFilter,
};

use crate::chain::SerialChain;
use crate::data::ChainData;
use crate::inertial::BodyInertia;
use crate::observer_terms::observer_terms;
use crate::ripple::{TorqueRipple, RIPPLE_HARMONICS};
use crate::torque_fit::TorqueFit;

/// Parameters per body.
pub const PER_BODY: usize = 10;

/// Prior standard deviation of each scaled parameter about the URDF's value (10 % of a body's
/// mass, of its mass × 0.1 m, of its mass × 0.01 m²).
pub const PRIOR_SCALE: f64 = 0.1;

/// Prior standard deviation of a friction coefficient (Coulomb, N·m; viscous, N·m·s/rad):
/// wide, so the logs decide (real arms have 5–13 N·m of Coulomb friction).
pub const FRICTION_PRIOR: f64 = 20.0;

/// How far from the last body's origin an unmodelled payload's centre of mass may lie, m: the
/// prior scale of its first moment (× its mass) and of its inertia about the origin (× its
/// mass × this squared), which a tool 0.1–0.2 m out on the flange mostly is.
pub const PAYLOAD_REACH: f64 = 0.2;

/// Prior standard deviation of a joint's rotor inertia, kg·m²: wide (a drive's reflected
/// rotor inertia is 0.1–2 kg·m² on a 5–10 kg payload arm), so the logs decide.
pub const ARMATURE_PRIOR: f64 = 1.0;

/// Prior standard deviation of a joint's constant torque offset, N·m (a current sensor's
/// bias, an asymmetric friction's mean: a few N·m on a real arm).
pub const OFFSET_PRIOR: f64 = 2.0;

/// The prior scale of friction column `kind` (0 Coulomb, 1 viscous, 2 offset).
fn friction_scale(kind: usize) -> f64 {
    if kind == 2 {
        OFFSET_PRIOR
    } else {
        FRICTION_PRIOR
    }
}

/// Scale of a torque-gain column (a unit of the fit is this change of gain).
pub const GAIN_PRIOR: f64 = 1.0;

/// Prior standard deviation of a ripple coefficient, N·m: wide (real drives ripple by up to a
/// few N·m), so the logs decide.
pub const RIPPLE_PRIOR: f64 = 2.0;

/// A joint's ripple harmonic is kept when its amplitude is at least this many of its posterior
/// standard deviations (else it is noise the fit followed, and the joint gets none).
pub const RIPPLE_EVIDENCE: f64 = 5.0;

/// A joint's logged torque must correlate this well with the model's for its gain to be
/// identified (below it the gain stays 1: the joint's torques say too little).
pub const MIN_GAIN_CORRELATION: f64 = 0.9;

/// The compensation's Coulomb term for a unit coefficient: its smoothed sign of q̇ (the one
/// [`SmoothStribeck`](crate::friction::SmoothStribeck) applies).
fn unit_coulomb(qd: f64, epsilon: f64) -> f64 {
    use observer_core::JointFriction as _;
    let mut joints = [crate::friction::StribeckParams::zero(); 1];
    joints[0].coulomb = 1.0;
    crate::friction::SmoothStribeck { joints, epsilon }.friction(&SVector::<f64, 1>::new(qd))[0]
}

/// The symmetric unit matrices E_ab of the inertia units, in the order xx yy zz xy xz yz.
const INERTIA_UNITS: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];

/// One body's parameters in the linear basis.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Basis {
    m: f64,
    h: Vector3<f64>,
    io: Matrix3<f64>,
}

fn parallel_axis(m: f64, c: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m
}

/// The unit model k of a body (k < 10) as struct parameters (mass, com, inertia about com):
/// the models the observers of the regressor run. Unit k = 1..3 is a point mass at e_k, so it
/// moves the mass and the inertia about the origin as well as the first moment; [`pure_columns`]
/// combines the units into the basis directions of [`direction`].
fn unit(k: usize) -> (f64, Vector3<f64>, Matrix3<f64>) {
    match k {
        0 => (1.0, Vector3::zeros(), Matrix3::zeros()),
        1..=3 => {
            let mut c = Vector3::zeros();
            c[k - 1] = 1.0;
            (1.0, c, Matrix3::zeros())
        }
        _ => {
            let (a, b) = INERTIA_UNITS[k - 4];
            let mut e = Matrix3::zeros();
            e[(a, b)] = 1.0;
            e[(b, a)] = 1.0;
            (0.0, Vector3::zeros(), e)
        }
    }
}

/// Column k of a body's fit as a direction of the basis θ_b = (m, h, I_o): each parameter on
/// its own. A point mass as the first-moment column would tie a shift of the centre of mass to
/// a change of mass and to an inertia of 1 kg·m² per kg·m, which the inertia's prior then
/// fights: the 2.54 kg tool of the reallike `payload_fast` session was fitted as 3.08 kg with
/// 0.32 kg·m² about its centre (true 0.03), and raised false contacts at fast motions.
fn direction(k: usize) -> Basis {
    let mut d = Basis {
        m: 0.0,
        h: Vector3::zeros(),
        io: Matrix3::zeros(),
    };
    match k {
        0 => d.m = 1.0,
        1..=3 => d.h[k - 1] = 1.0,
        _ => d.io = unit(k).2,
    }
    d
}

/// The observer outputs of a body's ten unit models, one row, turned into the basis
/// directions of [`direction`] in place: the point mass at e_k is the pure first moment plus
/// a unit mass plus the inertia E_bb + E_cc (b, c the other two axes), so those are taken off.
fn pure_columns(raw: &mut [f64]) {
    let (m, inertia) = (raw[0], [raw[4], raw[5], raw[6]]);
    for k in 1..=3 {
        let others: f64 = (0..3).filter(|a| *a != k - 1).map(|a| inertia[a]).sum();
        raw[k] -= m + others;
    }
}

fn scale(k: usize, mass: f64) -> f64 {
    let m = mass.max(1e-3);
    match k {
        0 => m,
        1..=3 => m * 0.1,
        _ => m * 0.01,
    }
}

/// A corrected body up to this multiple of its URDF mass is taken as the URDF's body when its
/// fitted inertia is not physical (see [`InertialFit::solve`]); beyond it, as the body plus a
/// payload.
const SAME_BODY_MASS_RATIO: f64 = 1.5;

/// `count` observers of the filter discretized as the monitor's (model terms by `method`, the
/// torque held), started in the steady state: the units of a fit.
///
/// # Errors
/// [`ConfigError`] for an unstable filter or a bad period.
pub fn unit_observers<F: ConvolutionFilter<f64, O> + Copy, const O: usize, const N: usize>(
    filter: F,
    dt: f64,
    method: Discretization<f64>,
    count: usize,
) -> Result<Vec<ResidualFilter<f64, F, O, N>>, ConfigError> {
    (0..count)
        .map(|_| {
            ResidualFilter::new(
                filter,
                dt,
                method,
                Discretization::ZeroOrderHold,
                ObserverStart::SteadyState,
            )
        })
        .collect()
}

/// The change of one joint's friction compensation that a fit asks for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionDelta {
    /// Of the Coulomb level F_c, N·m.
    pub coulomb: f64,
    /// Of the viscous coefficient F_v, N·m·s/rad.
    pub viscous: f64,
    /// Of the constant offset F_o, N·m.
    pub offset: f64,
}

/// Friction columns per joint: Coulomb, viscous, offset.
const FRICTION_COLUMNS: usize = 3;

/// Accumulates the normal equations of the fit, sample by sample.
#[derive(Clone, Debug)]
pub struct InertialFit<F, const O: usize, const N: usize> {
    base: SerialChain<f64, N>,
    units: Vec<(SerialChain<f64, N>, ResidualFilter<f64, F, O, N>)>,
    /// With friction identification: per joint, the unit Coulomb and viscous observers, and
    /// the compensation's sign smoothing ε.
    friction: Option<(Vec<ResidualFilter<f64, F, O, N>>, f64)>,
    /// With ripple identification: the unit observers of the four harmonics of each joint
    /// (sin θ, cos θ, sin 2θ, cos 2θ, θ the motor angle), and the gears.
    ripple: Option<(Vec<ResidualFilter<f64, F, O, N>>, TorqueRipple<N>)>,
    /// With armature identification: per joint, the unit observer of a rotor inertia (a
    /// momentum q̇_j on its own joint).
    armature: Option<Vec<ResidualFilter<f64, F, O, N>>>,
    /// With torque-gain identification: the logged torque against the model's, at no delay.
    gain: Option<TorqueFit<F, O, N>>,
    /// Prior scale of the last body's mass, kg, when a payload is looked for (else its own).
    payload: Option<f64>,
    /// The scale of each inertial column (see `column_scale`), kept for the per-sample loop.
    scales: Vec<f64>,
    data: ChainData<f64, N>,
    ata: DMatrix<f64>,
    atb: DVector<f64>,
    rows: usize,
    sum_sq: f64,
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
    /// Which parameters the logs determined and which stayed at the prior.
    pub excitation: Option<Excitation<N>>,
    /// With ripple identification, the ripple the logs show (harmonics without evidence
    /// zero), to add to the model's.
    pub ripple: Option<TorqueRipple<N>>,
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
            ata: DMatrix::zeros(p, p),
            atb: DVector::zeros(p),
            rows: 0,
            sum_sq: 0.0,
        };
        fit.scales = fit.inertial_scales();
        Ok(fit)
    }

    /// Also identifies each joint's Coulomb and viscous friction and a constant offset, jointly
    /// with the inertial parameters, from ordinary motion (no sweeps): three more columns per
    /// joint, the observer's response to the compensation's own smoothed sign (scale `epsilon`,
    /// rad/s), to q̇ and to a unit torque. The first two have a weak prior ([`FRICTION_PRIOR`]
    /// N·m per unit), since a URDF says nothing of friction; the offset a narrower one
    /// ([`OFFSET_PRIOR`]), since a joint that moves one way only in the logs cannot tell it
    /// from its Coulomb level, and the Coulomb level is what the other direction needs.
    ///
    /// # Errors
    /// [`ConfigError`] for an unstable filter, a bad period or `epsilon` ≤ 0.
    pub fn with_friction(
        mut self,
        filter: F,
        dt: f64,
        method: Discretization<f64>,
        epsilon: f64,
    ) -> Result<Self, ConfigError> {
        if !(epsilon.is_finite() && epsilon > 0.0) {
            return Err(ConfigError::OutOfRange {
                field: "friction.epsilon",
                value: epsilon,
                expected: "a finite velocity > 0 (rad/s)",
            });
        }
        let filters = unit_observers(filter, dt, method, FRICTION_COLUMNS * N)?;
        let p = self.columns() + FRICTION_COLUMNS * N;
        self.ata = DMatrix::zeros(p, p);
        self.atb = DVector::zeros(p);
        self.friction = Some((filters, epsilon));
        Ok(self)
    }

    /// Also identifies a gain κ_j per joint of the logged torque (a wrong or sign-flipped
    /// current constant): the logged torque, filtered as the observer does, against the
    /// torque the URDF model explains. The URDF's masses fix the scale; the other parameters
    /// are then fitted on the corrected torques.
    ///
    /// # Errors
    /// [`ConfigError`] for an unstable filter or a bad period.
    pub fn with_torque_gain(
        mut self,
        filter: F,
        dt: f64,
        method: Discretization<f64>,
    ) -> Result<Self, ConfigError> {
        self.gain = Some(TorqueFit::new(filter, dt, method, 0.0)?);
        let p = self.columns();
        self.ata = DMatrix::zeros(p, p);
        self.atb = DVector::zeros(p);
        Ok(self)
    }

    /// Also identifies each joint's torque ripple at once and twice per motor revolution
    /// ([`crate::ripple`], gears `gear_ratio`), jointly with the rest: four more columns per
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
        let p = self.columns();
        self.ata = DMatrix::zeros(p, p);
        self.atb = DVector::zeros(p);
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
        let p = self.columns();
        self.ata = DMatrix::zeros(p, p);
        self.atb = DVector::zeros(p);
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
        N * PER_BODY + self.friction.as_ref().map_or(0, |_| FRICTION_COLUMNS * N)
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
        for (_, f) in self.units.iter_mut() {
            f.reset();
        }
        if let Some((filters, _)) = self.friction.as_mut() {
            for f in filters.iter_mut() {
                f.reset();
            }
        }
        if let Some((filters, _)) = self.ripple.as_mut() {
            for f in filters.iter_mut() {
                f.reset();
            }
        }
        if let Some(filters) = self.armature.as_mut() {
            for f in filters.iter_mut() {
                f.reset();
            }
        }
        if let Some(g) = self.gain.as_mut() {
            g.start_log();
        }
    }

    /// One sample: q, q̇, the logged torque τ, the monitor's residual r of the same sample,
    /// and which joints' rows to use. Every sample of a log must be given (the unit observers
    /// filter in time).
    pub fn add(
        &mut self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
        r: &SVector<f64, N>,
        use_row: &[bool; N],
    ) {
        if !q.iter().chain(qd.iter()).all(|v| v.is_finite()) {
            return;
        }
        let zero = SVector::<f64, N>::zeros();
        let p = self.columns();
        let mut y = DMatrix::zeros(N, p);
        for (col, (m, f)) in self.units.iter_mut().enumerate() {
            let terms: ObserverTerms<f64, N> = observer_terms(m, &mut self.data, q, qd);
            let out = f.step(&terms, &zero, &zero);
            for row in 0..N {
                y[(row, col)] = out[row];
            }
        }
        let mut body = [0.0; PER_BODY];
        for row in 0..N {
            for i in 0..N {
                let first = i * PER_BODY;
                for (k, v) in body.iter_mut().enumerate() {
                    *v = y[(row, first + k)];
                }
                pure_columns(&mut body);
                for (k, v) in body.iter().enumerate() {
                    y[(row, first + k)] = v * self.scales[first + k];
                }
            }
        }
        if let Some((filters, epsilon)) = self.friction.as_mut() {
            let none = ObserverTerms {
                momentum: zero,
                coriolis_transpose: zero,
                gravity: zero,
            };
            for (k, f) in filters.iter_mut().enumerate() {
                let (joint, kind) = (k / FRICTION_COLUMNS, k % FRICTION_COLUMNS);
                let mut unit = zero;
                unit[joint] = match kind {
                    0 => unit_coulomb(qd[joint], *epsilon),
                    1 => qd[joint],
                    _ => 1.0,
                };
                let out = f.step(&none, &unit, &zero);
                let col = N * PER_BODY + k;
                for row in 0..N {
                    y[(row, col)] = out[row] * friction_scale(kind) / PRIOR_SCALE;
                }
            }
        }
        let first_ripple = self.ripple_column();
        if let Some((filters, gears)) = self.ripple.as_mut() {
            let none = ObserverTerms {
                momentum: zero,
                coriolis_transpose: zero,
                gravity: zero,
            };
            let per = 2 * RIPPLE_HARMONICS;
            for j in 0..N {
                let h = gears.harmonics(j, q[j]);
                for (k, value) in h.iter().enumerate() {
                    let mut unit = zero;
                    unit[j] = *value;
                    let out = filters[per * j + k].step(&none, &unit, &zero);
                    let col = first_ripple + per * j + k;
                    for row in 0..N {
                        y[(row, col)] = out[row] * RIPPLE_PRIOR / PRIOR_SCALE;
                    }
                }
            }
        }
        let first_armature = self.armature_column();
        if let Some(filters) = self.armature.as_mut() {
            for (j, f) in filters.iter_mut().enumerate() {
                let mut momentum = zero;
                momentum[j] = qd[j];
                let unit = ObserverTerms {
                    momentum,
                    coriolis_transpose: zero,
                    gravity: zero,
                };
                let out = f.step(&unit, &zero, &zero);
                for row in 0..N {
                    y[(row, first_armature + j)] = out[row] * ARMATURE_PRIOR / PRIOR_SCALE;
                }
            }
        }
        let first_gain = self.gain_column();
        if let Some(g) = self.gain.as_mut() {
            // The observer of the logged torque alone gives −f*τ_j on its joint's row.
            let t = g.add(tau, r, use_row);
            for j in 0..N {
                y[(j, first_gain + j)] = -t[j] * GAIN_PRIOR / PRIOR_SCALE;
            }
        }
        if !r.iter().all(|v| v.is_finite()) {
            return;
        }
        for row in 0..N {
            if !use_row[row] {
                continue;
            }
            let yr = y.row(row);
            self.ata += yr.transpose() * yr;
            self.atb -= yr.transpose() * r[row];
            self.rows += 1;
            self.sum_sq += r[row] * r[row];
        }
    }

    /// Rows added so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Solves the regularized fit (see the module documentation) and builds the corrected
    /// model; `None` without data.
    pub fn solve(&self) -> Option<InertialCorrection<N>> {
        if self.rows == 0 {
            return None;
        }
        let p = self.columns();
        let g0 = self.gain_column();
        // The torque gains first, on the URDF model as it is: the logged torque against the
        // torque the model explains, joint by joint. Fitted jointly with the masses they would
        // trade against them (a scale error of both is invisible); with the URDF holding the
        // scale, a wrong constant or sign shows as a gain. The other parameters are then fitted
        // on the corrected torques.
        let (a, b, sum_sq, gains) = match &self.gain {
            Some(g) => {
                let sums = g.sums_at_no_delay();
                let agg = self.ata.view((g0, g0), (N, N)).into_owned();
                let bg = self.atb.rows(g0, N).into_owned();
                // κ_j from the logged torque regressed on the model's (t ≈ m/κ): the model's
                // torque is a function of q and q̇, nearly free of the torque's noise, which as a
                // regressor would bias the gain toward 0 on a joint of small torques. A joint
                // whose torques do not follow the model's (|correlation| < MIN_GAIN_CORRELATION)
                // keeps κ = 1.
                let xg = DVector::from_iterator(
                    N,
                    (0..N).map(|j| {
                        let [mt, mm, tt] = sums[j];
                        let rho = mt / (mm * tt).sqrt();
                        let kappa = mm / mt;
                        if rho.is_finite() && rho.abs() >= MIN_GAIN_CORRELATION && kappa.is_finite()
                        {
                            (kappa - 1.0) * PRIOR_SCALE / GAIN_PRIOR
                        } else {
                            0.0
                        }
                    }),
                );
                let aog = self.ata.view((0, g0), (g0, N)).into_owned();
                let bo = self.atb.rows(0, g0) - &aog * &xg;
                let left = self.sum_sq - 2.0 * xg.dot(&bg) + (xg.transpose() * &agg * &xg)[0];
                let aoo = self.ata.view((0, 0), (g0, g0)).into_owned();
                (aoo, bo, left, Some(xg))
            }
            None => (self.ata.clone(), self.atb.clone(), self.sum_sq, None),
        };
        let po = a.nrows();
        let ridge = |lambda: f64| {
            let reg = &a + DMatrix::identity(po, po) * lambda;
            let x = reg.cholesky()?.solve(&b);
            let after = sum_sq - 2.0 * x.dot(&b) + (x.transpose() * &a * &x)[0];
            Some((x, after.max(0.0)))
        };
        // First pass, barely regularized: what the model leaves unexplained is the noise level.
        let mean_diag = a.trace() / po.max(1) as f64;
        let (_, after0) = ridge(1e-4 * mean_diag.max(1e-12))?;
        let noise = (after0 / self.rows as f64).max(1e-12);
        let lambda = noise / (self.independent * PRIOR_SCALE * PRIOR_SCALE);
        let (xo, after) = ridge(lambda)?;
        let excitation = excitation::excitation::<N>(&a, lambda);
        // A ripple harmonic is kept where the logs show it: its amplitude against its
        // posterior standard deviation √(σ²/independent · [(A + λI)⁻¹]_kk).
        let ripple = self.ripple.as_ref().and_then(|(_, gears)| {
            let inv = (&a + DMatrix::identity(po, po) * lambda)
                .cholesky()?
                .inverse();
            let r0 = self.ripple_column();
            let unit = RIPPLE_PRIOR / PRIOR_SCALE;
            let mut r = *gears;
            let per = 2 * RIPPLE_HARMONICS;
            for j in 0..N {
                for h in 0..RIPPLE_HARMONICS {
                    let (ks, kc) = (r0 + per * j + 2 * h, r0 + per * j + 2 * h + 1);
                    let (s, c) = (xo[ks] * unit, xo[kc] * unit);
                    let sd = |k: usize| (noise / self.independent * inv[(k, k)]).sqrt() * unit;
                    let shown = s.hypot(c) >= RIPPLE_EVIDENCE * sd(ks).max(sd(kc));
                    let (s, c) = if shown { (s, c) } else { (0.0, 0.0) };
                    if h == 0 {
                        (r.sin1[j], r.cos1[j]) = (s, c);
                    } else {
                        (r.sin2[j], r.cos2[j]) = (s, c);
                    }
                }
            }
            Some(r)
        });
        let mut x = DVector::zeros(p);
        x.rows_mut(0, po).copy_from(&xo);
        if let Some(xg) = &gains {
            x.rows_mut(g0, N).copy_from(xg);
        }
        let mut model = self.base;
        let mut delta_mass = [0.0; N];
        let mut kept_urdf = [false; N];
        for i in 0..N {
            let j = &self.base.joints[i];
            let mut d = Basis {
                m: 0.0,
                h: Vector3::zeros(),
                io: Matrix3::zeros(),
            };
            for k in 0..PER_BODY {
                let b = direction(k);
                let w = x[i * PER_BODY + k] * self.column_scale(i, k);
                d.m += w * b.m;
                d.h += b.h * w;
                d.io += b.io * w;
            }
            let m1 = j.mass + d.m;
            let h1 = j.com * j.mass + d.h;
            let io1 = j.inertia + parallel_axis(j.mass, &j.com) + d.io;
            if !(m1 > 0.5 * j.mass) {
                kept_urdf[i] = true;
                continue;
            }
            let c1 = h1 / m1;
            let mut icom = io1 - parallel_axis(m1, &c1);
            // The one test of a physical body, the one `detector.toml`'s `[model]` is read with
            // (positive definite, triangle inequality): a correction that fails it is not kept.
            let physical = |m: &Matrix3<f64>| BodyInertia::new(m1, c1, m).validate(i + 1).is_ok();
            if !physical(&icom) {
                // The rotational part is the least observable; the fitted mass and centre of
                // mass are kept either way. A body near its URDF mass is the URDF's body: its
                // inertia, scaled with the mass, is the prior's best guess. A body that gained
                // a tool is another body, of which the URDF's inertia says nothing: the nearest
                // physical inertia to the fit is.
                let scaled = j.inertia * (m1 / j.mass);
                let nearest = nearest_physical(&icom);
                let same_body = m1 <= SAME_BODY_MASS_RATIO * j.mass;
                let (first, second) = if same_body {
                    (scaled, nearest)
                } else {
                    (nearest, scaled)
                };
                icom = if physical(&first) { first } else { second };
                if !physical(&icom) || !c1.iter().all(|v| v.is_finite()) {
                    kept_urdf[i] = true;
                    continue;
                }
            }
            let b = &mut model.joints[i];
            b.mass = m1;
            b.com = c1;
            b.inertia = icom;
            delta_mass[i] = d.m;
        }
        let a0 = self.armature_column();
        let armature = self.armature.as_ref().map(|_| {
            core::array::from_fn(|j| {
                // A rotor inertia is ≥ 0: a negative fit is noise on a joint that barely
                // accelerated.
                let a = self.base.joints[j].armature + x[a0 + j] * ARMATURE_PRIOR / PRIOR_SCALE;
                a.max(0.0)
            })
        });
        if let Some(a) = &armature {
            for (j, a) in model.joints.iter_mut().zip(a) {
                j.armature = *a;
            }
        }
        let friction_delta = self.friction.as_ref().map(|_| {
            core::array::from_fn(|j| {
                let at = |k: usize| {
                    x[N * PER_BODY + FRICTION_COLUMNS * j + k] * friction_scale(k) / PRIOR_SCALE
                };
                FrictionDelta {
                    coulomb: at(0),
                    viscous: at(1),
                    offset: at(2),
                }
            })
        });
        let torque_gain = self
            .gain
            .as_ref()
            .map(|_| core::array::from_fn(|j| 1.0 + x[g0 + j] * GAIN_PRIOR / PRIOR_SCALE));
        Some(InertialCorrection {
            model,
            delta_mass,
            kept_urdf,
            friction_delta,
            armature,
            torque_gain,
            rms_before: (self.sum_sq / self.rows as f64).sqrt(),
            rms_after: (after / self.rows as f64).sqrt(),
            rows: self.rows,
            excitation,
            ripple,
        })
    }
}

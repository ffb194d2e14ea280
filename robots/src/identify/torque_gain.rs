//! A joint's torque-channel gain and sign where friction is large (issue: real arms' logs).
//!
//! A wrong current constant scales everything the channel carries: τ_log = g·(τ_model + F(q̇)).
//! Regressed on the model's torque alone, the slope is g only where the model's torque is most
//! of the logged one; on a joint with 5–13 N·m of Coulomb friction and 1–2 N·m of gravity (a
//! real arm's wrist), the correlation is too low to say anything, and a flipped sign or a 60 %
//! gain there went unseen. So each joint's logged torque (filtered as the observer filters it)
//! is regressed on the model's torque *and* the joint's own friction columns (smoothed sign,
//! velocity, a constant), all filtered alike:
//!
//! t_j ≈ g_j·m_j + a_j·f*sgn(q̇_j) + b_j·f*q̇_j + c_j.
//!
//! g_j is the gain beyond friction, and its evidence is the *partial* correlation of t_j with
//! m_j once the friction is taken out. The friction coefficients carry the gain too (a_j = g_j·F_c,
//! b_j = g_j·F_v), and friction always opposes the motion, so where they are clearly negative the
//! channel's sign is flipped, whatever the model's torque says: on a wrist whose gravity is too
//! small to fix the gain, the sign still shows.

use nalgebra::{Matrix4, SVector, Vector4};
use observer_core::{
    ConfigError, ConvolutionFilter, Discretization, ObserverStart, ObserverTerms, ResidualFilter,
};

use crate::identify::friction_columns::unit as friction_unit;
use crate::identify::unit_observers::unit_observers;

/// A gain is identified where the partial correlation of the logged torque with the model's,
/// friction taken out, reaches this (as [`crate::identify::inertial::MIN_GAIN_CORRELATION`] for the
/// plain correlation).
pub const MIN_PARTIAL_CORRELATION: f64 = 0.9;

/// A friction coefficient this many standard deviations below zero says the sign is flipped.
pub const SIGN_EVIDENCE: f64 = 5.0;

/// ... and only if the friction it implies at the joint's RMS speed pushes with the motion by
/// at least this much, N·m: an arm without friction leaves coefficients of a few hundredths
/// that the model's own errors fake, at several standard deviations (the reallike
/// `payload_fast` wrist at 100 Hz: −0.07 N·m at 6 σ, from its unmodelled tool), while a flipped
/// drive's friction is N·m (−5 N·m on a flipped wrist with 3.5 N·m of Coulomb friction).
pub const MIN_FLIPPED_FRICTION: f64 = 0.5;

/// Columns per joint: the model's torque, Coulomb (smoothed sign), viscous, offset.
const COLUMNS: usize = 4;

/// What one joint's logged torque says of its channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointGain {
    /// g: the logged torque ≈ g × the model's beyond friction (1: right; −1: flipped).
    pub slope: f64,
    /// The partial correlation of the logged torque with the model's, friction taken out.
    pub partial_correlation: f64,
    /// The Coulomb level and viscous coefficient as the channel carries them (g·F_c, g·F_v).
    pub friction: [f64; 2],
    /// Those two in their standard deviations.
    pub friction_evidence: [f64; 2],
    /// The friction they imply at the joint's RMS speed over the rows used, N·m (negative:
    /// pushing with the motion).
    pub friction_at_rms_speed: f64,
    /// Rows used.
    pub rows: usize,
}

impl JointGain {
    /// Is the slope itself established (the model's torque explains the logged torque beyond
    /// friction)?
    pub fn slope_identified(&self) -> bool {
        self.slope.is_finite()
            && self.slope != 0.0
            && self.partial_correlation >= MIN_PARTIAL_CORRELATION
    }

    /// Does the friction the channel carries say its sign is flipped: one coefficient at least
    /// [`SIGN_EVIDENCE`] standard deviations below zero, neither clearly above it, and the
    /// friction they imply pushing with the motion by [`MIN_FLIPPED_FRICTION`] or more?
    pub fn friction_says_flipped(&self) -> bool {
        let [c, v] = self.friction_evidence;
        c.is_finite()
            && v.is_finite()
            && c.min(v) <= -SIGN_EVIDENCE
            && c.max(v) < SIGN_EVIDENCE
            && self.friction_at_rms_speed <= -MIN_FLIPPED_FRICTION
    }

    /// The factor κ that corrects the logged torque (τ = κ·τ_log): 1/g where the slope is
    /// established; −1 where only the friction shows the sign flipped (the magnitude is then
    /// not known from these logs); 1 otherwise.
    pub fn correction(&self) -> f64 {
        if self.slope_identified() {
            1.0 / self.slope
        } else if self.friction_says_flipped() {
            -1.0
        } else {
            1.0
        }
    }
}

/// The accumulator: per joint, the Gram matrix of its columns and the logged torque.
#[derive(Clone, Debug)]
pub struct GainFit<F, const O: usize, const N: usize> {
    /// Per joint, its friction columns' unit observers (Coulomb, viscous, offset).
    filters: Vec<ResidualFilter<f64, F, O, N>>,
    epsilon: SVector<f64, N>,
    /// Share of samples independent after the observer's filter (ω_f·dt/2).
    independent: f64,
    xx: [Matrix4<f64>; N],
    xt: [Vector4<f64>; N],
    tt: [f64; N],
    /// Σ q̇² over the rows used.
    speed_squares: [f64; N],
    rows: [usize; N],
}

impl<F: ConvolutionFilter<f64, O> + Copy, const O: usize, const N: usize> GainFit<F, O, N> {
    /// An empty fit with the observer's filter, period and discretization; `epsilon` is the
    /// friction compensation's sign smoothing of each joint, rad/s.
    ///
    /// # Errors
    /// [`ConfigError`] for an unstable filter, a bad period or smoothing.
    pub fn new(
        filter: F,
        dt: f64,
        method: Discretization<f64>,
        epsilon: SVector<f64, N>,
    ) -> Result<Self, ConfigError> {
        if let Some(i) = epsilon.iter().position(|e| !(e.is_finite() && *e > 0.0)) {
            return Err(ConfigError::JointOutOfRange {
                field: "epsilon",
                joint: i + 1,
                value: epsilon[i],
                expected: "a sign smoothing > 0 (rad/s)",
            });
        }
        let den = filter.denominator();
        let bandwidth = if O == 0 {
            1.0 / dt
        } else {
            den[O - 1].abs().powf(1.0 / O as f64)
        };
        Ok(Self {
            filters: unit_observers(filter, dt, method, 3 * N)?,
            epsilon,
            independent: (bandwidth * dt / 2.0).clamp(1e-6, 1.0),
            xx: [Matrix4::zeros(); N],
            xt: [Vector4::zeros(); N],
            tt: [0.0; N],
            speed_squares: [0.0; N],
            rows: [0; N],
        })
    }

    /// Call before each log.
    pub fn start_log(&mut self) {
        self.restart(ObserverStart::SteadyState);
    }

    /// Call where the monitor's observers restart within a log (after a gap), with their start
    /// ([`ObserverStart::restart`]).
    pub fn restart(&mut self, start: ObserverStart) {
        for f in self.filters.iter_mut() {
            f.reset_with(start);
        }
    }

    /// One sample: the model's torque `m` and the logged torque `t`, both filtered as the
    /// observer filters them, the velocities, and the joints whose rows count. Every sample
    /// must be given (the friction columns filter in time).
    pub fn add(
        &mut self,
        m: &SVector<f64, N>,
        t: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        use_row: &[bool; N],
    ) {
        let zero = SVector::<f64, N>::zeros();
        let none = ObserverTerms {
            momentum: zero,
            coriolis_transpose: zero,
            gravity: zero,
        };
        let mut columns = [[0.0; 3]; N];
        for (k, f) in self.filters.iter_mut().enumerate() {
            let (joint, kind) = (k / 3, k % 3);
            let v = if qd[joint].is_finite() {
                qd[joint]
            } else {
                0.0
            };
            let mut unit = zero;
            unit[joint] = friction_unit(kind, v, self.epsilon[joint]);
            // The observer of a friction alone gives +f*F: the torque the drive adds for it.
            columns[joint][kind] = f.step(&none, &unit, &zero)[joint];
        }
        for j in 0..N {
            if !(use_row[j] && m[j].is_finite() && t[j].is_finite()) {
                continue;
            }
            let x = Vector4::new(m[j], columns[j][0], columns[j][1], columns[j][2]);
            self.xx[j] += x * x.transpose();
            self.xt[j] += x * t[j];
            self.tt[j] += t[j] * t[j];
            if qd[j].is_finite() {
                self.speed_squares[j] += qd[j] * qd[j];
            }
            self.rows[j] += 1;
        }
    }

    /// The fit per joint (NaN where a joint has too few rows to solve).
    pub fn finish(&self) -> [JointGain; N] {
        core::array::from_fn(|j| self.joint(j))
    }

    fn joint(&self, j: usize) -> JointGain {
        let nan = JointGain {
            slope: f64::NAN,
            partial_correlation: f64::NAN,
            friction: [f64::NAN; 2],
            friction_evidence: [f64::NAN; 2],
            friction_at_rms_speed: f64::NAN,
            rows: self.rows[j],
        };
        let (a, b, n) = (self.xx[j], self.xt[j], self.rows[j]);
        if n <= COLUMNS {
            return nan;
        }
        // A joint that barely moves has near-empty friction columns: a ridge of 1e-9 of the
        // diagonal keeps the solves defined without moving a coefficient the logs determine.
        let mut a = a;
        for k in 0..COLUMNS {
            a[(k, k)] += 1e-9 * a[(k, k)].max(f64::MIN_POSITIVE);
        }
        let Some(inv) = a.try_inverse() else {
            return nan;
        };
        let x = inv * b;
        let rss_full = (self.tt[j] - x.dot(&b)).max(0.0);
        // Without the model's column: friction alone.
        let a3 = a.fixed_view::<3, 3>(1, 1).into_owned();
        let b3 = b.fixed_rows::<3>(1).into_owned();
        let rss_friction = match a3.try_inverse() {
            Some(i3) => (self.tt[j] - (i3 * b3).dot(&b3)).max(0.0),
            None => self.tt[j],
        };
        let partial = if rss_friction > 0.0 {
            (1.0 - rss_full / rss_friction).max(0.0).sqrt()
        } else {
            f64::NAN
        };
        // Standard deviations with the residual's variance per independent sample.
        let sigma2 = rss_full / (n - COLUMNS) as f64 / self.independent;
        let sd = |k: usize| (sigma2 * inv[(k, k)]).sqrt();
        JointGain {
            slope: x[0],
            partial_correlation: partial,
            friction: [x[1], x[2]],
            friction_evidence: [x[1] / sd(1), x[2] / sd(2)],
            friction_at_rms_speed: x[1] + x[2] * (self.speed_squares[j] / n as f64).sqrt(),
            rows: n,
        }
    }
}

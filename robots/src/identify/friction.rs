//! Friction identification from constant-velocity sweeps (paper Sect. 4.2, Eq. 37–41).
//!
//! At constant velocity the arm does not accelerate, so the joint's motor torque balances
//! gravity and friction: τ = G(q) + τ_f(q̇) (Eq. 38). A forward pass at +v and a backward pass at
//! −v over the same positions see the same gravity and opposite friction, so half the difference
//! of their mean torques is the friction at v (Eq. 40), with no model of the arm needed. The
//! levels are then fitted by linear least squares with Coulomb + viscous friction
//! τ_f(v) = F_c + F_v·v (Eq. 41 with the Stribeck term dropped).
//!
//! The constant-velocity phases are found from the logged q̇ alone: a *run* is a stretch in
//! which the joint moves (|q̇| above `min_speed`) in one direction; its *plateau* is the longest
//! stretch whose velocity stays within `tolerance` of the run's median speed. Standstill samples
//! never enter: at rest the joint sticks and static friction takes any value up to its
//! breakaway torque, which says nothing about F(q̇). Passes are paired when consecutive plateaus
//! have opposite signs and speeds within 15 %, and each pair is cut to the positions both cover.

/// Settings of [`identify_coulomb_viscous`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepOptions {
    /// A joint slower than this is at rest, rad/s.
    pub min_speed: f64,
    /// Relative velocity band of a plateau around its median.
    pub relative_tolerance: f64,
    /// Absolute velocity band added to the relative one (covers velocity noise), rad/s.
    pub absolute_tolerance: f64,
    /// A plateau shorter than this is ignored, s.
    pub min_duration: f64,
}

impl Default for SweepOptions {
    fn default() -> Self {
        Self {
            min_speed: 5e-3,
            relative_tolerance: 0.03,
            absolute_tolerance: 1e-3,
            min_duration: 0.1,
        }
    }
}

/// One velocity level measured by Eq. 40.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionLevel {
    /// Mean speed of the two passes, rad/s (> 0).
    pub velocity: f64,
    /// Friction at that speed, N·m (half the forward − backward torque difference).
    pub friction: f64,
    /// Samples used in the forward and backward passes.
    pub samples: (usize, usize),
}

/// Coulomb + viscous friction of one joint, fitted to the levels.
#[derive(Clone, Debug, PartialEq)]
pub struct CoulombViscousFit {
    /// F_c, N·m.
    pub coulomb: f64,
    /// F_v, N·m·s/rad.
    pub viscous: f64,
    /// Root-mean-square residual of the fit over the levels, N·m.
    pub rms_residual: f64,
    /// The measured levels.
    pub levels: Vec<FrictionLevel>,
}

/// Why a sweep could not be analysed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The three series have different lengths.
    #[error("q ({q}), q̇ ({qd}) and τ ({tau}) have different lengths")]
    Lengths {
        /// Length of q.
        q: usize,
        /// Length of q̇.
        qd: usize,
        /// Length of τ.
        tau: usize,
    },
    /// Fewer than two velocity levels were found.
    #[error("found {found} forward/backward pairs of constant-velocity passes; need at least 2 velocity levels")]
    TooFewLevels {
        /// Levels found.
        found: usize,
    },
}

#[derive(Clone, Copy, Debug)]
struct Plateau {
    start: usize,
    end: usize,
    velocity: f64,
}

fn plateaus(qd: &[f64], dt: f64, o: &SweepOptions) -> Vec<Plateau> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < qd.len() {
        if qd[k].abs() <= o.min_speed {
            k += 1;
            continue;
        }
        let sign = qd[k].signum();
        let start = k;
        while k < qd.len() && qd[k].abs() > o.min_speed && qd[k].signum() == sign {
            k += 1;
        }
        let run = &qd[start..k];
        let peak = run.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut fast: Vec<f64> = run
            .iter()
            .copied()
            .filter(|v| v.abs() >= 0.5 * peak)
            .collect();
        if fast.is_empty() {
            continue;
        }
        fast.sort_by(|a, b| a.total_cmp(b));
        let median = fast[fast.len() / 2];
        let tol = o.relative_tolerance * median.abs() + o.absolute_tolerance;
        let (mut best, mut cur) = ((0usize, 0usize), None::<usize>);
        for (i, v) in run.iter().enumerate() {
            if (v - median).abs() <= tol {
                let s = *cur.get_or_insert(i);
                if i + 1 - s > best.1 - best.0 {
                    best = (s, i + 1);
                }
            } else {
                cur = None;
            }
        }
        // The ends of a plateau still carry a little of the ramps' acceleration, whose inertial
        // torque has the same sign in the two passes' decelerations and would not cancel in
        // Eq. 40: drop a tenth of the plateau at each end.
        let trim = (best.1 - best.0) / 10;
        let best = (best.0 + trim, best.1 - trim);
        if (best.1 - best.0) as f64 * dt >= o.min_duration {
            let slice = &run[best.0..best.1];
            out.push(Plateau {
                start: start + best.0,
                end: start + best.1,
                velocity: slice.iter().sum::<f64>() / slice.len() as f64,
            });
        }
    }
    out
}

/// Mean torque over the samples of `p` whose position lies in [lo, hi].
fn mean_in(q: &[f64], tau: &[f64], p: &Plateau, lo: f64, hi: f64) -> (f64, usize) {
    let (mut sum, mut n) = (0.0, 0usize);
    for k in p.start..p.end {
        if q[k] >= lo && q[k] <= hi {
            sum += tau[k];
            n += 1;
        }
    }
    (if n > 0 { sum / n as f64 } else { f64::NAN }, n)
}

/// The Eq. 40 levels of one joint's sweep (its q, q̇ and motor torque series at period `dt`).
///
/// # Errors
/// [`SweepError::Lengths`] if the series differ in length.
pub fn friction_levels(
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    dt: f64,
    options: &SweepOptions,
) -> Result<Vec<FrictionLevel>, SweepError> {
    if q.len() != qd.len() || q.len() != tau.len() {
        return Err(SweepError::Lengths {
            q: q.len(),
            qd: qd.len(),
            tau: tau.len(),
        });
    }
    let ps = plateaus(qd, dt, options);
    let mut levels = Vec::new();
    let mut i = 0;
    while i + 1 < ps.len() {
        let (a, b) = (ps[i], ps[i + 1]);
        let similar = (a.velocity.abs() - b.velocity.abs()).abs() <= 0.15 * a.velocity.abs();
        if a.velocity.signum() == b.velocity.signum() || !similar {
            i += 1;
            continue;
        }
        let range = |p: &Plateau| {
            q[p.start..p.end]
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(*v), h.max(*v))
                })
        };
        let (ra, rb) = (range(&a), range(&b));
        let (lo, hi) = (ra.0.max(rb.0), ra.1.min(rb.1));
        let (fwd, bwd) = if a.velocity > 0.0 { (a, b) } else { (b, a) };
        let (mf, nf) = mean_in(q, tau, &fwd, lo, hi);
        let (mb, nb) = mean_in(q, tau, &bwd, lo, hi);
        if nf > 0 && nb > 0 && (nf.min(nb) as f64) * dt >= options.min_duration / 2.0 {
            levels.push(FrictionLevel {
                velocity: 0.5 * (fwd.velocity - bwd.velocity),
                friction: 0.5 * (mf - mb),
                samples: (nf, nb),
            });
        }
        i += 2;
    }
    Ok(levels)
}

/// Linear least squares τ_f = F_c + F_v·v over the levels.
///
/// # Errors
/// [`SweepError::TooFewLevels`] with fewer than two distinct levels.
pub fn fit_coulomb_viscous(levels: &[FrictionLevel]) -> Result<CoulombViscousFit, SweepError> {
    let n = levels.len() as f64;
    let distinct = levels
        .iter()
        .any(|l| (l.velocity - levels[0].velocity).abs() > 1e-9);
    if levels.len() < 2 || !distinct {
        return Err(SweepError::TooFewLevels {
            found: levels.len(),
        });
    }
    let mv = levels.iter().map(|l| l.velocity).sum::<f64>() / n;
    let mf = levels.iter().map(|l| l.friction).sum::<f64>() / n;
    let sxx: f64 = levels.iter().map(|l| (l.velocity - mv).powi(2)).sum();
    let sxy: f64 = levels
        .iter()
        .map(|l| (l.velocity - mv) * (l.friction - mf))
        .sum();
    let viscous = sxy / sxx;
    let coulomb = mf - viscous * mv;
    let rms = (levels
        .iter()
        .map(|l| (l.friction - coulomb - viscous * l.velocity).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    Ok(CoulombViscousFit {
        coulomb,
        viscous,
        rms_residual: rms,
        levels: levels.to_vec(),
    })
}

/// Eq. 40 levels and the Coulomb + viscous fit of one joint's sweep.
///
/// # Errors
/// As [`friction_levels`] and [`fit_coulomb_viscous`].
pub fn identify_coulomb_viscous(
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    dt: f64,
    options: &SweepOptions,
) -> Result<CoulombViscousFit, SweepError> {
    fit_coulomb_viscous(&friction_levels(q, qd, tau, dt, options)?)
}

/// The paper's Stribeck model (Eq. 36) fitted to the levels by Levenberg–Marquardt:
/// τ_f(v) = λ₁ + λ₂·v + λ₃·e^{−λ₄·v} for v > 0 (odd-symmetric for v < 0).
#[derive(Clone, Debug, PartialEq)]
pub struct StribeckFit {
    /// λ₁, N·m.
    pub lambda1: f64,
    /// λ₂, N·m·s/rad.
    pub lambda2: f64,
    /// λ₃, N·m.
    pub lambda3: f64,
    /// λ₄, s/rad.
    pub lambda4: f64,
    /// Root-mean-square residual over the levels, N·m.
    pub rms_residual: f64,
    /// Whether the minimizer reported convergence.
    pub converged: bool,
}

struct Eq36<'a> {
    levels: &'a [FrictionLevel],
    p: nalgebra::Vector4<f64>,
}

impl levenberg_marquardt::LeastSquaresProblem<f64, nalgebra::Dyn, nalgebra::U4> for Eq36<'_> {
    type ResidualStorage = nalgebra::storage::Owned<f64, nalgebra::Dyn>;
    type JacobianStorage = nalgebra::storage::Owned<f64, nalgebra::Dyn, nalgebra::U4>;
    type ParameterStorage = nalgebra::storage::Owned<f64, nalgebra::U4>;

    fn set_params(&mut self, p: &nalgebra::Vector4<f64>) {
        self.p = *p;
    }

    fn params(&self) -> nalgebra::Vector4<f64> {
        self.p
    }

    fn residuals(&self) -> Option<nalgebra::DVector<f64>> {
        let p = &self.p;
        Some(nalgebra::DVector::from_iterator(
            self.levels.len(),
            self.levels
                .iter()
                .map(|l| p[0] + p[1] * l.velocity + p[2] * (-p[3] * l.velocity).exp() - l.friction),
        ))
    }

    fn jacobian(&self) -> Option<nalgebra::OMatrix<f64, nalgebra::Dyn, nalgebra::U4>> {
        let p = &self.p;
        let mut j = nalgebra::OMatrix::<f64, nalgebra::Dyn, nalgebra::U4>::zeros(self.levels.len());
        for (r, l) in self.levels.iter().enumerate() {
            let e = (-p[3] * l.velocity).exp();
            j[(r, 0)] = 1.0;
            j[(r, 1)] = l.velocity;
            j[(r, 2)] = e;
            j[(r, 3)] = -p[2] * l.velocity * e;
        }
        Some(j)
    }
}

/// Fits Eq. 36 to the levels, started from the Coulomb + viscous fit with a small Stribeck term
/// decaying over the lowest measured speed.
///
/// # Errors
/// [`SweepError::TooFewLevels`] with fewer than five levels (four parameters need more).
pub fn fit_stribeck(
    levels: &[FrictionLevel],
    linear: &CoulombViscousFit,
) -> Result<StribeckFit, SweepError> {
    if levels.len() < 5 {
        return Err(SweepError::TooFewLevels {
            found: levels.len(),
        });
    }
    let vmin = levels
        .iter()
        .map(|l| l.velocity)
        .fold(f64::INFINITY, f64::min)
        .max(1e-3);
    let start = nalgebra::Vector4::new(
        linear.coulomb,
        linear.viscous,
        0.1 * linear.coulomb.abs().max(1e-3),
        1.0 / vmin,
    );
    let (fit, report) =
        levenberg_marquardt::LevenbergMarquardt::new().minimize(Eq36 { levels, p: start });
    let p = fit.p;
    let rms = (levels
        .iter()
        .map(|l| {
            (p[0] + p[1] * l.velocity + p[2] * (-p[3] * l.velocity).exp() - l.friction).powi(2)
        })
        .sum::<f64>()
        / levels.len() as f64)
        .sqrt();
    Ok(StribeckFit {
        lambda1: p[0],
        lambda2: p[1],
        lambda3: p[2],
        lambda4: p[3],
        rms_residual: rms,
        converged: report.termination.was_successful() && p.iter().all(|v| v.is_finite()),
    })
}

/// Which model the observer should use: the Stribeck fit only when it converged, is physical
/// (λ₃ ≥ 0, λ₄ > 0), lowers the RMS residual by more than a third, and its low-speed excess λ₃
/// is more than twice the linear fit's RMS (a real effect, not a fit to noise).
pub fn prefer_stribeck(linear: &CoulombViscousFit, stribeck: &StribeckFit) -> bool {
    stribeck.converged
        && stribeck.lambda3 >= 0.0
        && stribeck.lambda4 > 0.0
        && stribeck.rms_residual < (2.0 / 3.0) * linear.rms_residual
        && stribeck.lambda3 > 2.0 * linear.rms_residual
}

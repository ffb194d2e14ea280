//! Solving the fit: the torque gains against the URDF's scale, the ridge under the prior with
//! each joint's Stribeck candidate chosen where the logs show one, and the corrected model.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use observer_core::ConvolutionFilter;

use super::friction::{self, FrictionDelta, StribeckExcess, STRIBECK_EVIDENCE, STRIBECK_MAX_RATIO};
use super::physical::nearest_physical;
use super::{
    direction, excitation, parallel_axis, Basis, InertialCorrection, InertialFit, ARMATURE_PRIOR,
    GAIN_PRIOR, MIN_GAIN_CORRELATION, PER_BODY, PRIOR_SCALE, RIPPLE_EVIDENCE, RIPPLE_PRIOR,
    SAME_BODY_MASS_RATIO,
};
use crate::chain::SerialChain;
use crate::inertial::BodyInertia;
use crate::ripple::RIPPLE_HARMONICS;

/// The normal equations left once the torque gains are fixed.
struct Normal {
    a: DMatrix<f64>,
    b: DVector<f64>,
    sum_sq: f64,
}

/// A ridge solution on a subset of the columns.
struct Solution {
    /// The solution, scattered into the full size (0 on inactive columns).
    x: DVector<f64>,
    /// The residual sum of squares it leaves.
    after: f64,
    /// (A + λI)⁻¹ on the active columns.
    inverse: DMatrix<f64>,
    /// The active columns, ascending.
    active: Vec<usize>,
}

impl Solution {
    /// [(A + λI)⁻¹]_kk of full column k: its posterior variance over σ²/independent.
    fn inverse_diagonal(&self, k: usize) -> f64 {
        self.active
            .binary_search(&k)
            .map_or(0.0, |i| self.inverse[(i, i)])
    }
}

impl Normal {
    fn reduced(&self, active: &[usize]) -> DMatrix<f64> {
        let n = active.len();
        DMatrix::from_fn(n, n, |r, c| self.a[(active[r], active[c])])
    }

    /// The ridge solution with weight `lambda` on the columns `active` (ascending).
    fn solve(&self, active: &[usize], lambda: f64) -> Option<Solution> {
        let n = active.len();
        let a = self.reduced(active);
        let b = DVector::from_fn(n, |r, _| self.b[active[r]]);
        let chol = (&a + DMatrix::identity(n, n) * lambda).cholesky()?;
        let xr = chol.solve(&b);
        let after = self.sum_sq - 2.0 * xr.dot(&b) + (xr.transpose() * &a * &xr)[0];
        let mut x = DVector::zeros(self.a.nrows());
        for (r, c) in active.iter().enumerate() {
            x[*c] = xr[r];
        }
        Some(Solution {
            x,
            after: after.max(0.0),
            inverse: chol.inverse(),
            active: active.to_vec(),
        })
    }
}

impl<F: ConvolutionFilter<f64, O> + Copy, const O: usize, const N: usize> InertialFit<F, O, N> {
    /// Solves the regularized fit (see the module documentation) and builds the corrected
    /// model; `None` without data.
    pub fn solve(&self) -> Option<InertialCorrection<N>> {
        if self.rows == 0 {
            return None;
        }
        let p = self.columns();
        let g0 = self.gain_column();
        let (normal, gains) = self.without_gains();
        let base: Vec<usize> = (0..normal.a.nrows())
            .filter(|k| self.stribeck_candidate(*k).is_none())
            .collect();
        // First pass, barely regularized: what the model leaves unexplained is the noise level.
        let mean_diag = base.iter().map(|k| normal.a[(*k, *k)]).sum::<f64>() / base.len() as f64;
        let first = normal.solve(&base, 1e-4 * mean_diag.max(1e-12))?;
        let noise = (first.after / self.rows as f64).max(1e-12);
        let lambda = noise / (self.independent * PRIOR_SCALE * PRIOR_SCALE);
        let (solution, stribeck) = self.with_stribeck(&normal, base, lambda, noise)?;
        let excitation = excitation::excitation::<N>(&normal.reduced(&solution.active), lambda);
        let sd = |k: usize| (noise / self.independent * solution.inverse_diagonal(k)).sqrt();
        // A ripple harmonic is kept where the logs show it: its amplitude against its
        // posterior standard deviation √(σ²/independent · [(A + λI)⁻¹]_kk).
        let ripple = self.ripple.as_ref().map(|(_, gears)| {
            let r0 = self.ripple_column();
            let unit = RIPPLE_PRIOR / PRIOR_SCALE;
            let mut r = *gears;
            let per = 2 * RIPPLE_HARMONICS;
            for j in 0..N {
                for h in 0..RIPPLE_HARMONICS {
                    let (ks, kc) = (r0 + per * j + 2 * h, r0 + per * j + 2 * h + 1);
                    let (s, c) = (solution.x[ks] * unit, solution.x[kc] * unit);
                    let shown = s.hypot(c) >= RIPPLE_EVIDENCE * sd(ks).max(sd(kc)) * unit;
                    let (s, c) = if shown { (s, c) } else { (0.0, 0.0) };
                    if h == 0 {
                        (r.sin1[j], r.cos1[j]) = (s, c);
                    } else {
                        (r.sin2[j], r.cos2[j]) = (s, c);
                    }
                }
            }
            r
        });
        let mut x = DVector::zeros(p);
        x.rows_mut(0, normal.a.nrows()).copy_from(&solution.x);
        if let Some(xg) = &gains {
            x.rows_mut(g0, N).copy_from(xg);
        }
        let (mut model, delta_mass, kept_urdf) = self.corrected_bodies(&x);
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
                    x[N * PER_BODY + friction::PER_JOINT * j + k] * friction::scale(k) / PRIOR_SCALE
                };
                FrictionDelta {
                    coulomb: at(0),
                    viscous: at(1),
                    offset: at(2),
                    stribeck: stribeck[j],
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
            rms_after: (solution.after / self.rows as f64).sqrt(),
            rows: self.rows,
            excitation,
            ripple,
        })
    }

    /// The joint and candidate (index into
    /// [`STRIBECK_VELOCITIES`](super::STRIBECK_VELOCITIES)) of column `k`, if it is a Stribeck
    /// candidate.
    fn stribeck_candidate(&self, k: usize) -> Option<(usize, usize)> {
        let first = N * PER_BODY;
        let k = k.checked_sub(first)?;
        let (joint, kind) = (k / friction::PER_JOINT, k % friction::PER_JOINT);
        if self.friction.is_some() && joint < N && friction::is_stribeck(kind) {
            Some((joint, kind - friction::LINEAR_COLUMNS))
        } else {
            None
        }
    }

    /// The fit on `base` plus, per joint, the Stribeck candidate that lowers the residual most,
    /// kept only while its level is positive, at most [`STRIBECK_MAX_RATIO`] × the joint's
    /// Coulomb level and at least [`STRIBECK_EVIDENCE`] posterior standard deviations (a joint failing it is dropped and the rest refitted, until all
    /// that stay pass). Without friction columns, the fit on `base`.
    fn with_stribeck(
        &self,
        normal: &Normal,
        base: Vec<usize>,
        lambda: f64,
        noise: f64,
    ) -> Option<(Solution, [Option<StribeckExcess>; N])> {
        let candidates: Vec<usize> = (0..normal.a.nrows())
            .filter(|k| self.stribeck_candidate(*k).is_some())
            .collect();
        let with = |chosen: &[Option<usize>; N], j: usize, k: Option<usize>| {
            let mut active = base.clone();
            active.extend((0..N).filter_map(|i| if i == j { k } else { chosen[i] }));
            active.sort_unstable();
            active
        };
        // Each joint's candidate given the others' (two sweeps): one joint's excess, left out,
        // would pull another's choice through the inertial parameters they share.
        let mut chosen: [Option<usize>; N] = [None; N];
        if !candidates.is_empty() {
            for _ in 0..2 {
                for j in 0..N {
                    let mut best = (normal.solve(&with(&chosen, j, None), lambda)?.after, None);
                    for &k in candidates
                        .iter()
                        .filter(|k| self.stribeck_candidate(**k).is_some_and(|(i, _)| i == j))
                    {
                        if let Some(s) = normal.solve(&with(&chosen, j, Some(k)), lambda) {
                            if s.after < best.0 {
                                best = (s.after, Some(k));
                            }
                        }
                    }
                    chosen[j] = best.1;
                }
            }
        }
        let unit = friction::STRIBECK_PRIOR / PRIOR_SCALE;
        let given = self.friction.as_ref().map_or([0.0; N], |c| c.coulomb);
        loop {
            let mut active = base.clone();
            active.extend(chosen.iter().flatten());
            active.sort_unstable();
            let s = normal.solve(&active, lambda)?;
            let mut excess = [None; N];
            let mut dropped = false;
            for (j, c) in chosen.iter_mut().enumerate() {
                let Some(k) = *c else { continue };
                let level = s.x[k] * unit;
                let sd = (noise / self.independent * s.inverse_diagonal(k)).sqrt() * unit;
                let evidence = level / sd;
                let coulomb = given[j]
                    + s.x[N * PER_BODY + friction::PER_JOINT * j] * friction::scale(0)
                        / PRIOR_SCALE;
                if level > 0.0
                    && level <= STRIBECK_MAX_RATIO * coulomb
                    && evidence.is_finite()
                    && evidence >= STRIBECK_EVIDENCE
                {
                    let (_, candidate) = self.stribeck_candidate(k)?;
                    excess[j] = Some(StribeckExcess {
                        level,
                        velocity: friction::STRIBECK_VELOCITIES[candidate],
                        evidence,
                    });
                } else {
                    *c = None;
                    dropped = true;
                }
            }
            if !dropped {
                return Some((s, excess));
            }
        }
    }

    /// The torque gains first, on the URDF model as it is: the logged torque against the torque
    /// the model explains, joint by joint. Fitted jointly with the masses they would trade
    /// against them (a scale error of both is invisible); with the URDF holding the scale, a
    /// wrong constant or sign shows as a gain. The other parameters are then fitted on the
    /// corrected torques: the normal equations of the columns before the gains, and the gains'
    /// solution (in fit units).
    fn without_gains(&self) -> (Normal, Option<DVector<f64>>) {
        let g0 = self.gain_column();
        let Some(g) = &self.gain else {
            let normal = Normal {
                a: self.ata.clone(),
                b: self.atb.clone(),
                sum_sq: self.sum_sq,
            };
            return (normal, None);
        };
        let sums = g.sums_at_no_delay();
        let agg = self.ata.view((g0, g0), (N, N)).into_owned();
        let bg = self.atb.rows(g0, N).into_owned();
        // κ_j from the logged torque regressed on the model's (t ≈ m/κ): the model's torque is
        // a function of q and q̇, nearly free of the torque's noise, which as a regressor would
        // bias the gain toward 0 on a joint of small torques. A joint whose torques do not
        // follow the model's (|correlation| < MIN_GAIN_CORRELATION) keeps κ = 1.
        let xg = DVector::from_iterator(
            N,
            (0..N).map(|j| {
                let [mt, mm, tt] = sums[j];
                let rho = mt / (mm * tt).sqrt();
                let kappa = mm / mt;
                if rho.is_finite() && rho.abs() >= MIN_GAIN_CORRELATION && kappa.is_finite() {
                    (kappa - 1.0) * PRIOR_SCALE / GAIN_PRIOR
                } else {
                    0.0
                }
            }),
        );
        let aog = self.ata.view((0, g0), (g0, N)).into_owned();
        let normal = Normal {
            b: self.atb.rows(0, g0) - &aog * &xg,
            sum_sq: self.sum_sq - 2.0 * xg.dot(&bg) + (xg.transpose() * &agg * &xg)[0],
            a: self.ata.view((0, 0), (g0, g0)).into_owned(),
        };
        (normal, Some(xg))
    }

    /// The model with each body's parameters moved by the solution `x` where the result is a
    /// physical body; with the mass change per body and the bodies kept at the URDF's.
    fn corrected_bodies(&self, x: &DVector<f64>) -> (SerialChain<f64, N>, [f64; N], [bool; N]) {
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
        (model, delta_mass, kept_urdf)
    }
}

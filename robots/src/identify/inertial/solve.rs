//! Solving the fit: the torque gains against the URDF's scale, the ridge under the prior with
//! each joint's Stribeck candidate chosen where the logs show one, and the corrected model.

use nalgebra::DVector;
use observer_core::ConvolutionFilter;

use super::bodies::PhysicalFit;
use super::normal::Normal;
use super::{
    excitation, InertialCorrection, InertialFit, ARMATURE_PRIOR, CV_BLOCK, GAIN_PRIOR,
    MIN_DIRECTION_TIME, MIN_GAIN_CORRELATION, PER_BODY, PRIOR_SCALE, PRIOR_WIDENINGS,
    RIPPLE_EVIDENCE, RIPPLE_PRIOR,
};
use crate::identify::friction_columns::{
    self as friction, FrictionDelta, StribeckExcess, SIGN_SCALE_EVIDENCE, STRIBECK_EVIDENCE,
    STRIBECK_MAX_RATIO,
};
use crate::model::ripple::RIPPLE_HARMONICS;

/// What a joint's friction candidate column is.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Candidate {
    /// A Stribeck excess at the velocity of this index.
    Stribeck(usize),
    /// The Coulomb level smoothed over this sign scale (the column's kind and the scale).
    SignScale(usize, f64),
    /// A sign scale the joint is not offered.
    NotOffered,
}

/// The physical fit with each joint's friction candidate chosen.
struct Chosen<const N: usize> {
    fit: PhysicalFit<N>,
    /// Per joint, the Stribeck excess kept.
    stribeck: [Option<StribeckExcess>; N],
    /// Per joint, the sign scale kept: its column's kind and the scale.
    sign_scale: [Option<(usize, f64)>; N],
}

impl<F: ConvolutionFilter<f64, O> + Copy, const O: usize, const N: usize> InertialFit<F, O, N> {
    /// Solves the regularized fit (see the module documentation) and builds the corrected
    /// model; `None` without data.
    pub fn solve(&self) -> Option<InertialCorrection<N>> {
        let total = Normal::sum(&self.folds).filter(|t| t.rows > 0)?;
        let p = self.columns();
        let g0 = self.gain_column();
        let gains = self.gains();
        let normal = self.without_gains(&total, gains.as_ref());
        let one_way = self.one_way();
        let offset = |k: usize| {
            let k = k.checked_sub(N * PER_BODY)?;
            let (joint, kind) = (k / friction::PER_JOINT, k % friction::PER_JOINT);
            (self.friction.is_some() && joint < N && kind == 2).then_some(joint)
        };
        let base: Vec<usize> = (0..normal.a.nrows())
            .filter(|k| self.candidate(*k).is_none())
            .filter(|k| offset(*k).is_none_or(|j| !one_way[j]))
            .collect();
        // First pass, barely regularized: what the model leaves unexplained is the noise level.
        let mean_diag = base.iter().map(|k| normal.a[(*k, *k)]).sum::<f64>() / base.len() as f64;
        let first = normal.solve(&base, &vec![1e-4 * mean_diag.max(1e-12); normal.a.nrows()])?;
        let noise = (first.after / total.rows as f64).max(1e-12);
        let lambda = noise / (self.independent * PRIOR_SCALE * PRIOR_SCALE);
        let widening = self.prior_widening(&normal, gains.as_ref(), &base, lambda);
        let ridge = self.ridge(normal.a.nrows(), lambda, widening);
        let Chosen {
            fit,
            stribeck,
            sign_scale,
        } = self.with_candidates(&normal, base, &ridge, noise)?;
        let solution = &fit.solution;
        let excitation = excitation::excitation::<N>(&normal, &ridge, solution);
        let sd = |k: usize| (noise / self.independent * solution.inverse_diagonal(k)).sqrt();
        let rest_covariance =
            self.rest_covariance(solution, &ridge, noise, &total, gains.as_ref(), lambda);
        // A ripple harmonic is kept where the logs show it: its amplitude against its
        // posterior standard deviation √(σ²/independent · [(A + Λ)⁻¹]_kk).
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
        x.rows_mut(0, normal.a.nrows()).copy_from(&fit.x);
        if let Some(xg) = &gains {
            x.rows_mut(g0, N).copy_from(xg);
        }
        let (mut model, delta_mass, kept_urdf) = (fit.model, fit.delta_mass, fit.kept_urdf);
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
                // A joint fitted over a broader sign scale has its Coulomb level in that
                // candidate's column and none in the compensation's own.
                let broad = sign_scale[j].map_or(0.0, |(kind, _)| at(kind));
                FrictionDelta {
                    coulomb: at(0) + broad,
                    viscous: at(1),
                    offset: at(2),
                    stribeck: stribeck[j],
                    sign_scale: sign_scale[j].map(|(_, scale)| scale),
                    one_way: one_way[j],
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
            rms_before: (total.sum_sq / total.rows as f64).sqrt(),
            rms_after: (solution.after / total.rows as f64).sqrt(),
            rows: total.rows,
            prior_widening: widening,
            excitation,
            ripple,
            rest_covariance,
        })
    }

    /// The posterior covariance of what sets the torque at rest: per body its mass and first
    /// moment (m, h_x, h_y, h_z; kg, kg·m, bodies in order), then per joint its friction
    /// offset (N·m; zero rows without friction identification or where the offset was not
    /// fitted), then per joint the relative error δκ_j/κ_j of its identified torque gain (zero
    /// rows without gain identification). σ²/independent · S (A + Λ)⁻¹ S on the fit's active
    /// columns (S their scales), the prior's own variance on an inertial column the fit left
    /// out (a body held at the URDF's): what the logs leave unknown of G(q) + F_o. The offset
    /// and the gravity parameters trade against each other where the logs' poses barely
    /// change the gravity torque, and so do a joint's gain and the masses, so only their joint
    /// covariance says what is known at another pose. The gains are fixed before the other
    /// parameters are fitted (`gains`), but they are no better known than the URDF's masses
    /// that set their scale: their covariance is that of the joint problem, the gain columns
    /// `total` holds beside the active ones under their prior `lambda`.
    fn rest_covariance(
        &self,
        solution: &super::normal::Solution,
        ridge: &[f64],
        noise: f64,
        total: &Normal,
        gains: Option<&DVector<f64>>,
        lambda: f64,
    ) -> nalgebra::DMatrix<f64> {
        let g = super::GRAVITY_COLUMNS * N;
        let act = &solution.active;
        let na = act.len();
        let g0 = self.gain_column();
        let unit = GAIN_PRIOR / PRIOR_SCALE;
        // The posterior over the active columns, and the gains after them where fitted.
        let joint = gains.and_then(|xg| {
            let p = na + N;
            let m = nalgebra::DMatrix::from_fn(p, p, |r, c| {
                let at = |k: usize| if k < na { act[k] } else { g0 + k - na };
                let v = total.a[(at(r), at(c))];
                match (r == c, r < na) {
                    (true, true) => v + ridge[act[r]],
                    (true, false) => v + lambda,
                    _ => v,
                }
            });
            let inverse = m.cholesky()?.inverse();
            let kappa: Vec<f64> = xg.iter().map(|x| 1.0 + x * unit).collect();
            Some((inverse, kappa))
        });
        let inverse = joint.as_ref().map_or(&solution.inverse, |(i, _)| i);
        // Row r of the result: its index in `inverse`, or the full column the fit held at the
        // URDF's (its prior's variance), and its scale to physical units.
        enum Source {
            Fitted(usize),
            Held(usize),
        }
        let column = |r: usize| -> Option<(Source, f64)> {
            let fitted = |k: usize| match act.binary_search(&k) {
                Ok(i) => Source::Fitted(i),
                Err(_) => Source::Held(k),
            };
            if r < g {
                let (b, k) = (r / super::GRAVITY_COLUMNS, r % super::GRAVITY_COLUMNS);
                Some((fitted(b * PER_BODY + k), self.column_scale(b, k)))
            } else if r < g + N {
                self.friction.as_ref()?;
                let k = N * PER_BODY + friction::PER_JOINT * (r - g) + 2;
                Some((fitted(k), friction::scale(2) / PRIOR_SCALE))
            } else {
                let (_, kappa) = joint.as_ref()?;
                let j = r - g - N;
                Some((Source::Fitted(na + j), unit / kappa[j]))
            }
        };
        let per = noise / self.independent;
        nalgebra::DMatrix::from_fn(g + 2 * N, g + 2 * N, |r, c| {
            let (Some((kr, sr)), Some((kc, sc))) = (column(r), column(c)) else {
                return 0.0;
            };
            let v = match (kr, kc) {
                (Source::Fitted(i), Source::Fitted(j)) => per * inverse[(i, j)],
                (Source::Held(a), Source::Held(b)) if a == b && r < g => per / ridge[a],
                _ => 0.0,
            };
            v * sr * sc
        })
    }

    /// Per joint, whether its rows cover less than [`MIN_DIRECTION_TIME`] in one direction
    /// of motion (its friction offset is then not fitted). Without friction columns, none.
    fn one_way(&self) -> [bool; N] {
        let least = (MIN_DIRECTION_TIME / CV_BLOCK * self.block_len as f64).ceil() as usize;
        match self.friction.as_ref() {
            Some(c) => c.directions.map(|[up, down]| up.min(down) < least),
            None => [false; N],
        }
    }

    /// The joint and kind of column `k`, if it is one of a joint's friction candidates, of
    /// which the solve keeps at most one per joint. Every column of a kind that can be one
    /// is: a sign scale not offered to the joint (its Coulomb level is given, or the scale is
    /// not broader than its own) is a candidate never chosen, so that it is in no fit either.
    fn candidate(&self, k: usize) -> Option<(usize, Candidate)> {
        let c = self.friction.as_ref()?;
        let k = k.checked_sub(N * PER_BODY)?;
        let (joint, kind) = (k / friction::PER_JOINT, k % friction::PER_JOINT);
        if joint >= N {
            return None;
        }
        if friction::is_stribeck(kind) {
            return Some((joint, Candidate::Stribeck(kind - friction::LINEAR_COLUMNS)));
        }
        let scale = friction::sign_scale(kind)?;
        let offered = c.coulomb[joint] == 0.0 && scale > c.epsilon[joint];
        Some((
            joint,
            if offered {
                Candidate::SignScale(kind, scale)
            } else {
                Candidate::NotOffered
            },
        ))
    }

    /// The physical fit on `base` plus, per joint, the candidate (a Stribeck excess, or a
    /// broader sign scale of its Coulomb level) that lowers the residual most. A Stribeck
    /// excess is kept only while its level is positive, at most [`STRIBECK_MAX_RATIO`] × the
    /// joint's Coulomb level and at least [`STRIBECK_EVIDENCE`] posterior standard deviations;
    /// a sign scale takes the joint's Coulomb column's place (the same number of parameters),
    /// must lower the residual sum of squares by at least [`SIGN_SCALE_EVIDENCE`]² σ² per
    /// independent row (a likelihood-ratio test at that many standard deviations: the
    /// compensation's own scale stands unless the logs show otherwise), and keeps a positive
    /// level. A joint failing its test is dropped and the rest refitted, until all that stay
    /// pass. Without friction columns, the physical fit on `base`.
    fn with_candidates(
        &self,
        normal: &Normal,
        base: Vec<usize>,
        ridge: &[f64],
        noise: f64,
    ) -> Option<Chosen<N>> {
        let candidates: Vec<(usize, usize, Candidate)> = (0..normal.a.nrows())
            .filter_map(|k| self.candidate(k).map(|(j, c)| (k, j, c)))
            .filter(|(_, _, c)| !matches!(c, Candidate::NotOffered))
            .collect();
        let coulomb_column = |j: usize| N * PER_BODY + friction::PER_JOINT * j;
        let active = |chosen: &[Option<usize>; N]| {
            let replaced: Vec<usize> = (0..N)
                .filter(|&i| {
                    chosen[i].is_some_and(|k| {
                        matches!(self.candidate(k), Some((_, Candidate::SignScale(..))))
                    })
                })
                .map(coulomb_column)
                .collect();
            let mut active: Vec<usize> = base
                .iter()
                .copied()
                .filter(|k| !replaced.contains(k))
                .collect();
            active.extend(chosen.iter().flatten());
            active.sort_unstable();
            active
        };
        let with = |chosen: &[Option<usize>; N], j: usize, k: Option<usize>| {
            let mut c = *chosen;
            c[j] = k;
            active(&c)
        };
        // A sign scale replaces a column rather than adding one, so its test is on the
        // residual alone: the drop an effect of that many σ leaves, σ² per independent row.
        let sign_margin = SIGN_SCALE_EVIDENCE * SIGN_SCALE_EVIDENCE * noise / self.independent;
        // Each joint's candidate given the others' (two sweeps): one joint's excess, left out,
        // would pull another's choice through the inertial parameters they share.
        let mut chosen: [Option<usize>; N] = [None; N];
        if !candidates.is_empty() {
            for _ in 0..2 {
                for j in 0..N {
                    let mut best = (normal.solve(&with(&chosen, j, None), ridge)?.after, None);
                    for &(k, _, c) in candidates.iter().filter(|(_, i, _)| *i == j) {
                        if let Some(s) = normal.solve(&with(&chosen, j, Some(k)), ridge) {
                            let cost = match c {
                                Candidate::SignScale(..) => s.after + sign_margin,
                                _ => s.after,
                            };
                            if cost < best.0 {
                                best = (cost, Some(k));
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
            let fit = self.fit_physical(normal, &active(&chosen), ridge)?;
            let s = &fit.solution;
            let mut excess = [None; N];
            let mut scales = [None; N];
            let mut dropped = false;
            for (j, c) in chosen.iter_mut().enumerate() {
                let Some(k) = *c else { continue };
                let keep = match self.candidate(k)? {
                    (_, Candidate::Stribeck(candidate)) => {
                        let level = s.x[k] * unit;
                        let sd = (noise / self.independent * s.inverse_diagonal(k)).sqrt() * unit;
                        let evidence = level / sd;
                        let coulomb =
                            given[j] + s.x[coulomb_column(j)] * friction::scale(0) / PRIOR_SCALE;
                        let shown = level > 0.0
                            && level <= STRIBECK_MAX_RATIO * coulomb
                            && evidence.is_finite()
                            && evidence >= STRIBECK_EVIDENCE;
                        if shown {
                            excess[j] = Some(StribeckExcess {
                                level,
                                velocity: friction::STRIBECK_VELOCITIES[candidate],
                                evidence,
                            });
                        }
                        shown
                    }
                    (_, Candidate::SignScale(kind, scale)) => {
                        let shown = s.x[k] * friction::scale(kind) > 0.0;
                        if shown {
                            scales[j] = Some((kind, scale));
                        }
                        shown
                    }
                    (_, Candidate::NotOffered) => false,
                };
                if !keep {
                    *c = None;
                    dropped = true;
                }
            }
            if !dropped {
                return Some(Chosen {
                    fit,
                    stribeck: excess,
                    sign_scale: scales,
                });
            }
        }
    }

    /// The torque gains first, on the URDF model as it is: the logged torque against the torque
    /// the model explains, joint by joint. Fitted jointly with the masses they would trade
    /// against them (a scale error of both is invisible); with the URDF holding the scale, a
    /// wrong constant or sign shows as a gain. The gains' solution in fit units; `None`
    /// without gain identification.
    fn gains(&self) -> Option<DVector<f64>> {
        let (g, beyond) = self.gain.as_ref()?;
        let sums = g.sums_at_no_delay();
        let beyond = beyond.finish();
        // κ_j from the logged torque regressed on the model's and the joint's friction
        // (`crate::identify::torque_gain`): beyond friction where the model's torque explains the rest
        // (partial correlation ≥ MIN_PARTIAL_CORRELATION), else −1 where the friction the
        // channel carries pushes with the motion (a flipped sign whose size these logs cannot
        // give). Otherwise the logged torque regressed on the model's alone (t ≈ m/κ): the
        // model's torque is a function of q and q̇, nearly free of the torque's noise, which as
        // a regressor would bias the gain toward 0 on a joint of small torques. A joint whose
        // torques do not follow the model's (|correlation| < MIN_GAIN_CORRELATION) keeps κ = 1.
        Some(DVector::from_iterator(
            N,
            (0..N).map(|j| {
                let b = &beyond[j];
                let [mt, mm, tt] = sums[j];
                let rho = mt / (mm * tt).sqrt();
                let kappa = if b.slope_identified() || b.friction_says_flipped() {
                    b.correction()
                } else if rho.is_finite() && rho.abs() >= MIN_GAIN_CORRELATION {
                    mm / mt
                } else {
                    1.0
                };
                // With a payload looked for, only the sign: a tool's torque on the proximal
                // joints would otherwise be taken as their constants (1.30 and −1.81 on the
                // reallike `payload_fast` tool), and no payload be left to find.
                let kappa = if self.payload.is_some() {
                    kappa.signum()
                } else {
                    kappa
                };
                if kappa.is_finite() {
                    (kappa - 1.0) * PRIOR_SCALE / GAIN_PRIOR
                } else {
                    0.0
                }
            }),
        ))
    }

    /// The normal equations of the columns before the gains, with the gains `xg` fixed (the
    /// other parameters are fitted on the corrected torques); `n` itself without gains.
    fn without_gains(&self, n: &Normal, xg: Option<&DVector<f64>>) -> Normal {
        let Some(xg) = xg else {
            return n.clone();
        };
        let g0 = self.gain_column();
        let agg = n.a.view((g0, g0), (N, N)).into_owned();
        let bg = n.b.rows(g0, N).into_owned();
        let aog = n.a.view((0, g0), (g0, N)).into_owned();
        Normal {
            b: n.b.rows(0, g0) - &aog * xg,
            sum_sq: n.sum_sq - 2.0 * xg.dot(&bg) + (xg.transpose() * &agg * xg)[0],
            a: n.a.view((0, 0), (g0, g0)).into_owned(),
            rows: n.rows,
        }
    }

    /// The ridge weight of each of the first `p` columns: `lambda` (the prior of
    /// [`PRIOR_SCALE`] fit units), the inertial columns' divided by `widening`².
    fn ridge(&self, p: usize, lambda: f64, widening: f64) -> Vec<f64> {
        (0..p)
            .map(|k| {
                if k < N * PER_BODY {
                    lambda / (widening * widening)
                } else {
                    lambda
                }
            })
            .collect()
    }

    /// The widening of the inertial prior ([`PRIOR_WIDENINGS`]) that predicts best the blocks
    /// each fold holds out, fitted on the others (the columns `base`, ridge `lambda`), or the
    /// narrowest whose held-out cost is within one standard error of the best's. Held-out
    /// blocks, unlike the evidence of the fit's own rows, see through model errors that stay
    /// correlated over a motion: a wider prior that fits them on one part of a motion predicts
    /// the next part worse. 1 with fewer than two folds of rows.
    fn prior_widening(
        &self,
        normal: &Normal,
        gains: Option<&DVector<f64>>,
        base: &[usize],
        lambda: f64,
    ) -> f64 {
        let folds: Vec<Normal> = self
            .folds
            .iter()
            .filter(|f| f.rows > 0)
            .map(|f| self.without_gains(f, gains))
            .collect();
        if folds.len() < 2 {
            return 1.0;
        }
        // Per widening, each fold's held-out cost.
        let costs: Vec<Option<Vec<f64>>> = PRIOR_WIDENINGS
            .iter()
            .map(|&w| {
                let ridge = self.ridge(normal.a.nrows(), lambda, w);
                folds
                    .iter()
                    .map(|fold| {
                        let trained = self.fit_physical(&normal.without(fold), base, &ridge)?;
                        Some(fold.cost(&trained.x)).filter(|c| c.is_finite())
                    })
                    .collect()
            })
            .collect();
        let total = |k: usize| costs[k].as_ref().map(|c| c.iter().sum::<f64>());
        let Some(best) = (0..PRIOR_WIDENINGS.len())
            .filter(|k| total(*k).is_some())
            .min_by(|a, b| {
                total(*a)
                    .unwrap_or(f64::INFINITY)
                    .total_cmp(&total(*b).unwrap_or(f64::INFINITY))
            })
        else {
            return 1.0;
        };
        let best_costs = costs[best].as_deref().unwrap_or_default();
        // The one-standard-error rule: the narrowest prior whose held-out cost exceeds the
        // best's by no more than the standard error of that excess (paired over the folds).
        (0..best)
            .find(|&k| {
                let Some(c) = costs[k].as_deref() else {
                    return false;
                };
                let d: Vec<f64> = c.iter().zip(best_costs).map(|(a, b)| a - b).collect();
                let n = d.len() as f64;
                let mean = d.iter().sum::<f64>() / n;
                let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
                mean * n <= (var * n).sqrt()
            })
            .map_or(PRIOR_WIDENINGS[best], |k| PRIOR_WIDENINGS[k])
    }
}

//! The fit's rows: one sample's observer outputs of every column, added to the normal
//! equations of its cross-validation fold.

use nalgebra::{DMatrix, SVector};
use observer_core::{ConvolutionFilter, ObserverTerms};

use super::basis::pure_columns;
use super::{
    FrictionColumns, InertialFit, ARMATURE_PRIOR, CV_FOLDS, GAIN_PRIOR, PER_BODY, PRIOR_SCALE,
    RIPPLE_PRIOR,
};
use crate::dynamics::observer_terms::observer_terms;
use crate::identify::friction_columns as friction;
use crate::model::ripple::RIPPLE_HARMONICS;

impl<F: ConvolutionFilter<f64, O> + Copy, const O: usize, const N: usize> InertialFit<F, O, N> {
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
        if self.block.0 >= self.block_len {
            self.block = (0, self.block.1 + 1);
        }
        self.block.0 += 1;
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
        if let Some(FrictionColumns {
            filters, epsilon, ..
        }) = self.friction.as_mut()
        {
            let none = ObserverTerms {
                momentum: zero,
                coriolis_transpose: zero,
                gravity: zero,
            };
            for (k, f) in filters.iter_mut().enumerate() {
                let (joint, kind) = (k / friction::PER_JOINT, k % friction::PER_JOINT);
                let mut unit = zero;
                unit[joint] = friction::unit(kind, qd[joint], epsilon[joint]);
                let out = f.step(&none, &unit, &zero);
                let col = N * PER_BODY + k;
                for row in 0..N {
                    y[(row, col)] = out[row] * friction::scale(kind) / PRIOR_SCALE;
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
        if let Some((g, beyond)) = self.gain.as_mut() {
            // The observer of the logged torque alone gives −f*τ_j on its joint's row.
            let t = g.add(tau, r, use_row);
            beyond.add(&(r + t), &t, qd, use_row);
            for j in 0..N {
                y[(j, first_gain + j)] = -t[j] * GAIN_PRIOR / PRIOR_SCALE;
            }
        }
        if !r.iter().all(|v| v.is_finite()) {
            return;
        }
        let fold = &mut self.folds[self.block.1 % CV_FOLDS];
        for row in 0..N {
            if use_row[row] {
                fold.add_row(&y, row, r[row]);
            }
        }
        if let Some(c) = self.friction.as_mut() {
            for j in (0..N).filter(|&j| use_row[j] && qd[j] != 0.0) {
                c.directions[j][usize::from(qd[j] < 0.0)] += 1;
            }
        }
    }
}

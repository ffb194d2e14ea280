//! The corrected bodies: a fit's solution turned into physical bodies (or the URDF's where it
//! is not), and back into the fit's units, so that what is predicted is what the monitor runs.

use nalgebra::{DVector, Matrix3, Vector3};
use observer_core::ConvolutionFilter;

use super::basis::{direction, parallel_axis, Basis, INERTIA_UNITS};
use super::normal::{Normal, Solution};
use super::physical::nearest_physical;
use super::{InertialFit, PER_BODY, SAME_BODY_MASS_RATIO};
use crate::model::chain::SerialChain;
use crate::model::inertial::BodyInertia;

/// A fit whose bodies are physical: the solution, the same in the fit's units with each
/// body's columns those of the body the model carries, the model, the mass change per body,
/// and the bodies kept at the URDF's.
pub(super) struct PhysicalFit<const N: usize> {
    pub(super) solution: Solution,
    pub(super) x: DVector<f64>,
    pub(super) model: SerialChain<f64, N>,
    pub(super) delta_mass: [f64; N],
    pub(super) kept_urdf: [bool; N],
}

impl<F: ConvolutionFilter<f64, O> + Copy, const O: usize, const N: usize> InertialFit<F, O, N> {
    /// The ridge fit on the columns `active` with every body physical: a body whose correction
    /// is not ([`Self::corrected_bodies`]) is held at the URDF's, and the rest refitted
    /// without its columns, so that no other parameter makes up for a correction the model
    /// will not carry.
    pub(super) fn fit_physical(
        &self,
        normal: &Normal,
        active: &[usize],
        ridge: &[f64],
    ) -> Option<PhysicalFit<N>> {
        let mut active = active.to_vec();
        let mut held = [false; N];
        loop {
            let solution = normal.solve(&active, ridge)?;
            let (model, delta_mass, kept) = self.corrected_bodies(&solution.x);
            let newly: Vec<usize> = (0..N).filter(|i| kept[*i] && !held[*i]).collect();
            if newly.is_empty() {
                let kept_urdf = core::array::from_fn(|i| kept[i] || held[i]);
                let x = self.in_fit_units(&solution.x, &model);
                return Some(PhysicalFit {
                    solution,
                    x,
                    model,
                    delta_mass,
                    kept_urdf,
                });
            }
            for i in newly {
                held[i] = true;
                active.retain(|k| k / PER_BODY != i || *k >= N * PER_BODY);
            }
        }
    }

    /// `x` with each body's columns replaced by the change from the URDF's body to `model`'s.
    fn in_fit_units(&self, x: &DVector<f64>, model: &SerialChain<f64, N>) -> DVector<f64> {
        let mut out = x.clone();
        for i in 0..N {
            let (b0, b1) = (&self.base.joints[i], &model.joints[i]);
            let dh = b1.com * b1.mass - b0.com * b0.mass;
            let dio = (b1.inertia + parallel_axis(b1.mass, &b1.com))
                - (b0.inertia + parallel_axis(b0.mass, &b0.com));
            for k in 0..PER_BODY {
                let v = match k {
                    0 => b1.mass - b0.mass,
                    1..=3 => dh[k - 1],
                    _ => {
                        let (a, b) = INERTIA_UNITS[k - 4];
                        dio[(a, b)]
                    }
                };
                out[i * PER_BODY + k] = v / self.column_scale(i, k);
            }
        }
        out
    }

    /// The model with each body's parameters moved by the solution `x` where the result is a
    /// physical body; with the mass change per body and the bodies kept at the URDF's.
    pub(super) fn corrected_bodies(
        &self,
        x: &DVector<f64>,
    ) -> (SerialChain<f64, N>, [f64; N], [bool; N]) {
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

#[cfg(test)]
mod tests {
    use nalgebra::DVector;

    use super::super::{InertialFit, PER_BODY};
    use crate::model::builtin;
    use observer_core::{transfer_function, Discretization};

    transfer_function! {
        /// The LPOB's one-pole low-pass.
        LowPass { k } = k / (s + k);
    }

    /// A solution of physical corrections maps to the model and back to itself (to 1e-9 in
    /// fit units): the cross-validation predicts with what the model will carry.
    #[test]
    fn a_physical_correction_round_trips() {
        let lp = LowPass::new(2.0 * core::f64::consts::PI * 19.5);
        let fit = InertialFit::new(&builtin::UR5, lp, 1e-3, Discretization::ZeroOrderHold).unwrap();
        let mut x = DVector::zeros(6 * PER_BODY);
        x[PER_BODY] = 0.3; // body 2: 3 % heavier at the same centre of mass
        x[2 * PER_BODY + 1] = 0.05;
        let (model, _, kept) = fit.corrected_bodies(&x);
        assert!(kept.iter().all(|k| !k));
        let back = fit.in_fit_units(&x, &model);
        assert!((&back - &x).amax() < 1e-9, "{}", (&back - &x).amax());
    }
}

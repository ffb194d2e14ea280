//! The upper envelope of the collision-free residual in the arm's state ([`crate::envelope`]),
//! fitted as a linear program.
//!
//! Per joint, the unknowns are x = (A_rest, A_moving, b, c, e, d) ≥ 0 and every collision-free
//! sample s gives one constraint, that the envelope covers it:
//!
//! A_state(s) + b·speed_s + c·dynamic_s + e·change_s + d·gravity_s ≥ |r_s|,
//!
//! with c + e ≤ `max_torque_slope` ([`MAX_DYNAMIC_SLOPE`](crate::thresholds::MAX_DYNAMIC_SLOPE)
//! ÷ the margin) and d ≤ `max_torque_slope` too (an error larger than a fraction of the gravity
//! torque itself is a wrong model, which `check` reports, not a threshold's business). Of all envelopes that cover every sample, the one with the smallest mean over the
//! samples is taken: the tightest bound on the motions the user recorded, which grows with the
//! features only as far as the residual did. A constant (the peak per state, today's rule) is
//! always feasible, so the fit is never looser than it where the samples are.
//!
//! The primal has six unknowns and one row per sample; its dual, max Σ|r_s|·y_s subject to
//! Σ_s y_s·g_s ≤ cost and y ≥ 0 (g_s the sample's feature row, cost the feature sums), has six
//! rows. A revised simplex on the dual keeps a 6 × 6 basis and prices every sample in one pass
//! per iteration; at its optimum the simplex multipliers are the primal solution x. The
//! features are scaled to their largest value first, so the basis stays well conditioned.

use nalgebra::{SMatrix, SVector};

/// Unknowns per joint: A_rest, A_moving, b (speed), c (dynamic), e (change), d (gravity).
pub(crate) const UNKNOWNS: usize = 6;

/// Scaled features per sample: speed, dynamic, change, gravity.
const FEATURES: usize = 4;

/// One collision-free sample of one joint: whether it moves, its features and |r|.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct EnvelopeSample {
    pub(crate) moving: bool,
    pub(crate) speed: f64,
    pub(crate) dynamic: f64,
    pub(crate) change: f64,
    pub(crate) gravity: f64,
    /// The rest torque's spread σ (not fitted: its slope is set, see `SPREAD_SIGMAS`).
    pub(crate) spread: f64,
    pub(crate) residual: f64,
}

/// The fitted envelope of one joint, unscaled (before the margin).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct JointEnvelope {
    pub(crate) rest: f64,
    pub(crate) moving: f64,
    pub(crate) speed: f64,
    pub(crate) dynamic: f64,
    pub(crate) change: f64,
    pub(crate) gravity: f64,
}

impl JointEnvelope {
    pub(crate) fn at(&self, s: &EnvelopeSample) -> f64 {
        let a = if s.moving { self.moving } else { self.rest };
        a + self.speed * s.speed
            + self.dynamic * s.dynamic
            + self.change * s.change
            + self.gravity * s.gravity
    }
}

impl EnvelopeSample {
    fn features(&self) -> [f64; FEATURES] {
        [self.speed, self.dynamic, self.change, self.gravity]
    }
}

/// The row of constraint coefficients of a sample in scaled features; states that are merged
/// (a joint that never rested or never moved) share the constant.
fn row(s: &EnvelopeSample, scale: &[f64; FEATURES], merged: bool) -> SVector<f64, UNKNOWNS> {
    let (r, m) = match (merged, s.moving) {
        (true, _) => (1.0, 0.0),
        (false, false) => (1.0, 0.0),
        (false, true) => (0.0, 1.0),
    };
    let x = s.features();
    SVector::from([
        r,
        m,
        x[0] / scale[0],
        x[1] / scale[1],
        x[2] / scale[2],
        x[3] / scale[3],
    ])
}

/// Fits one joint's envelope; `None` when the simplex does not converge (the caller keeps the
/// constant thresholds) or there are no samples.
pub(crate) fn fit_joint(
    samples: &[EnvelopeSample],
    max_torque_slope: f64,
) -> Option<JointEnvelope> {
    if samples.is_empty() {
        return None;
    }
    let mut scale = [0.0f64; FEATURES];
    let (mut n_rest, mut n_moving) = (0usize, 0usize);
    for s in samples {
        for (v, x) in scale.iter_mut().zip(s.features()) {
            *v = v.max(x);
        }
        if s.moving {
            n_moving += 1;
        } else {
            n_rest += 1;
        }
    }
    for v in &mut scale {
        if !(*v > 0.0 && v.is_finite()) {
            *v = 1.0;
        }
    }
    let merged = n_rest == 0 || n_moving == 0;
    // The objective: the mean envelope over the samples (sums of the scaled features).
    let mut cost = SVector::<f64, UNKNOWNS>::zeros();
    for s in samples {
        cost += row(s, &scale, merged);
    }
    cost /= samples.len() as f64;
    if merged {
        // A_moving is unused: any cost keeps it at zero.
        cost[1] = 1.0;
    }
    // c + e ≤ cap and d ≤ cap in scaled units: the rows −(c/s_c + e/s_e) ≥ −cap and
    // −d/s_d ≥ −cap, i.e. −c − (s_c/s_e)·e ≥ −cap·s_c and −d ≥ −cap·s_d.
    let torque_cap = (
        SVector::from([0.0, 0.0, 0.0, -1.0, -scale[1] / scale[2], 0.0]),
        -max_torque_slope * scale[1],
    );
    let gravity_cap = (
        SVector::from([0.0, 0.0, 0.0, 0.0, 0.0, -1.0]),
        -max_torque_slope * scale[3],
    );
    let column = |k: usize| -> (SVector<f64, UNKNOWNS>, f64) {
        match k.checked_sub(samples.len()) {
            None => (row(&samples[k], &scale, merged), samples[k].residual),
            Some(0) => torque_cap,
            Some(_) => gravity_cap,
        }
    };
    let x = dual_simplex(samples.len() + 2, &cost, column)?;
    let a_rest = x[0];
    let fit = JointEnvelope {
        rest: a_rest,
        moving: if merged { a_rest } else { x[1] },
        speed: x[2] / scale[0],
        dynamic: x[3] / scale[1],
        change: x[4] / scale[2],
        gravity: x[5] / scale[3],
    };
    let finite = [
        fit.rest,
        fit.moving,
        fit.speed,
        fit.dynamic,
        fit.change,
        fit.gravity,
    ]
    .iter()
    .all(|v| v.is_finite() && *v >= 0.0);
    finite.then_some(fit)
}

/// Revised simplex on max Σ h_k y_k s.t. Σ_k y_k a_k ≤ cost, y ≥ 0 (`m` columns from
/// `column(k) = (a_k, h_k)`, cost ≥ 0 so y = 0 is a feasible start). Returns the simplex
/// multipliers at the optimum: the solution of the primal min costᵀx s.t. a_kᵀx ≥ h_k, x ≥ 0.
fn dual_simplex(
    m: usize,
    cost: &SVector<f64, UNKNOWNS>,
    column: impl Fn(usize) -> (SVector<f64, UNKNOWNS>, f64),
) -> Option<SVector<f64, UNKNOWNS>> {
    const TOL: f64 = 1e-10;
    const MAX_ITERATIONS: usize = 500;
    // The basis: UNKNOWNS variables, each a sample column (index < m) or a slack (m + row).
    let mut basis: [usize; UNKNOWNS] = core::array::from_fn(|i| m + i);
    let mut b_inv = SMatrix::<f64, UNKNOWNS, UNKNOWNS>::identity();
    let mut values = *cost;
    let mut objective = SVector::<f64, UNKNOWNS>::zeros();
    for _ in 0..MAX_ITERATIONS {
        let pi = b_inv.transpose() * objective;
        // Pricing: the column with the largest reduced cost h_k − πᵀa_k (slacks have −π_i).
        let mut best: Option<(usize, f64)> = None;
        for k in 0..m {
            let (a, h) = column(k);
            let reduced = h - pi.dot(&a);
            if reduced > TOL * (1.0 + h.abs()) && best.is_none_or(|(_, r)| reduced > r) {
                best = Some((k, reduced));
            }
        }
        for i in 0..UNKNOWNS {
            let reduced = -pi[i];
            if reduced > TOL && best.is_none_or(|(_, r)| reduced > r) {
                best = Some((m + i, reduced));
            }
        }
        let Some((enter, _)) = best else {
            return Some(pi);
        };
        let (a, h) = if enter < m {
            column(enter)
        } else {
            let mut e = SVector::zeros();
            e[enter - m] = 1.0;
            (e, 0.0)
        };
        let d = b_inv * a;
        // Ratio test: the basic variable that reaches zero first leaves.
        let mut leave: Option<(usize, f64)> = None;
        for i in 0..UNKNOWNS {
            if d[i] > TOL {
                let ratio = values[i] / d[i];
                if leave.is_none_or(|(_, r)| ratio < r) {
                    leave = Some((i, ratio));
                }
            }
        }
        // Unbounded dual: the primal is infeasible, which a constant envelope never is.
        let (row_out, step) = leave?;
        values -= d * step;
        values[row_out] = step;
        // Product-form update of B⁻¹ for the new column in row `row_out`.
        let pivot = d[row_out];
        let pivot_row = b_inv.row(row_out) / pivot;
        for i in 0..UNKNOWNS {
            if i != row_out {
                let factor = d[i];
                for j in 0..UNKNOWNS {
                    b_inv[(i, j)] -= factor * pivot_row[j];
                }
            }
        }
        b_inv.set_row(row_out, &pivot_row);
        basis[row_out] = enter;
        objective[row_out] = h;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(
        moving: bool,
        speed: f64,
        dynamic: f64,
        gravity: f64,
        residual: f64,
    ) -> EnvelopeSample {
        EnvelopeSample {
            moving,
            speed,
            dynamic,
            change: 0.0,
            gravity,
            spread: 0.0,
            residual,
        }
    }

    /// Residuals exactly 0.2 + 0.05·dynamic (and 0.5 at rest): the fit finds that line, to
    /// the simplex's tolerance, since it is the tightest cover.
    #[test]
    fn recovers_a_linear_bound() {
        let mut s = Vec::new();
        for k in 0..200 {
            let dy = k as f64 * 0.5;
            s.push(sample(true, 0.3, dy, 10.0, 0.2 + 0.05 * dy));
            s.push(sample(false, 0.0, 0.0, 10.0, 0.5 * (k % 2) as f64));
        }
        let e = fit_joint(&s, 0.25).unwrap();
        assert!((e.dynamic - 0.05).abs() < 1e-9, "{e:?}");
        assert!(
            (e.moving + 0.3 * e.speed + 10.0 * e.gravity - 0.2).abs() < 1e-9,
            "{e:?}"
        );
        assert!((e.rest + 10.0 * e.gravity - 0.5).abs() < 1e-9, "{e:?}");
        for x in &s {
            assert!(e.at(x) >= x.residual - 1e-9, "{x:?} not covered by {e:?}");
        }
    }

    /// A residual that does not grow with the state gets constant thresholds (its peaks).
    #[test]
    fn a_flat_residual_gets_its_peaks() {
        let s: Vec<_> = (0..300)
            .map(|k| {
                sample(
                    k % 3 != 0,
                    (k % 7) as f64,
                    (k % 11) as f64,
                    5.0,
                    0.3 * ((k % 5) as f64 / 4.0),
                )
            })
            .collect();
        let e = fit_joint(&s, 0.25).unwrap();
        for x in &s {
            assert!(e.at(x) >= x.residual - 1e-9);
        }
        assert!(e.dynamic < 1e-9 && e.speed < 1e-9, "{e:?}");
    }

    /// The dynamic slope stays at its cap when the residual would ask for more.
    #[test]
    fn the_dynamic_slope_is_capped() {
        let s: Vec<_> = (1..100)
            .map(|k| sample(true, 0.0, k as f64, 0.0, 0.9 * k as f64))
            .collect();
        let e = fit_joint(&s, 0.25).unwrap();
        assert!(e.dynamic <= 0.25 + 1e-12, "{e:?}");
        for x in &s {
            assert!(e.at(x) >= x.residual - 1e-9);
        }
    }
}

//! Calibrating Eq. 34 from collision-free logs, as an accumulator: samples in, a and b out.
//!
//! * W_i (N·m) is the drive's breakaway torque (the identified Coulomb friction F_c,i);
//! * G_i (kg·m²) is the joint's inertia M_ii at the onset poses (the largest seen);
//! * at every onset (the arm leaves a rest of at least [`MIN_REST`]) the excess of |LPOB_i|
//!   over the moving threshold N1_i during the window is measured; a (dimensionless) and b
//!   (rad/s², the acceleration the servo demands at onset) are the non-negative least-squares
//!   fit of excess ≈ a·W + b·G over all joints and onsets, scaled up until a·W + b·G covers
//!   every measured excess, then multiplied by the margin: a bound on the calibration data,
//!   not only a fit.
//!
//! Each joint's W_i and G_i are the same for all its onsets (G_i is the largest seen), so the
//! fit needs per joint only the count, sum, sum of squares and largest of its excesses: no
//! buffer grows with the logs.

use nalgebra::SVector;

use super::StartupOptions;
use crate::dynamics::Inertia;
use crate::elapsed::reached;
use crate::scalar::Scalar;

/// A rest shorter than this, s, is not a standstill an onset can follow.
pub const MIN_REST: f64 = 0.2;

/// What [`StartupFitter::finish`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StartupFit<T: Scalar, const N: usize> {
    /// The options to pass to the monitor's `with_startup_correction`.
    pub options: StartupOptions<T, N>,
    /// The fitted a (dimensionless, after the margin).
    pub a: T,
    /// The fitted b, rad/s² (after the margin).
    pub b: T,
    /// Motion onsets found in the logs.
    pub onsets: usize,
    /// Per joint, the largest excess of |LPOB| over the moving threshold N1 in an onset window,
    /// N·m.
    pub worst_excess: SVector<T, N>,
}

/// The per-joint statistics of the onset excesses.
#[derive(Clone, Copy, Debug)]
struct Excesses<T: Scalar, const N: usize> {
    count: [usize; N],
    sum: SVector<T, N>,
    sum_squares: SVector<T, N>,
    largest: SVector<T, N>,
}

/// The accumulator of the Eq. 34 fit. Feed every collision-free sample of every log in order
/// ([`start_log`](Self::start_log) between logs), then [`finish`](Self::finish).
#[derive(Clone, Copy, Debug)]
pub struct StartupFitter<T: Scalar, const N: usize> {
    w: SVector<T, N>,
    n1: SVector<T, N>,
    standstill_speed: T,
    window: T,
    g: SVector<T, N>,
    rows: Excesses<T, N>,
    worst: SVector<T, N>,
    onsets: usize,
    rest_since: Option<T>,
    window_end: Option<T>,
    excess: SVector<T, N>,
}

impl<T: Scalar, const N: usize> StartupFitter<T, N> {
    /// A fit with drive torques `w` (N·m), moving thresholds `n1` (N·m), the standstill speed
    /// (rad/s) and the onset window (s).
    pub fn new(w: SVector<T, N>, n1: SVector<T, N>, standstill_speed: T, window: T) -> Self {
        Self {
            w,
            n1,
            standstill_speed,
            window,
            g: SVector::zeros(),
            rows: Excesses {
                count: [0; N],
                sum: SVector::zeros(),
                sum_squares: SVector::zeros(),
                largest: SVector::zeros(),
            },
            worst: SVector::zeros(),
            onsets: 0,
            rest_since: None,
            window_end: None,
            excess: SVector::zeros(),
        }
    }

    /// A new log begins: no rest and no window carry over.
    pub fn start_log(&mut self) {
        self.rest_since = None;
        self.window_end = None;
        self.excess = SVector::zeros();
    }

    /// One sample at time `t`: the pose (for M_ii at an onset), the velocities and the LPOB
    /// residual of the uncorrected monitor.
    pub fn observe<D: Inertia<T, N>>(
        &mut self,
        dynamics: &mut D,
        t: T,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        lpob: &SVector<T, N>,
    ) {
        let resting = qd.iter().all(|v| v.abs() < self.standstill_speed);
        if let Some(end) = self.window_end {
            for i in 0..N {
                self.excess[i] = self.excess[i].max(lpob[i].abs() - self.n1[i]);
            }
            if reached(t, end) {
                for i in 0..N {
                    let e = self.excess[i].max(T::zero());
                    self.rows.count[i] += 1;
                    self.rows.sum[i] += e;
                    self.rows.sum_squares[i] += e * e;
                    self.rows.largest[i] = self.rows.largest[i].max(e);
                    self.worst[i] = self.worst[i].max(self.excess[i]);
                }
                self.window_end = None;
            }
        }
        if resting {
            self.rest_since.get_or_insert(t);
        } else {
            let rested = self
                .rest_since
                .is_some_and(|r| reached(t - r, T::of_f64(MIN_REST)));
            if self.window_end.is_none() && rested {
                self.onsets += 1;
                self.excess = SVector::zeros();
                self.window_end = Some(t + self.window);
                let m = dynamics.mass_matrix(q);
                for i in 0..N {
                    self.g[i] = self.g[i].max(m[(i, i)]);
                }
            }
            self.rest_since = None;
        }
    }

    /// Σ over the onsets of (e − a·W − b·G)².
    fn cost(&self, a: T, b: T) -> T {
        let r = &self.rows;
        let mut c = T::zero();
        for i in 0..N {
            let d = a * self.w[i] + b * self.g[i];
            let n = T::of_f64(r.count[i] as f64);
            c += r.sum_squares[i] - (d + d) * r.sum[i] + n * d * d;
        }
        c
    }

    /// The fit with `margin` (≥ 1 makes it a bound with room), or `None` without an onset.
    pub fn finish(&self, margin: T) -> Option<StartupFit<T, N>> {
        if self.onsets == 0 {
            return None;
        }
        let (w, g, r) = (&self.w, &self.g, &self.rows);
        // Non-negative least squares in two unknowns: the unconstrained solution, else the
        // best of the two one-parameter fits.
        let zero = T::zero();
        let (mut sww, mut sgg, mut swg, mut sew, mut seg) = (zero, zero, zero, zero, zero);
        for i in 0..N {
            let n = T::of_f64(r.count[i] as f64);
            sww += n * w[i] * w[i];
            sgg += n * g[i] * g[i];
            swg += n * w[i] * g[i];
            sew += r.sum[i] * w[i];
            seg += r.sum[i] * g[i];
        }
        let positive_or_zero = |x: T| if x > zero { x } else { zero };
        let mut candidates = [
            (
                if sww > zero {
                    positive_or_zero(sew / sww)
                } else {
                    zero
                },
                zero,
            ),
            (
                zero,
                if sgg > zero {
                    positive_or_zero(seg / sgg)
                } else {
                    zero
                },
            ),
            (zero, zero),
        ];
        let det = sww * sgg - swg * swg;
        if det.abs() > T::of_f64(1e-12) {
            let a = (sew * sgg - seg * swg) / det;
            let b = (seg * sww - sew * swg) / det;
            if a >= zero && b >= zero {
                candidates[2] = (a, b);
            }
        }
        let mut best = (zero, zero);
        let mut best_cost = self.cost(zero, zero);
        for (a, b) in candidates {
            let c = self.cost(a, b);
            if c < best_cost {
                best_cost = c;
                best = (a, b);
            }
        }
        // Scale the fitted shape so that it covers every onset of the logs.
        let mut cover = T::one();
        for i in 0..N {
            let d = best.0 * w[i] + best.1 * g[i];
            if r.count[i] > 0 && r.largest[i] > zero && d > zero {
                cover = cover.max(r.largest[i] / d);
            }
        }
        let (a, b) = (best.0 * cover * margin, best.1 * cover * margin);
        Some(StartupFit {
            options: StartupOptions {
                a: SVector::repeat(a),
                b: SVector::repeat(b),
                w: *w,
                g: *g,
                window: self.window,
                standstill_speed: self.standstill_speed,
            },
            a,
            b,
            onsets: self.onsets,
            worst_excess: self.worst,
        })
    }
}

//! How the logged torque relates to the torque the model explains, per joint: the slope (a
//! wrong constant), its sign (a flipped one), the correlation, and the delay that best lines
//! them up (a late torque sensor), found by cross-correlation: the delay at which the model's
//! torque leaves the least of the logged one unexplained. Both
//! torques are filtered as the observer filters them, so the model's torque needs no
//! acceleration: it is the residual plus the filtered logged torque.

use nalgebra::SVector;
use observer_core::{
    ConfigError, ConvolutionFilter, Discretization, ObserverStart, ObserverTerms, ResidualFilter,
};

use crate::identify::unit_observers::unit_observers;

/// What one joint's torques say.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointTorqueFit {
    /// The logged torque ≈ `slope` × the model's (1 when the channel is right; −1: flipped).
    pub slope: f64,
    /// Their correlation at no delay.
    pub correlation: f64,
    /// The delay of the logged torque after the model's that explains it best, s.
    pub delay: f64,
    /// The share of the logged torque's RMS the model leaves unexplained at that delay.
    pub unexplained_at_delay: f64,
    /// The same at no delay.
    pub unexplained: f64,
    /// Rows used.
    pub rows: usize,
}

/// The accumulator: one observer of the logged torque per joint and a history of the model's
/// torque for the delays tried.
#[derive(Clone, Debug)]
pub struct TorqueFit<F, const O: usize, const N: usize> {
    filters: Vec<ResidualFilter<f64, F, O, N>>,
    dt: f64,
    /// The model's torque over the last `lags` samples (newest first), and whether the row
    /// counts.
    history: std::collections::VecDeque<(SVector<f64, N>, [bool; N])>,
    lags: usize,
    /// Per joint and delay k: Σ m(t−k)·τ(t), Σ m(t−k)², Σ τ(t)².
    sums: Vec<[[f64; 3]; N]>,
    rows: [usize; N],
}

impl<F: ConvolutionFilter<f64, O> + Copy, const O: usize, const N: usize> TorqueFit<F, O, N> {
    /// An empty fit with the observer's filter, period and model-term discretization, trying
    /// delays from 0 to `max_delay` s.
    ///
    /// # Errors
    /// [`ConfigError`] for an unstable filter, a bad period or delay.
    pub fn new(
        filter: F,
        dt: f64,
        method: Discretization<f64>,
        max_delay: f64,
    ) -> Result<Self, ConfigError> {
        if !(max_delay.is_finite() && max_delay >= 0.0) {
            return Err(ConfigError::OutOfRange {
                field: "max_delay",
                value: max_delay,
                expected: "a finite delay ≥ 0 (s)",
            });
        }
        let filters = unit_observers(filter, dt, method, N)?;
        let lags = (max_delay / dt).round() as usize + 1;
        Ok(Self {
            filters,
            dt,
            history: std::collections::VecDeque::with_capacity(lags),
            lags,
            sums: vec![[[0.0; 3]; N]; lags],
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
        self.history.clear();
    }

    /// One sample: the logged torque, the monitor's LPOB residual of the same sample, and the
    /// joints whose rows count (moving, collision-free). Returns the logged torque filtered as
    /// the observer filters it (every sample must be given: the observers filter in time).
    pub fn add(
        &mut self,
        tau: &SVector<f64, N>,
        r: &SVector<f64, N>,
        use_row: &[bool; N],
    ) -> SVector<f64, N> {
        let zero = SVector::<f64, N>::zeros();
        let none = ObserverTerms {
            momentum: zero,
            coriolis_transpose: zero,
            gravity: zero,
        };
        let mut t = zero;
        for (j, f) in self.filters.iter_mut().enumerate() {
            let mut unit = zero;
            unit[j] = if tau[j].is_finite() { tau[j] } else { 0.0 };
            // The observer of the torque alone gives −f*τ.
            t[j] = -f.step(&none, &zero, &unit)[j];
        }
        if !r.iter().chain(t.iter()).all(|v| v.is_finite()) {
            return t;
        }
        let m = r + t;
        for j in 0..N {
            self.rows[j] += usize::from(use_row[j]);
        }
        if self.history.len() == self.lags {
            self.history.pop_back();
        }
        self.history.push_front((m, *use_row));
        for (k, (mk, used)) in self.history.iter().enumerate() {
            for j in 0..N {
                if use_row[j] && used[j] {
                    let s = &mut self.sums[k][j];
                    s[0] += mk[j] * t[j];
                    s[1] += mk[j] * mk[j];
                    s[2] += t[j] * t[j];
                }
            }
        }
        t
    }

    /// The one delay of the channel: the delay that minimizes the sum over the joints whose
    /// torque follows the model's (|correlation| ≥ `follows`) of the unexplained share at that
    /// delay relative to no delay; with that ratio (1: no better than no delay). `None` without
    /// such a joint.
    pub fn common_delay(&self, follows: f64) -> Option<(f64, f64)> {
        let fits = self.finish();
        let joints: Vec<usize> = (0..N)
            .filter(|&j| fits[j].correlation.abs() >= follows && fits[j].unexplained > 0.0)
            .collect();
        if joints.is_empty() {
            return None;
        }
        let cost = |k: usize| -> f64 {
            joints
                .iter()
                .map(|&j| {
                    let [mt, mm, tt] = self.sums[k][j];
                    (1.0 - mt * mt / (mm * tt)).max(0.0) / fits[j].unexplained.powi(2)
                })
                .sum::<f64>()
                / joints.len() as f64
        };
        let mut best = (0usize, cost(0));
        for k in 1..self.lags {
            let c = cost(k);
            if c < best.1 {
                best = (k, c);
            }
        }
        Some((best.0 as f64 * self.dt, best.1.sqrt()))
    }

    /// Per joint at no delay: Σ m·τ, Σ m², Σ τ² over the rows used (m the model's torque, τ the
    /// logged one, both filtered).
    pub fn sums_at_no_delay(&self) -> [[f64; 3]; N] {
        self.sums[0]
    }

    /// The fit per joint.
    pub fn finish(&self) -> [JointTorqueFit; N] {
        core::array::from_fn(|j| {
            // No delay is the first of the delays tried.
            let [mt, mm, tt] = self.sums[0][j];
            let (slope, correlation) = (mt / mm, mt / (mm * tt).sqrt());
            // The logged torque regressed on the model's k samples earlier: what is left,
            // relative to the logged torque's energy.
            let left = |k: usize| {
                let [mt, mm, tt] = self.sums[k][j];
                (1.0 - mt * mt / (mm * tt)).max(0.0).sqrt()
            };
            let mut best = (0usize, left(0));
            for k in 1..self.lags {
                let l = left(k);
                if l < best.1 {
                    best = (k, l);
                }
            }
            JointTorqueFit {
                slope,
                correlation,
                delay: best.0 as f64 * self.dt,
                unexplained_at_delay: best.1,
                unexplained: left(0),
                rows: self.rows[j],
            }
        })
    }
}

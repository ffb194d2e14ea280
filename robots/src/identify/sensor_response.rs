//! The response of a late and smoothed torque channel (a joint-torque sensor):
//! τ_logged(t) ≈ L_T[τ](t − d), a pure delay d and a first-order low-pass of time constant T.
//!
//! A cross-correlation alone finds one lag, which for such a channel is near d + T plus what
//! the model's own errors add: 82 ms on the reallike `sensor_delay` session, whose sensor is
//! 61 ms late with T = 11.7 ms. Realigned by 82 ms, an impact's sharp edge (which a low-pass
//! passes at once, only smaller) reaches the detector 20 ms before it happened. So the delay
//! and the time constant are fitted together: the model's torque, low-passed by T and delayed
//! by d, must explain the logged torque best.

use nalgebra::SVector;

/// The share of what the best pure delay leaves unexplained (squared; per joint, on the
/// geometric mean over the joints) that a low-pass must explain to be kept: 9 %.
///
/// A model torque computed from noisy velocities fits better smoothed even where the channel
/// is not: on the noise session's calibration logs delayed by 30, 50, 60 or 90 ms (no
/// low-pass), a 12 ms low-pass explains 7.7 % more. Channels that are smoothed gain more:
/// 11.6 % on the reallike `sensor_delay` session (61 ms, T = 11.7 ms), 12.7–18.5 % on the
/// noise session's logs through 10–30 ms low-passes. Missing a low-pass costs more than
/// adding one: realigned by about d + T, an impact's edge reaches the detector up to T early
/// (2 false alarms and a missed collision for 40 ms + 30 ms), while a needless 12 ms
/// low-pass delays detection by 5 ms. Hence a threshold nearer the unsmoothed channels'.
pub const LOWPASS_EVIDENCE: f64 = 0.09;

/// A torque channel's delay and smoothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorResponse {
    /// The pure delay d, s (a whole number of samples).
    pub delay: f64,
    /// The first-order low-pass time constant T, s (0: none).
    pub time_constant: f64,
    /// √(cost ÷ the cost at d = T = 0), the cost being the unexplained share squared summed
    /// over the joints (1: no better than no delay and no smoothing).
    pub ratio: f64,
}

/// The most samples a fit keeps (≈ 100 MB for 6 joints; 17 minutes at 1 kHz): the rest are
/// not needed to fit two numbers.
pub const MAX_SENSOR_FIT_SAMPLES: usize = 1_000_000;

/// The samples the fit needs: per sample of every log, the model's torque and the logged
/// torque (both filtered as the observer filters them) and which joints' rows count; at most
/// [`MAX_SENSOR_FIT_SAMPLES`].
#[derive(Clone, Debug, Default)]
pub struct SensorFit<const N: usize> {
    samples: Vec<(SVector<f64, N>, SVector<f64, N>, [bool; N])>,
    /// Index of each log's first sample.
    starts: Vec<usize>,
}

impl<const N: usize> SensorFit<N> {
    /// An empty fit.
    pub fn new() -> Self {
        Self {
            samples: Vec::new(),
            starts: Vec::new(),
        }
    }

    /// Call before each log: the low-pass restarts there.
    pub fn start_log(&mut self) {
        if self.samples.len() < MAX_SENSOR_FIT_SAMPLES {
            self.starts.push(self.samples.len());
        }
    }

    /// One sample: the model's torque `m`, the logged torque `t`, the rows that count. A
    /// non-finite value is held at the log's last finite one and its row does not count, so
    /// one bad sample cannot turn every cost into NaN.
    pub fn add(&mut self, m: &SVector<f64, N>, t: &SVector<f64, N>, used: &[bool; N]) {
        if self.samples.len() >= MAX_SENSOR_FIT_SAMPLES {
            return;
        }
        if self.starts.is_empty() {
            self.starts.push(0);
        }
        let fresh = self.starts.last() == Some(&self.samples.len());
        let last = self.samples.last().filter(|_| !fresh);
        let mut entry = (*m, *t, *used);
        for j in 0..N {
            if !(m[j].is_finite() && t[j].is_finite()) {
                entry.0[j] = last.map_or(0.0, |l| l.0[j]);
                entry.1[j] = last.map_or(0.0, |l| l.1[j]);
                entry.2[j] = false;
            }
        }
        self.samples.push(entry);
    }

    /// The model's torque low-passed by `time_constant` (exact discretization of
    /// `y' = (m − y)/T` for a torque held over each period), log by log.
    fn smoothed(&self, time_constant: f64, dt: f64) -> Vec<SVector<f64, N>> {
        let a = if time_constant > 0.0 {
            (-dt / time_constant).exp()
        } else {
            0.0
        };
        let mut out = Vec::with_capacity(self.samples.len());
        let mut y = SVector::<f64, N>::zeros();
        for (i, (m, _, _)) in self.samples.iter().enumerate() {
            if self.starts.contains(&i) {
                y = *m;
            }
            y = y * a + m * (1.0 - a);
            out.push(y);
        }
        out
    }

    /// Per joint of `joints`, the unexplained share squared of the logged torque regressed
    /// on `model` `k` samples earlier (within a log); 1 where a joint has no samples.
    fn shares(&self, model: &[SVector<f64, N>], k: usize, joints: &[usize]) -> SVector<f64, N> {
        let mut sums = vec![[0.0f64; 3]; N];
        let ends = self
            .starts
            .iter()
            .skip(1)
            .copied()
            .chain([self.samples.len()]);
        for (from, to) in self.starts.iter().copied().zip(ends) {
            for i in (from + k)..to {
                let (_, t, used) = &self.samples[i];
                let used_then = &self.samples[i - k].2;
                let m = &model[i - k];
                for &j in joints {
                    if used[j] && used_then[j] {
                        let s = &mut sums[j];
                        s[0] += m[j] * t[j];
                        s[1] += m[j] * m[j];
                        s[2] += t[j] * t[j];
                    }
                }
            }
        }
        let mut share = SVector::<f64, N>::repeat(1.0);
        for &j in joints {
            let [mt, mm, tt] = sums[j];
            if mm > 0.0 && tt > 0.0 {
                share[j] = (1.0 - mt * mt / (mm * tt)).max(0.0);
            }
        }
        share
    }

    /// What `model` `k` samples earlier leaves unexplained of the logged torque of `joints`.
    fn costs(&self, model: &[SVector<f64, N>], k: usize, joints: &[usize]) -> Cost {
        Cost::new(&self.shares(model, k, joints), joints)
    }

    /// The joints of `joints` whose own pure-delay fit (`curves`: the shares at each lag) is
    /// best at a lag inside the range (all of them if none is): a joint that fits better and
    /// better up to the longest lag says nothing of the delay (on the reallike `sensor_delay`
    /// session, the shoulder's, whose torque is mostly gravity the URDF has a few % wrong).
    fn informative(curves: &[SVector<f64, N>], joints: &[usize]) -> Vec<usize> {
        let lags = curves.len();
        let inside: Vec<usize> = joints
            .iter()
            .copied()
            .filter(|&j| {
                let best = (0..lags)
                    .min_by(|&a, &b| curves[a][j].total_cmp(&curves[b][j]))
                    .unwrap_or(0);
                best > 0 && best + 1 < lags
            })
            .collect();
        if inside.is_empty() {
            joints.to_vec()
        } else {
            inside
        }
    }

    /// The delay (up to `max_delay` s) and time constant (up to `max_time_constant` s, in
    /// steps of one period) that explain the logged torque of `joints` best; `None` without
    /// joints or samples.
    ///
    /// * The split of d + T is the one of highest likelihood, each joint with its own error
    ///   variance: the least sum of ln(unexplained share) over the [informative](Self::informative)
    ///   joints. The joints the model explains almost entirely (the base joint, which carries
    ///   no gravity) then decide it; the plain sum of the shares let the wrist's 2–6 % of model
    ///   error pull 40 ms + 20 ms to 53 + 6 ms. `start` is the single lag a cross-correlation
    ///   found: a smooth torque's phase fixes mostly d + T, so for each T the delays within
    ///   10 samples of `start` − T are tried, then the best is refined by coordinate descent.
    /// * A low-pass must earn its place ([`LOWPASS_EVIDENCE`]). Without one, the channel is a
    ///   pure delay: the one of least summed share, as before the split was fitted. The
    ///   likelihood's own pure delay follows the gravity-loaded joints late at 100 Hz: 120 ms
    ///   for the rehearsal's sensor of 86 + 12 ms (5 false alarms there), 110 ms with the
    ///   uninformative joints left out, where the summed share gives 100 ms (none).
    pub fn fit(
        &self,
        dt: f64,
        joints: &[usize],
        start: f64,
        max_delay: f64,
        max_time_constant: f64,
    ) -> Option<SensorResponse> {
        if joints.is_empty() || self.samples.is_empty() || !(dt > 0.0) {
            return None;
        }
        let lags = (max_delay / dt).round() as usize + 1;
        let steps = (max_time_constant / dt).round() as usize;
        let raw = self.smoothed(0.0, dt);
        // Every pure delay once: the summed share's best, the informative joints, and the
        // likelihood's best over them all come from these.
        let curves: Vec<SVector<f64, N>> =
            (0..lags).map(|c| self.shares(&raw, c, joints)).collect();
        let none = Cost::new(&curves[0], joints);
        if !(none.total > 0.0) {
            return None;
        }
        let totals: Vec<f64> = curves.iter().map(|c| Cost::new(c, joints).total).collect();
        let pure_k = (0..lags)
            .filter(|&k| totals[k].is_finite())
            .min_by(|&a, &b| totals[a].total_cmp(&totals[b]))
            .unwrap_or(0);
        let all = joints;
        let joints = &Self::informative(&curves, all);
        let likely_pure = curves
            .iter()
            .map(|c| Cost::new(c, joints))
            .fold(None::<Cost>, |a, c| match a {
                Some(a) if !c.more_likely_than(&a) => Some(a),
                _ => Some(c),
            })
            .unwrap_or(none);
        let lag = ((start / dt).round() as usize).min(lags - 1);
        let (mut best, mut k, mut s) = (self.costs(&raw, lag, joints), lag, 0usize);
        // Along the valley d + T ≈ the lag.
        for cand_s in 0..=steps {
            let model = self.smoothed(cand_s as f64 * dt, dt);
            let centre = lag as i64 - cand_s as i64;
            for cand_k in (centre - 10).max(0)..=(centre + 10).min(lags as i64 - 1) {
                let c = self.costs(&model, cand_k as usize, joints);
                if c.more_likely_than(&best) {
                    (best, k, s) = (c, cand_k as usize, cand_s);
                }
            }
        }
        // Refined: the time constant for this delay, then the delay for it.
        for _ in 0..2 {
            let mut moved = false;
            for cand in 0..=steps {
                let c = self.costs(&self.smoothed(cand as f64 * dt, dt), k, joints);
                if c.more_likely_than(&best) {
                    (best, s, moved) = (c, cand, true);
                }
            }
            let model = self.smoothed(s as f64 * dt, dt);
            for cand in 0..lags {
                let c = self.costs(&model, cand, joints);
                if c.more_likely_than(&best) {
                    (best, k, moved) = (c, cand, true);
                }
            }
            if !moved {
                break;
            }
        }
        // The evidence against the likelihood's own best pure delay.
        if s == 0 || !best.explains_more_than(&likely_pure, LOWPASS_EVIDENCE) {
            (k, s) = (pure_k, 0);
        }
        let fitted = self.costs(&self.smoothed(s as f64 * dt, dt), k, all);
        Some(SensorResponse {
            delay: k as f64 * dt,
            time_constant: s as f64 * dt,
            ratio: (fitted.total / none.total).sqrt(),
        })
    }
}

/// What one (d, T) leaves unexplained.
#[derive(Clone, Copy, Debug)]
struct Cost {
    /// Σ ln(share) over the joints: minus the log-likelihood with each joint's own error
    /// variance, up to constants.
    log_shares: f64,
    /// Σ share over the joints.
    total: f64,
    /// How many joints.
    joints: usize,
}

impl Cost {
    /// A share below this is taken as this: a joint the model explains to rounding cannot
    /// outweigh the others without limit.
    const FLOOR: f64 = 1e-9;

    fn new<const N: usize>(share: &SVector<f64, N>, joints: &[usize]) -> Self {
        Self {
            log_shares: joints.iter().map(|&j| share[j].max(Self::FLOOR).ln()).sum(),
            total: joints.iter().map(|&j| share[j]).sum(),
            joints: joints.len(),
        }
    }

    fn more_likely_than(&self, other: &Self) -> bool {
        self.log_shares < other.log_shares
    }

    /// Does this leave, per joint on the geometric mean, at least `fraction` less
    /// unexplained than `other`?
    fn explains_more_than(&self, other: &Self, fraction: f64) -> bool {
        let per_joint = (self.log_shares - other.log_shares) / self.joints.max(1) as f64;
        per_joint <= (1.0 - fraction).ln()
    }
}

//! Deterministic pseudo-random UR5 states for the benchmarks (q ∈ [−π, π), q̇ ∈ [−2, 2)), the
//! distribution of the Pinocchio baseline in `shared/bench/`.

use nalgebra::SVector;

/// A small xorshift generator: reproducible without a dependency.
pub struct Xorshift(u64);

impl Xorshift {
    /// A generator from a non-zero seed.
    pub fn new(seed: u64) -> Self {
        Self(seed.max(1))
    }

    /// A uniform sample in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// `n` states (q, q̇, τ).
#[allow(clippy::type_complexity)]
pub fn states(n: usize) -> Vec<(SVector<f64, 6>, SVector<f64, 6>, SVector<f64, 6>)> {
    let mut rng = Xorshift::new(0x5eed);
    (0..n)
        .map(|_| {
            let q =
                SVector::from_fn(|_, _| rng.uniform(-std::f64::consts::PI, std::f64::consts::PI));
            let qd = SVector::from_fn(|_, _| rng.uniform(-2.0, 2.0));
            let tau = SVector::from_fn(|_, _| rng.uniform(-20.0, 20.0));
            (q, qd, tau)
        })
        .collect()
}

//! Durations measured on sample times.
//!
//! Sample times are sums or products of a period, so a duration that is a whole number of
//! periods (a 50 ms hold at 100 Hz, a 30 ms isolation window) ends on a sample only up to float
//! rounding, and rounding would decide whether that sample counts: the same log with its time in
//! milliseconds or in seconds would settle a joint or close a window one sample apart. A
//! duration is therefore taken as reached [`SLACK`] before its end, far less than any sampling
//! period and far more than the rounding of a time stamp (2.4e-7 s even at Unix time in f64).

use crate::scalar::Scalar;

/// How early a duration counts as reached, s (10 µs: a tenth of a 10 kHz period).
pub const SLACK: f64 = 1e-5;

/// Has `elapsed` reached `duration` (both s)?
#[inline]
pub fn reached<T: Scalar>(elapsed: T, duration: T) -> bool {
    elapsed >= duration - T::of_f64(SLACK)
}

/// Is `elapsed` still within `duration` (both s), its end included?
#[inline]
pub fn within<T: Scalar>(elapsed: T, duration: T) -> bool {
    elapsed <= duration + T::of_f64(SLACK)
}

#[cfg(test)]
mod tests {
    use super::{reached, within};

    /// A hold of 5 periods at 100 Hz is reached on the 5th sample whether the times are
    /// seconds as a CSV writes them (4.52) or milliseconds scaled (4520 × 0.001 =
    /// 4.5200000000000005), and on no sample before.
    #[test]
    fn a_whole_number_of_periods_is_reached_on_its_sample_whatever_the_rounding() {
        let from_seconds = |k: i64| {
            format!("{:.2}", 4.47 + 0.01 * k as f64)
                .parse::<f64>()
                .unwrap()
        };
        let from_millis = |k: i64| (4470 + 10 * k) as f64 * 0.001;
        for time in [&from_seconds as &dyn Fn(i64) -> f64, &from_millis] {
            let start = time(0);
            for k in 1..=4 {
                assert!(!reached(time(k) - start, 0.05), "sample {k}");
                assert!(within(time(k) - start, 0.05), "sample {k}");
            }
            assert!(reached(time(5) - start, 0.05));
            assert!(within(time(5) - start, 0.05));
            assert!(!within(time(6) - start, 0.05));
        }
        assert!(reached(0.0, 0.0) && within(0.0, 0.0));
    }
}

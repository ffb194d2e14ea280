//! sin and cos of a joint angle inline, for the kinematics that every sample runs.
//!
//! Through the C library they are a call per joint (glibc's `sincos` also saves and restores
//! the rounding mode), about a seventh of a monitor step. Here, for `f64`:
//!
//! * Cody–Waite reduction x = k·π/2 + r, |r| ≤ π/4, with π/2 = P₁ + P₂ + P₃ where P₁ and P₂
//!   have 12 significant bits, so k·P₁ and k·P₂ are exact for |k| < 2⁴¹ and x − k·P₁ is exact
//!   (Sterbenz); k is rounded by adding and removing 1.5·2⁵²;
//! * sin r = r + r³·S(r²) and cos r = 1 − r²/2 + r⁴·C(r²) with degree-5 polynomials S and C
//!   fitted here by weighted least squares on 400 Chebyshev nodes of [0, (π/4)²] in 200-bit
//!   arithmetic (`mpmath`): the fits' own errors are below 2e-18, far under half an ulp;
//! * the quadrant k mod 4 swaps the pair and flips signs with bit operations, without branches.
//!
//! Within 2 ulp of 1 of the C library on |x| ≤ [`REDUCTION_LIMIT`] (`sin_cos_matches_the_c_library`).
//! Larger angles (over 1.6·10⁵ turns), infinities and NaN go to the library.

use core::f64::consts::FRAC_2_PI;

/// Largest |x| reduced here, rad; beyond it the library's `sin_cos` is used.
pub const REDUCTION_LIMIT: f64 = 1.0e6;

const PIO2_1: f64 = 1.5703125;
const PIO2_2: f64 = 4.837_512_969_970_703e-4;
const PIO2_3: f64 = 7.549_789_954_891_882e-8;

const S: [f64; 6] = [
    -0.166_666_666_666_665_96,
    0.008_333_333_333_315_986,
    -0.000_198_412_698_256_409_48,
    2.755_731_246_415_507e-6,
    -2.505_058_976_371_289_6e-8,
    1.588_806_573_701_048_4e-10,
];
const C: [f64; 6] = [
    0.041_666_666_666_666_595,
    -0.001_388_888_888_887_362,
    2.480_158_728_920_656_7e-5,
    -2.755_731_428_116_714_3e-7,
    2.087_571_449_318_443_4e-9,
    -1.135_923_037_716_418e-11,
];

/// (sin, cos) of each angle: inline when every angle is within [`REDUCTION_LIMIT`] (one
/// test for all, so the inline path has no call in it), the library's otherwise.
#[inline]
pub fn sin_cos_many<const N: usize>(x: &[f64; N]) -> [(f64, f64); N] {
    // `!(|x| <= limit)` is also true for NaN and infinities.
    if x.iter().all(|v| v.abs() <= REDUCTION_LIMIT) {
        core::array::from_fn(|i| sin_cos_reduced(x[i]))
    } else {
        library(x)
    }
}

/// (sin x, cos x) for |x| ≤ [`REDUCTION_LIMIT`] (what [`sin_cos_many`] computes for each angle
/// when all are within it). Branch-free, so a loop over SIMD lanes vectorizes; beyond the limit
/// the reduction loses accuracy, so callers test the range first.
#[inline(always)]
pub fn sin_cos_reduced(x: f64) -> (f64, f64) {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5·2⁵²
    let k = (x * FRAC_2_PI + MAGIC) - MAGIC;
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let z = r * r;
    let z2 = z * z;
    // Two halves of each polynomial in parallel (Estrin), for a shorter dependency chain.
    let ps = (S[0] + z * S[1] + z2 * S[2]) + z2 * z * (S[3] + z * S[4] + z2 * S[5]);
    let pc = (C[0] + z * C[1] + z2 * C[2]) + z2 * z * (C[3] + z * C[4] + z2 * C[5]);
    let s = r + r * z * ps;
    let c = (1.0 - 0.5 * z) + z2 * pc;
    let q = (k as i64) as u64;
    // Odd quadrants swap sin and cos; sin is negative in quadrants 2, 3, cos in 1, 2.
    let swap = (q & 1).wrapping_neg();
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sin = (cb & swap) | (sb & !swap);
    let cos = (sb & swap) | (cb & !swap);
    let sin = sin ^ ((q & 2) << 62);
    let cos = cos ^ ((q.wrapping_add(1) & 2) << 62);
    (f64::from_bits(sin), f64::from_bits(cos))
}

/// The library's, out of line: the call clobbers every vector register, which the inline path
/// should not have to plan for.
#[cold]
#[inline(never)]
fn library<const N: usize>(x: &[f64; N]) -> [(f64, f64); N] {
    core::array::from_fn(|i| nalgebra::ComplexField::sin_cos(x[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the C library (what `f64::sin_cos` calls) on 4 million angles in [−1000, 1000]
    /// rad, the quadrant boundaries k·π/4 and their neighbours for |k| ≤ 1300, tiny angles and
    /// ±0: within 2 ulp of 1 and never non-finite (sin(−0) comes out +0, which no kinematics
    /// tells apart). Outside the reduced range and for non-finite angles, the library's values.
    #[test]
    fn sin_cos_matches_the_c_library() {
        let mut angles: Vec<f64> = (0..4_000_000)
            .map(|i| -1000.0 + 2000.0 * i as f64 / 4e6)
            .collect();
        for k in -1300..=1300 {
            let b = k as f64 * core::f64::consts::FRAC_PI_4;
            angles.extend([b, b.next_up(), b.next_down()]);
        }
        angles.extend([
            1e-300,
            -1e-20,
            1e-8,
            3e5,
            -7.5e5,
            REDUCTION_LIMIT,
            -REDUCTION_LIMIT,
        ]);
        let sin_cos = |x: f64| sin_cos_many(&[x])[0];
        let mut worst = 0.0f64;
        for &x in &angles {
            let (s, c) = sin_cos(x);
            let (es, ec) = x.sin_cos();
            let err = (s - es).abs().max((c - ec).abs());
            assert!(err.is_finite(), "x = {x}: sin {s}, cos {c}");
            worst = worst.max(err);
        }
        assert!(worst <= 2.0 * f64::EPSILON, "worst error {worst:e}");
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(-0.0), (0.0, 1.0));
        for x in [1.5e6, -2e7, 1e300] {
            assert_eq!(sin_cos(x), x.sin_cos());
        }
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(x);
            assert!(s.is_nan() && c.is_nan(), "{x}");
        }
        // One angle out of range sends all to the library; the others keep their values.
        let many = sin_cos_many(&[0.3, 2e6, -1.2]);
        assert_eq!(
            many,
            [0.3f64.sin_cos(), 2e6f64.sin_cos(), (-1.2f64).sin_cos()]
        );
        let inline = sin_cos_many(&[0.3, -1.2]);
        assert!((inline[0].0 - many[0].0).abs() <= 2.0 * f64::EPSILON);
    }
}

//! Which link was hit (paper Eq. 32–33): a force on link i produces torque only at joints
//! 1..=i, so scanning from the tip, link i is the collided one when |τ_cf,i| > N_i and
//! |τ_cf,i+1| ≤ N_{i+1}. Links are numbered 1..=N as in the paper (link i moves with joint i).

/// The collided link (1-based) from the per-joint exceedances, or `None` if no joint exceeds.
#[inline]
pub fn isolate<const N: usize>(exceeded: &[bool; N]) -> Option<usize> {
    // From the tip: the most distal exceeding joint; the joint beyond it (if any) is below
    // its threshold by construction of the scan.
    (0..N).rev().find(|&i| exceeded[i]).map(|i| i + 1)
}

#[cfg(test)]
mod tests {
    use super::isolate;

    #[test]
    fn scans_from_the_tip() {
        assert_eq!(isolate(&[false; 6]), None);
        // A force on link 3 shows on joints 1–3 (joint 1 may stay below its threshold).
        assert_eq!(isolate(&[false, true, true, false, false, false]), Some(3));
        assert_eq!(isolate(&[true, false, false, false, false, false]), Some(1));
        assert_eq!(isolate(&[true, true, true, true, true, true]), Some(6));
    }
}

//! A short, stable name for an arm's parameters: what a calibration records, so that its
//! settings are never run on another arm.

use observer_core::Scalar;

use super::{JointKind, SerialChain};

impl<T: Scalar, const N: usize> SerialChain<T, N> {
    /// FNV-1a (64 bit) over every kinematic and inertial parameter (the armature where it is
    /// not zero) and gravity, each written with 9 significant digits: the same arm gives the
    /// same value whether it was embedded at compile time or read from its URDF (an ulp apart),
    /// while a UR10 and a UR5, or a URDF with one mass changed in its 9th digit, differ.
    /// Written as 16 hex digits.
    pub fn fingerprint(&self) -> String {
        let mut text = String::new();
        let value = |text: &mut String, v: T| {
            // Zero has one spelling (no "-0").
            let v = v.as_f64();
            let v = if v == 0.0 { 0.0 } else { v };
            text.push_str(&format!("{v:.8e};"));
        };
        for j in &self.joints {
            text.push(match j.kind {
                JointKind::Revolute => 'R',
                JointKind::Prismatic => 'P',
            });
            for v in j
                .rotation
                .iter()
                .chain(j.translation.iter())
                .chain(j.axis.iter())
            {
                value(&mut text, *v);
            }
            value(&mut text, j.mass);
            for v in j.com.iter().chain(j.inertia.iter()) {
                value(&mut text, *v);
            }
            // Only where there is one: a URDF has none, and the arms recorded before the field
            // keep their fingerprints.
            if j.armature != T::zero() {
                text.push('A');
                value(&mut text, j.armature);
            }
        }
        for v in self.gravity.iter() {
            value(&mut text, *v);
        }
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in text.bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        format!("{h:016x}")
    }
}

#[cfg(test)]
mod tests {
    use crate::model::builtin;

    /// The built-in UR5 and the same URDF read at run time are one arm; the UR10 and a UR5
    /// with one body 1 g heavier are others.
    #[test]
    fn one_arm_one_fingerprint() {
        let text = include_str!("../../../urdf/ur5_robot.urdf");
        let read = crate::model::chain::SerialChain::<f64, 6>::from_urdf_str(text).unwrap();
        assert_eq!(read.fingerprint(), builtin::UR5.fingerprint());
        assert_ne!(builtin::UR10.fingerprint(), builtin::UR5.fingerprint());
        let mut heavier = builtin::UR5;
        heavier.joints[3].mass += 1e-3;
        assert_ne!(heavier.fingerprint(), builtin::UR5.fingerprint());
        assert_eq!(builtin::UR5.fingerprint().len(), 16);
    }

    /// A zero armature leaves the fingerprint as it was before the field existed (the value
    /// the code of bb8978e gives the built-in UR5), so recorded identities still match; a
    /// non-zero one makes another arm.
    #[test]
    fn armature_changes_the_fingerprint_only_where_it_is_not_zero() {
        assert_eq!(builtin::UR5.fingerprint(), "71943b3784806ca3");
        let mut geared = builtin::UR5;
        geared.joints[1].armature = 0.4;
        assert_ne!(geared.fingerprint(), builtin::UR5.fingerprint());
    }
}

//! `friction.toml`: what `tauwatch identify-friction` found per joint, and the model the
//! observer compensates with.

use std::path::Path;

use robots::model::friction::{PaperFrictionParams, SmoothStribeck, StribeckParams};
use serde::{Deserialize, Serialize};

use super::{read_toml, SettingsError};

/// The friction law a joint is compensated with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionModelKind {
    /// F_c sgn(q̇) + F_v q̇ (the linear fit).
    CoulombViscous,
    /// Eq. 36, sgn(q̇)(λ₁ + λ₂|q̇| + λ₃e^{−λ₄|q̇|}) (needs `stribeck`).
    Stribeck,
}

/// One joint of `friction.toml`: the fits of its sweeps and the model kept (not the core's
/// `JointFriction` trait, which a friction model implements).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointFrictionFit {
    /// Joint, 1-based.
    pub joint: usize,
    /// The sweeps it was identified from.
    #[serde(default)]
    pub logs: Vec<String>,
    /// The model kept.
    pub model: FrictionModelKind,
    /// F_c, N·m.
    pub coulomb: f64,
    /// F_v, N·m·s/rad.
    pub viscous: f64,
    /// RMS of the linear fit, N·m.
    pub rms_linear: f64,
    /// Eq. 36 λ₁..λ₄ (N·m, N·m·s/rad, N·m, s/rad), if fitted.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "observer_core::serde_array::vector::option"
    )]
    pub stribeck: Option<nalgebra::Vector4<f64>>,
    /// RMS of the Eq. 36 fit, N·m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rms_stribeck: Option<f64>,
    /// Velocity levels used.
    pub levels: usize,
}

impl JointFrictionFit {
    /// The compensation law of this joint.
    pub fn params(&self) -> StribeckParams<f64> {
        match (self.model, self.stribeck) {
            (FrictionModelKind::Stribeck, Some(l)) => {
                let [lambda1, lambda2, lambda3, lambda4]: [f64; 4] = l.into();
                PaperFrictionParams {
                    lambda1,
                    lambda2,
                    lambda3,
                    lambda4,
                }
                .to_stribeck()
            }
            _ => StribeckParams {
                coulomb: self.coulomb,
                viscous: self.viscous,
                ..StribeckParams::zero()
            },
        }
    }
}

/// `friction.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionFile {
    /// Per joint.
    pub joint: Vec<JointFrictionFit>,
}

impl FrictionFile {
    /// Reads and checks a friction file for a 6-joint arm: joints in 1..=6, each at most once,
    /// `stribeck` given where the model is `stribeck`, and every law passive
    /// ([`StribeckParams::validate`]).
    ///
    /// # Errors
    /// [`SettingsError`] naming the file, the joint and the key.
    pub fn read(path: &Path) -> Result<Self, SettingsError> {
        let f: Self = read_toml(path)?;
        f.validate(path)?;
        Ok(f)
    }

    /// The checks of [`FrictionFile::read`]; `path` names the file in errors.
    ///
    /// # Errors
    /// [`SettingsError::Invalid`] naming the file, the joint and the key.
    pub fn validate(&self, path: &Path) -> Result<(), SettingsError> {
        let invalid = |key: String, message: String| SettingsError::Invalid {
            file: path.into(),
            key,
            message,
        };
        let mut seen = [false; 6];
        for j in &self.joint {
            if !(1..=6).contains(&j.joint) {
                return Err(invalid(
                    format!("joint {}", j.joint),
                    "expected a joint in 1..=6".into(),
                ));
            }
            if std::mem::replace(&mut seen[j.joint - 1], true) {
                return Err(invalid(
                    format!("joint {}", j.joint),
                    "given twice: one [[joint]] per joint".into(),
                ));
            }
            if j.model == FrictionModelKind::Stribeck && j.stribeck.is_none() {
                return Err(invalid(
                    format!("joint {} model", j.joint),
                    "stribeck needs a stribeck = [λ1, λ2, λ3, λ4] key".into(),
                ));
            }
            if let Err(e) = j.params().validate(j.joint) {
                return Err(invalid(format!("joint {}", j.joint), e.to_string()));
            }
        }
        Ok(())
    }

    /// The compensation model (joints not in the file without friction), the sign smoothed
    /// over `epsilon` rad/s.
    pub fn model(&self, epsilon: f64) -> SmoothStribeck<f64, 6> {
        let mut m = SmoothStribeck::none(epsilon);
        for j in &self.joint {
            m.joints[j.joint - 1] = j.params();
        }
        m
    }

    /// The file's text, a comment per key ([`super::docs`]).
    ///
    /// # Errors
    /// What `toml_edit` reports for a value TOML cannot hold.
    pub fn to_toml(&self) -> Result<String, toml_edit::ser::Error> {
        super::docs::commented(
            self,
            "tauwatch friction model, written by `tauwatch identify-friction` (paper Sect. 4.2).\n\
             Per joint: Eq. 40 on each constant-velocity level (half the forward − backward mean torque),\n\
             then Coulomb + viscous by linear least squares and Eq. 36 by Levenberg–Marquardt.",
            super::docs::FRICTION_FILE,
        )
    }
}

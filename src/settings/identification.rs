//! What the calibration identifies beyond the model correction and the thresholds: the
//! switches a user chooses, one type for the command line, Python and `[calibration] options`.

use serde::{Deserialize, Serialize};

/// The calibration's choices. Each field is one switch of `tauwatch calibrate` (clap) and
/// one keyword of Python's `calibrate`, and the file records them in `[calibration] options`.
#[derive(clap::Args, Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IdentificationOptions {
    /// Also calibrate the start-of-motion correction (Eq. 34) from the motion onsets.
    #[arg(long)]
    pub startup: bool,
    /// Identify a gain and sign per joint of the logged torque (motor currents converted with
    /// published constants), report it, and write it as `[input] torque_gain`.
    #[arg(long)]
    pub identify_torque_gain: bool,
    /// Find the torque channel's delay after the state (a late torque sensor) by
    /// cross-correlation, calibrate on the realigned logs, and write it as
    /// `[input] torque_delay`.
    #[arg(long)]
    pub identify_torque_delay: bool,
    /// Look for an unmodelled payload (a tool) on the last body: its mass and centre of mass
    /// are corrected with a prior of 10 kg instead of 10 % of the URDF's, and reported.
    #[arg(long)]
    pub identify_payload: bool,
    /// Identify each joint's rotor inertia (armature: gear ratio² × the motor's rotor inertia,
    /// which a URDF lacks), report it, and write it in `[model] armature`.
    #[arg(long)]
    pub identify_armature: bool,
    /// Identify the drives' torque ripple at once and twice per motor revolution on these
    /// gears (motor revolutions per joint revolution, one value per joint), and write it as
    /// `[ripple]`.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub ripple_gear_ratio: Option<Vec<f64>>,
    /// Grow N1 by this many standard deviations of the model's torque at rest at each pose
    /// (`[model_spread]`: what the logs left unknown of gravity and the offsets), so that N1
    /// holds at poses the logs did not visit; 0: not at all. `auto` (the default): 4 on the
    /// joints where 4 of them away from the logs' poses exceed the joint's smallest N1, none on
    /// the others.
    #[arg(long, default_value = "auto", value_name = "SIGMAS|auto", value_parser = spread_sigmas)]
    pub spread_sigmas: SpreadSigmas,
}

impl Default for IdentificationOptions {
    fn default() -> Self {
        Self {
            startup: false,
            identify_torque_gain: false,
            identify_torque_delay: false,
            identify_payload: false,
            identify_armature: false,
            ripple_gear_ratio: None,
            spread_sigmas: SpreadSigmas::Auto,
        }
    }
}

/// `--spread-sigmas`: `auto` or a number ≥ 0.
pub fn spread_sigmas(s: &str) -> Result<SpreadSigmas, String> {
    if s == "auto" {
        return Ok(SpreadSigmas::Auto);
    }
    match s.parse::<f64>() {
        Ok(u) if u.is_finite() && u >= 0.0 => Ok(SpreadSigmas::Fixed(u)),
        _ => Err(format!("{s}: expected `auto` or a number ≥ 0")),
    }
}

/// How many standard deviations of the model's rest-torque spread N1 grows by: `"auto"` or a
/// number in a settings file.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "SpreadSigmasText", into = "SpreadSigmasText")]
pub enum SpreadSigmas {
    /// [`SPREAD_SIGMAS`](observer_core::thresholds::SPREAD_SIGMAS) on the joints where the logs
    /// leave the model uncertain enough, away from their poses, to cross that joint's smallest
    /// N1 ([`spread_matters`](crate::workflow::spread_matters)), none on the others: a short log that stays in one part of the
    /// work space gets thresholds that hold beyond it, and a joint whose N1 already covers the
    /// model's uncertainty (heavy friction) keeps its sensitivity.
    Auto,
    /// This many (0: none).
    Fixed(f64),
}

/// [`SpreadSigmas`] as a settings file writes it.
#[derive(Serialize, Deserialize)]
#[serde(untagged)]
enum SpreadSigmasText {
    Number(f64),
    Name(String),
}

impl From<SpreadSigmas> for SpreadSigmasText {
    fn from(s: SpreadSigmas) -> Self {
        match s {
            SpreadSigmas::Auto => Self::Name("auto".into()),
            SpreadSigmas::Fixed(u) => Self::Number(u),
        }
    }
}

impl TryFrom<SpreadSigmasText> for SpreadSigmas {
    type Error = String;
    fn try_from(t: SpreadSigmasText) -> Result<Self, String> {
        match t {
            SpreadSigmasText::Name(n) => spread_sigmas(&n),
            SpreadSigmasText::Number(u) => spread_sigmas(&u.to_string()),
        }
    }
}

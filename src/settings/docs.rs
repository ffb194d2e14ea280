//! The one key → doc table of each settings file, and the writer that puts each doc beside its
//! key. A settings file is serialized from the library's types (`toml_edit`), then every table
//! gets its doc as a comment line above it and every key its doc after it. Adding an option to
//! a library type is that field and one line here; `tests/settings.rs` fails on a written key
//! without a doc (and on a doc whose key no longer exists).
//!
//! Keys are dotted paths (`supervisor.isolation.window`); the entries of an array of tables
//! share the array's path (`friction.joints.coulomb`).

use serde::Serialize;
use toml_edit::{DocumentMut, Item, Table};

/// `detector.toml`.
pub const DETECTOR_FILE: &[(&str, &str)] = &[
    ("dt", "sample period of the logs, s"),
    ("robot", "the arm model: exactly one of builtin and urdf"),
    ("robot.builtin", "ur5, ur10 or puma560"),
    ("robot.urdf", "URDF file, relative to this file's folder"),
    ("robot.identity", "the arm these settings were calibrated on: observe refuses another"),
    ("robot.identity.name", "the built-in arm's name or the URDF's <robot name>"),
    ("robot.identity.fingerprint", "the arm's kinematic and inertial parameters, hashed (SerialChain::fingerprint)"),
    ("filters", "paper Sect. 5.2–5.3"),
    ("filters.lpob_hz", "LPOB cut-off K/2π, Hz"),
    ("filters.bpob_low_hz", "BPOB lower edge K2/2π (human contact lies below), Hz"),
    ("filters.bpob_high_hz", "BPOB upper edge K1/2π, Hz"),
    ("filters.impact_band_hz", "corner of the impact band's extra high-pass on the BPOB, Hz"),
    ("friction", "compensation F = sgn(q̇)(F_c + F_v|q̇| + F_s e^(−|q̇/q̇_s|^σ)), sgn smoothed as tanh(q̇/ε)"),
    ("friction.epsilon", "ε: velocity over which sgn(q̇) is smoothed, rad/s: one number, or one per joint (calibrate identifies it per joint)"),
    ("friction.joints", "joint"),
    ("friction.joints.coulomb", "F_c, N·m"),
    ("friction.joints.offset", "optional: a constant torque F_o the joint's channel carries whatever the motion (a sensor's bias), N·m; default 0"),
    ("friction.joints.viscous", "F_v, N·m·s/rad"),
    ("friction.joints.stribeck", "F_s (Eq. 36 λ3), N·m"),
    ("friction.joints.stribeck_velocity", "q̇_s (1/λ4), rad/s"),
    ("friction.joints.shape", "σ, dimensionless"),
    ("payload", "optional: a tool on the last body the calibration did not have (a tool change)"),
    ("payload.mass", "kg"),
    ("payload.com", "centre of mass in the last body's frame, m"),
    ("payload.inertia", "about the centre of mass, kg·m²: xx, yy, zz, xy, xz, yz (0: a point mass)"),
    ("model", "optional: inertial parameters corrected from the collision-free logs (replace the URDF's)"),
    ("model.bodies", "body"),
    ("model.bodies.mass", "kg"),
    ("model.bodies.com", "centre of mass in the body's frame, m"),
    ("model.bodies.inertia", "about the centre of mass: xx, yy, zz, xy, xz, yz, kg·m²"),
    ("model_spread", "optional: what the calibration left unknown of the torque at rest G(q) + F_o, as directions v_k of its posterior covariance; N1 grows by lpob_envelope.spread × σ(q), σ_i(q) = √(Σ_k (torque of v_k on joint i at q)²) (robots::dynamics::rest_torque_spread)"),
    ("model_spread.directions", "direction (largest first; unused ones zero)"),
    ("model_spread.directions.mass", "δm per body, kg"),
    ("model_spread.directions.moment_x", "δh_x per body, its first moment in its frame, kg·m"),
    ("model_spread.directions.moment_y", "δh_y per body, kg·m"),
    ("model_spread.directions.moment_z", "δh_z per body, kg·m"),
    ("model_spread.directions.offset", "δF_o per joint, N·m"),
    ("model_spread.directions.gain", "optional: δκ/κ per joint, the relative error of the identified torque gain (its torque at q is −G_j(q) times it); default 0"),
    ("model.armature", "optional: each joint's rotor inertia as seen at the joint (gear ratio² × rotor inertia), kg·m² (≥ 0; default none)"),
    ("ripple", "optional: the drives' torque ripple R_j = s1·sin θ + c1·cos θ + s2·sin 2θ + c2·cos 2θ, θ = gear_ratio·q_j, added to the model (robots::model::ripple)"),
    ("ripple.gear_ratio", "motor revolutions per joint revolution"),
    ("ripple.sin1", "s1 per joint, N·m"),
    ("ripple.cos1", "c1 per joint, N·m"),
    ("ripple.sin2", "s2 per joint, N·m (twice per motor revolution)"),
    ("ripple.cos2", "c2 per joint, N·m"),
    ("supervisor", "distinction (Sect. 4.3), episodes, joint states, isolation, reactions"),
    ("supervisor.impact_ratio", "a collision needs impact band ≥ this × LPOB on the joint"),
    ("supervisor.upgrade_window", "a contact younger than this that turns into a collision is that collision, s"),
    ("supervisor.release_fraction", "an episode ends once every LPOB stays below this × N1 …"),
    ("supervisor.release_time", "… for this long, s"),
    ("supervisor.onset_fraction", "a collision starts where its impact band first exceeded this × N2"),
    ("supervisor.warmup", "detection armed this long after the first sample, s"),
    ("supervisor.pause_after", "a contact pauses the task after this long, s"),
    ("supervisor.resume_after", "the task resumes this long after the contact went, s"),
    ("supervisor.reaction", "on a collision: stop or retreat"),
    ("supervisor.lpob_thresholds", "N1 on the LPOB per joint and joint state (Eq. 32), N·m"),
    ("supervisor.lpob_thresholds.rest", "while the joint rests or just started/stopped"),
    ("supervisor.lpob_thresholds.moving", "while the joint moves"),
    ("supervisor.lpob_envelope", "N1 grows with the arm's state: N1 = max(lpob_thresholds, A + speed·|q̇| + dynamic·D + change·Δ + gravity·|G| + spread·σ(q)) (observer_core::envelope)"),
    ("supervisor.lpob_envelope.rest", "A while the joint rests or just started/stopped, N·m"),
    ("supervisor.lpob_envelope.moving", "A while the joint moves, N·m"),
    ("supervisor.lpob_envelope.speed", "N·m per rad/s of the joint's speed"),
    ("supervisor.lpob_envelope.dynamic", "N·m per N·m of the held dynamic torque |f*(Mq̈+Cq̇)|"),
    ("supervisor.lpob_envelope.change", "N·m per N·m of the model torque's change over `hold` (a late torque channel)"),
    ("supervisor.lpob_envelope.gravity", "N·m per N·m of the joint's gravity torque"),
    ("supervisor.lpob_envelope.spread", "optional: N·m per N·m of σ(q), the model's rest torque's standard deviation at the pose ([model_spread]); default 0"),
    ("supervisor.lpob_envelope.hold", "time constant of the dynamic torque's hold and of the change, s"),
    ("supervisor.impact_thresholds", "N2 on the impact band per joint and joint state, N·m"),
    ("supervisor.impact_thresholds.rest", "while the joint rests or just started/stopped"),
    ("supervisor.impact_thresholds.moving", "while the joint moves"),
    ("supervisor.joint_states", "when a joint counts as resting (selects the thresholds)"),
    ("supervisor.joint_states.standstill_speed", "a joint slower than this rests, rad/s"),
    ("supervisor.joint_states.transition_hold", "rest thresholds stay this long after a joint starts or stops, s"),
    ("supervisor.isolation", "how the link is decided (Eq. 32–33)"),
    ("supervisor.isolation.window", "longest isolation window after a collision, s"),
    ("supervisor.isolation.margin", "a joint carries the event above this × N1 …"),
    ("supervisor.isolation.relative", "… with at least this fraction of the largest peak (contacts) …"),
    ("supervisor.isolation.collision_relative", "… (collisions) …"),
    ("supervisor.isolation.min_torque", "… and at least this torque, N·m"),
    ("startup", "optional: Eq. 34, Δτ = a·W + b·G for `window` s after the arm leaves rest"),
    ("startup.a", "a per joint, dimensionless"),
    ("startup.b", "b per joint, rad/s²"),
    ("startup.w", "W: the drives' breakaway torque (identified Coulomb friction), N·m"),
    ("startup.g", "G: joint inertia M_ii at the onsets, kg·m²"),
    ("startup.window", "s"),
    ("startup.standstill_speed", "the arm rests while every |q̇_i| is below this, rad/s"),
    ("input", "optional: the log layout (csv, rtde, custom)"),
    ("input.format", "csv, rtde or custom"),
    ("input.delimiter", "custom: one character, space, tab, or blanks (runs of spaces and tabs)"),
    ("input.header", "custom: false when the first line is data (columns named \"1\", \"2\", …)"),
    ("input.time", "custom: the time column"),
    ("input.time_scale", "custom: s per time unit"),
    ("input.q", "custom: position columns ({j} 1-based, {i} 0-based joint index)"),
    ("input.qd", "custom: velocity columns (absent: derived from q)"),
    ("input.tau", "custom: torque columns"),
    ("input.current", "custom: motor current columns"),
    ("input.motor", "the drives of a log of motor currents: τ = n_har · K_dri · i_m"),
    ("input.motor.gear_ratio", "n_har per joint"),
    ("input.motor.torque_constant", "K_dri per joint, N·m/A (negative flips a joint's sign)"),
    ("input.dt_tolerance", "largest relative deviation of a time step"),
    ("input.resample", "s: logs are linearly interpolated onto this period"),
    ("input.reorder_window", "rows held to sort rows a logger wrote out of time order (1024)"),
    ("input.angle_unit", "unit of q and q̇ in the log: rad (default) or deg"),
    ("input.q_sign", "per joint, ±1: the log's joint direction against the model's"),
    ("input.q_offset", "per joint, rad: q = sign·unit·q_log + offset"),
    ("input.torque_delay", "s: the torque channel's delay after the state (a late torque sensor)"),
    ("input.torque_lowpass", "s: the torque channel's first-order time constant (a torque sensor's smoothing); the model's side passes through the same low-pass"),
    ("input.torque_gain", "per joint, multiplies the logged torque: a wrong or flipped constant's correction"),
    ("input.effort", "torque (N·m, default) or current (motor currents, A, through [input.motor])"),
    ("input.topic", "a ROS 2 bag's sensor_msgs/msg/JointState topic (/joint_states)"),
    ("input.bag_time", "a ROS 2 bag's clock: header (the message stamp, default) or log (the recorder's)"),
    ("limits", "optional: a sample beyond these is a fault; calibrate writes them where its logs went beyond the arm's description's limits (3 × the logs' peak); absent: the description's (3 × its <limit>)"),
    ("limits.max_velocity", "largest credible |q̇| per joint, rad/s"),
    ("limits.max_torque", "largest credible |τ| per joint, N·m (of the torque, after input.torque_gain)"),
    ("stuck", "optional: the most repeats in a row of a bit-identical value per channel; one more is a stuck channel (the observers stop until it changes). calibrate writes 2 × the longest run in its logs + 2; absent: no check"),
    ("stuck.position", "per joint, samples"),
    ("stuck.velocity", "per joint, samples"),
    ("stuck.torque", "per joint, samples (of the torque or current)"),
    ("calibration", "information: what the thresholds leave on the calibration logs (threshold ÷ largest value seen)"),
    ("calibration.logs", "the logs calibrated on"),
    ("calibration.lpob_margin_rest", "N1 ÷ collision-free LPOB peak, at rest"),
    ("calibration.lpob_margin_moving", "N1 ÷ collision-free LPOB peak, moving"),
    ("calibration.impact_margin_rest", "N2 ÷ collision-free and push impact-band peak, at rest"),
    ("calibration.impact_margin_moving", "N2 ÷ collision-free and push impact-band peak, moving"),
    ("calibration.filters", "the filters the thresholds were calibrated with: observe refuses [filters] that differ"),
    ("calibration.filters.lpob_hz", "LPOB cut-off, Hz"),
    ("calibration.filters.bpob_low_hz", "BPOB lower edge, Hz"),
    ("calibration.filters.bpob_high_hz", "BPOB upper edge, Hz"),
    ("calibration.filters.impact_band_hz", "corner of the impact band's extra high-pass, Hz"),
    ("calibration.options", "the choices the calibration ran with: calibrate's switches of the same names"),
    ("calibration.options.startup", "the start-of-motion correction (Eq. 34) was calibrated"),
    ("calibration.options.identify_torque_gain", "a gain and sign per joint of the logged torque was identified ([input] torque_gain)"),
    ("calibration.options.identify_torque_delay", "the torque channel's delay was identified ([input] torque_delay)"),
    ("calibration.options.identify_payload", "a payload on the last body was looked for"),
    ("calibration.options.identify_armature", "each joint's rotor inertia was identified ([model] armature)"),
    ("calibration.options.ripple_gear_ratio", "the gears the drives' torque ripple was identified on ([ripple])"),
    ("calibration.options.spread_sigmas", "the σ of the model's rest-torque spread N1 grows by: auto or a number"),
];

/// `friction.toml`.
pub const FRICTION_FILE: &[(&str, &str)] = &[
    ("joint", "joint"),
    ("joint.joint", "1-based"),
    ("joint.logs", "the sweeps it was identified from"),
    (
        "joint.model",
        "the model the observer compensates with: coulomb_viscous or stribeck",
    ),
    ("joint.coulomb", "F_c, N·m"),
    ("joint.viscous", "F_v, N·m·s/rad"),
    (
        "joint.rms_linear",
        "RMS residual of the Coulomb + viscous fit over the levels, N·m",
    ),
    (
        "joint.stribeck",
        "Eq. 36 λ1 (N·m), λ2 (N·m·s/rad), λ3 (N·m), λ4 (s/rad)",
    ),
    ("joint.rms_stribeck", "RMS residual of the Eq. 36 fit, N·m"),
    ("joint.levels", "constant-velocity levels used"),
];

/// `value` as TOML, `header` as comment lines on top, each key's doc from `docs` beside it.
/// Keys without a doc are written bare (and fail the settings test).
///
/// # Errors
/// What `toml_edit` reports for a value TOML cannot hold.
pub fn commented<T: Serialize>(
    value: &T,
    header: &str,
    docs: &[(&str, &str)],
) -> Result<String, toml_edit::ser::Error> {
    let (doc, _) = documented(value, docs)?;
    let mut text = String::new();
    for line in header.lines() {
        text.push_str("# ");
        text.push_str(line.trim_start());
        text.push('\n');
    }
    text.push_str(&doc.to_string());
    Ok(text)
}

/// The dotted keys of `value` that have no doc in `docs`, sorted (every key with `docs = &[]`).
///
/// # Errors
/// As [`commented`].
pub fn undocumented<T: Serialize>(
    value: &T,
    docs: &[(&str, &str)],
) -> Result<Vec<String>, toml_edit::ser::Error> {
    documented(value, docs).map(|(_, missing)| missing)
}

/// Every dotted key of `value`, as [`commented`] walks them, sorted.
///
/// # Errors
/// As [`commented`].
pub fn keys<T: Serialize>(value: &T) -> Result<Vec<String>, toml_edit::ser::Error> {
    undocumented(value, &[])
}

/// The decorated document and its keys without a doc (each once: the entries of an array of
/// tables share their keys).
fn documented<T: Serialize>(
    value: &T,
    docs: &[(&str, &str)],
) -> Result<(DocumentMut, Vec<String>), toml_edit::ser::Error> {
    let mut doc: DocumentMut = toml_edit::ser::to_document(value)?;
    let mut missing = Vec::new();
    decorate(doc.as_table_mut(), "", docs, &mut missing);
    missing.sort();
    missing.dedup();
    Ok((doc, missing))
}

fn lookup<'a>(docs: &[(&'a str, &'a str)], key: &str) -> Option<&'a str> {
    docs.iter().find(|(k, _)| *k == key).map(|(_, d)| *d)
}

/// Turns inline tables into `[tables]` and arrays of inline tables into `[[arrays]]` (as
/// `toml::to_string` does), then puts the docs on; collects the keys without one.
fn decorate(table: &mut Table, path: &str, docs: &[(&str, &str)], missing: &mut Vec<String>) {
    for (key, item) in table.iter_mut() {
        let p = if path.is_empty() {
            key.get().to_string()
        } else {
            format!("{path}.{}", key.get())
        };
        let taken = std::mem::take(item);
        let taken = match taken {
            Item::Value(toml_edit::Value::InlineTable(t)) => Item::Table(t.into_table()),
            Item::Value(toml_edit::Value::Array(a))
                if !a.is_empty() && a.iter().all(|v| v.is_inline_table()) =>
            {
                match Item::Value(toml_edit::Value::Array(a)).into_array_of_tables() {
                    Ok(t) => Item::ArrayOfTables(t),
                    Err(i) => i,
                }
            }
            other => other,
        };
        *item = taken;
        let doc = lookup(docs, &p);
        if doc.is_none() {
            missing.push(p.clone());
        }
        match item {
            Item::Value(v) => {
                if let Some(d) = doc {
                    v.decor_mut().set_suffix(format!("  # {d}"));
                }
            }
            Item::Table(t) => {
                t.set_implicit(false);
                t.decor_mut().set_prefix(match doc {
                    Some(d) => format!("\n# {d}\n"),
                    None => "\n".into(),
                });
                decorate(t, &p, docs, missing);
            }
            Item::ArrayOfTables(a) => {
                for (i, t) in a.iter_mut().enumerate() {
                    t.decor_mut().set_prefix(match doc {
                        Some(d) => format!("\n# {d} {}\n", i + 1),
                        None => "\n".into(),
                    });
                    decorate(t, &p, docs, missing);
                }
            }
            Item::None => {}
        }
    }
}

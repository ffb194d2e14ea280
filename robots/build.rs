//! Embeds the vendored URDFs (`urdf/`) as constant `SerialChain<f64, N>` models, so that the
//! built-in arms cost nothing at start-up and a DOF mismatch is a compile error. The URDF is
//! validated by the same code the run-time loader uses (`src/model/urdf/`).

#[allow(dead_code, missing_docs, unused_imports)]
#[path = "src/model/urdf/mod.rs"]
mod urdf;

/// The one item of the model the URDF reader names, `crate::model::joint_kind::JointKind`.
#[allow(dead_code)]
#[path = "src/model/joint_kind.rs"]
pub mod joint_kind;
mod model {
    pub use super::joint_kind;
}

use std::fmt::Write as _;

fn lit(v: f64) -> String {
    format!("{v:?}_f64")
}

fn m3(m: &[[f64; 3]; 3]) -> String {
    let rows: Vec<String> = m
        .iter()
        .map(|r| format!("[{}, {}, {}]", lit(r[0]), lit(r[1]), lit(r[2])))
        .collect();
    format!("m3([{}])", rows.join(", "))
}

fn v3(v: &[f64; 3]) -> String {
    format!("v3([{}, {}, {}])", lit(v[0]), lit(v[1]), lit(v[2]))
}

fn main() {
    let arms = [
        (
            "UR5",
            "urdf/ur5_robot.urdf",
            "Universal Robots UR5 (arm only), from example-robot-data 6.0.0",
        ),
        (
            "UR10",
            "urdf/ur10_robot.urdf",
            "Universal Robots UR10 (arm only), from example-robot-data 6.0.0",
        ),
    ];
    let mut out = String::new();
    for (name, file, doc) in arms {
        println!("cargo:rerun-if-changed={file}");
        let text =
            std::fs::read_to_string(file).unwrap_or_else(|e| panic!("cannot read {file}: {e}"));
        let spec = urdf::chain_from_urdf_str(&text)
            .unwrap_or_else(|e| panic!("built-in arm {name} ({file}) is invalid: {e}"));
        let n = spec.joints.len();
        let names: Vec<String> = spec
            .joints
            .iter()
            .map(|j| format!("{:?}", j.name))
            .collect();
        writeln!(out, "/// {doc}: {n} revolute joints.").unwrap();
        writeln!(
            out,
            "pub const {name}: SerialChain<f64, {n}> = SerialChain {{ joints: ["
        )
        .unwrap();
        for j in &spec.joints {
            let kind = match j.kind {
                joint_kind::JointKind::Revolute => "JointKind::Revolute",
                joint_kind::JointKind::Prismatic => "JointKind::Prismatic",
            };
            writeln!(
                out,
                "    Joint {{ kind: {kind}, rotation: {}, translation: {}, axis: {}, mass: {}, com: {}, inertia: {}, armature: 0.0 }},",
                m3(&j.rotation),
                v3(&j.translation),
                v3(&j.axis),
                lit(j.body.mass),
                v3(&j.body.com),
                m3(&j.body.inertia)
            )
            .unwrap();
        }
        writeln!(out, "], gravity: v3([0.0, 0.0, -9.81]) }};").unwrap();
        let limits = |f: fn(&urdf::JointSpec) -> Option<f64>| -> String {
            let v: Vec<String> = spec
                .joints
                .iter()
                .map(|j| f(j).map_or("None".into(), |x| format!("Some({})", lit(x))))
                .collect();
            v.join(", ")
        };
        writeln!(
            out,
            "/// `<limit velocity>` of [`{name}`]'s joints, rad/s, base to tip.\npub const {name}_VELOCITY_LIMITS: [Option<f64>; {n}] = [{}];",
            limits(|j| j.velocity_limit)
        )
        .unwrap();
        writeln!(
            out,
            "/// `<limit effort>` of [`{name}`]'s joints, N·m, base to tip.\npub const {name}_EFFORT_LIMITS: [Option<f64>; {n}] = [{}];",
            limits(|j| j.effort_limit)
        )
        .unwrap();
        writeln!(out, "/// Joint names of [`{name}`], base to tip.").unwrap();
        writeln!(
            out,
            "pub const {name}_JOINT_NAMES: [&str; {n}] = [{}];",
            names.join(", ")
        )
        .unwrap();
    }
    let dest = std::path::Path::new(&std::env::var("OUT_DIR").unwrap()).join("builtin_arms.rs");
    std::fs::write(dest, out).unwrap();
    println!("cargo:rerun-if-changed=src/urdf");
    println!("cargo:rerun-if-changed=src/chain/joint_kind.rs");
}

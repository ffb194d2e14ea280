//! The URDF reader: from a parsed URDF to the serial chain of moving joints, in plain `f64` arrays.
//!
//! This module depends only on `std`, `urdf-rs` and `thiserror`, so `build.rs` includes it too
//! (to embed the built-in arms as constants) and both paths validate a URDF the same way.
//!
//! Fixed joints are merged: a link attached by fixed joints to the body of a moving joint adds
//! its inertia to that body, and fixed transforms between moving joints are composed into the
//! next joint's placement. Links before the first moving joint are fixed to the world.

mod error;
mod mass;
mod spec;
mod xml;

pub use error::UrdfError;
pub use mass::{check_inertia, rpy_to_matrix, symmetric_eigenvalues, MAX_LINK_MASS};
pub use spec::{BodySpec, ChainSpec, JointSpec, Mat3};
pub use xml::MAX_XML_DEPTH;

use std::collections::HashMap;

use crate::model::joint_kind::JointKind;
use mass::{link_mass_props, pose_of, MassProps, IDENTITY};
use xml::check_xml_shape;

/// Extracts the base-to-tip chain of moving joints from a parsed URDF.
///
/// # Errors
/// [`UrdfError`] for a missing or multiple root, a missing link, a link with two parents, moving
/// joints in two branches, an unsupported joint type, a bad axis, a moving body without
/// positive mass, a non-physical inertia, or a non-finite value.
pub fn chain_from_urdf(robot: &urdf_rs::Robot) -> Result<ChainSpec, UrdfError> {
    let mut seen = std::collections::HashSet::new();
    for l in &robot.links {
        if !seen.insert(l.name.as_str()) {
            return Err(UrdfError::DuplicateName {
                kind: "link",
                name: l.name.clone(),
            });
        }
    }
    let mut seen = std::collections::HashSet::new();
    for j in &robot.joints {
        if !seen.insert(j.name.as_str()) {
            return Err(UrdfError::DuplicateName {
                kind: "joint",
                name: j.name.clone(),
            });
        }
    }
    let links: HashMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    let mut parent_of: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for j in &robot.joints {
        for (role, l) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !links.contains_key(l.as_str()) {
                return Err(UrdfError::MissingLink {
                    joint: j.name.clone(),
                    role,
                    link: l.clone(),
                });
            }
        }
        if let Some(first) = parent_of.insert(j.child.link.as_str(), j) {
            return Err(UrdfError::TwoParents {
                link: j.child.link.clone(),
                first: first.name.clone(),
                second: j.name.clone(),
            });
        }
        children.entry(j.parent.link.as_str()).or_default().push(j);
        match j.joint_type {
            urdf_rs::JointType::Revolute
            | urdf_rs::JointType::Continuous
            | urdf_rs::JointType::Prismatic
            | urdf_rs::JointType::Fixed => {}
            ref other => {
                return Err(UrdfError::UnsupportedJoint {
                    joint: j.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                })
            }
        }
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|l| !parent_of.contains_key(l))
        .collect();
    if roots.len() != 1 {
        return Err(UrdfError::Root {
            roots: roots.join(", "),
        });
    }
    // One root and one parent per link still admit a cycle beside the tree (a → b → a):
    // every link must hang from the root.
    let mut reached = std::collections::HashSet::from([roots[0]]);
    let mut stack = vec![roots[0]];
    while let Some(l) = stack.pop() {
        for j in children.get(l).into_iter().flatten() {
            if reached.insert(j.child.link.as_str()) {
                stack.push(j.child.link.as_str());
            }
        }
    }
    let unreached: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|l| !reached.contains(l))
        .collect();
    if let Some(first) = unreached.first() {
        return Err(UrdfError::Cycle {
            link: (*first).to_string(),
            count: unreached.len(),
            root: roots[0].to_string(),
        });
    }

    // Does the subtree below `link` contain a moving joint? (Memoised; the tree has no cycles
    // because every link has at most one parent and there is exactly one root.)
    fn has_moving(
        link: &str,
        children: &HashMap<&str, Vec<&urdf_rs::Joint>>,
        depth: usize,
    ) -> bool {
        if depth > 10_000 {
            return false;
        }
        children.get(link).is_some_and(|js| {
            js.iter().any(|j| {
                j.joint_type != urdf_rs::JointType::Fixed
                    || has_moving(&j.child.link, children, depth + 1)
            })
        })
    }

    let mut joints: Vec<JointSpec> = Vec::new();
    // The current body: its frame is `frame_link`'s frame; `offset` is the pose, in that frame,
    // of the link where the walk stands.
    let mut current = roots[0];
    let mut offset = IDENTITY;
    let mut body: Option<(usize, MassProps)> = None; // index into `joints`, accumulated props
    let mut visited = 0usize;
    loop {
        visited += 1;
        if visited > robot.links.len() + 1 {
            break;
        }
        // Merge the mass of the link where the walk stands into the current body.
        let link = links[current];
        let props = link_mass_props(link)?;
        if let Some((_, acc)) = body.as_mut() {
            *acc = acc.plus(&props.transformed(&offset));
        }
        let kids = children.get(current).cloned().unwrap_or_default();
        let (moving_branches, fixed_leaves): (Vec<&urdf_rs::Joint>, Vec<&urdf_rs::Joint>) =
            kids.into_iter().partition(|j| {
                j.joint_type != urdf_rs::JointType::Fixed || has_moving(&j.child.link, &children, 0)
            });
        // Fixed-only branches hang on the current body: merge their masses.
        for j in fixed_leaves {
            let mut stack = vec![(j, offset)];
            while let Some((jj, base)) = stack.pop() {
                let pose = base.compose(&pose_of(&jj.origin, "joint", &jj.name)?);
                let child = links[jj.child.link.as_str()];
                let p = link_mass_props(child)?;
                if let Some((_, acc)) = body.as_mut() {
                    *acc = acc.plus(&p.transformed(&pose));
                }
                for k in children
                    .get(child.name.as_str())
                    .cloned()
                    .unwrap_or_default()
                {
                    stack.push((k, pose));
                }
            }
        }
        match moving_branches.len() {
            0 => break,
            1 => {}
            _ => {
                return Err(UrdfError::Ambiguous {
                    link: current.to_string(),
                    first: moving_branches[0].name.clone(),
                    second: moving_branches[1].name.clone(),
                })
            }
        }
        let j = moving_branches[0];
        let pose = offset.compose(&pose_of(&j.origin, "joint", &j.name)?);
        if j.joint_type == urdf_rs::JointType::Fixed {
            offset = pose;
            current = j.child.link.as_str();
            continue;
        }
        // A moving joint: close the current body, open the next.
        if let Some((idx, acc)) = body.take() {
            finish_body(&mut joints[idx], acc)?;
        }
        let axis = j.axis.xyz.0;
        let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        if !norm.is_finite() || norm < 1e-12 {
            return Err(UrdfError::InvalidAxis {
                joint: j.name.clone(),
                axis,
            });
        }
        let kind = if j.joint_type == urdf_rs::JointType::Prismatic {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let limit = |attribute: &'static str, value: f64| {
            if !(value.is_finite() && value >= 0.0) {
                return Err(UrdfError::InvalidLimit {
                    joint: j.name.clone(),
                    attribute,
                    value,
                });
            }
            Ok((value > 0.0).then_some(value))
        };
        let velocity_limit = limit("velocity", j.limit.velocity)?;
        let effort_limit = limit("effort", j.limit.effort)?;
        joints.push(JointSpec {
            name: j.name.clone(),
            kind,
            rotation: pose.r,
            translation: pose.t,
            axis: axis.map(|a| a / norm),
            body: BodySpec {
                link: j.child.link.clone(),
                mass: 0.0,
                com: [0.0; 3],
                inertia: [[0.0; 3]; 3],
            },
            velocity_limit,
            effort_limit,
        });
        body = Some((joints.len() - 1, MassProps::NONE));
        offset = IDENTITY;
        current = j.child.link.as_str();
    }
    if let Some((idx, acc)) = body.take() {
        finish_body(&mut joints[idx], acc)?;
    }
    Ok(ChainSpec {
        name: robot.name.clone(),
        joints,
    })
}

fn finish_body(joint: &mut JointSpec, acc: MassProps) -> Result<(), UrdfError> {
    if !(acc.mass > 0.0) {
        return Err(UrdfError::MissingInertial {
            link: joint.body.link.clone(),
            joint: joint.name.clone(),
            mass: acc.mass,
        });
    }
    joint.body.mass = acc.mass;
    joint.body.com = acc.com;
    joint.body.inertia = acc.inertia;
    Ok(())
}

/// The largest URDF file read, bytes.
pub const MAX_URDF_BYTES: u64 = 64 << 20;

/// Reads a URDF file (at most [`MAX_URDF_BYTES`]) and extracts its chain.
///
/// # Errors
/// [`UrdfError::Io`] if the file cannot be read, is larger or is not UTF-8, otherwise as
/// [`chain_from_urdf_str`].
pub fn read_urdf_file(path: &std::path::Path) -> Result<ChainSpec, UrdfError> {
    use std::io::Read;
    let io = |message: String| UrdfError::Io {
        path: path.display().to_string(),
        message,
    };
    // Bounded: a device or a runaway file (`/dev/zero`, a log passed by mistake) is an
    // error, not a read that fills the memory.
    let file = std::fs::File::open(path).map_err(|e| io(e.to_string()))?;
    let mut bytes = Vec::new();
    file.take(MAX_URDF_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| io(e.to_string()))?;
    if bytes.len() as u64 > MAX_URDF_BYTES {
        return Err(io(format!(
            "more than {} MiB: not a URDF (a robot description is kilobytes)",
            MAX_URDF_BYTES >> 20
        )));
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        io(format!(
            "not UTF-8 text (byte {})",
            e.utf8_error().valid_up_to()
        ))
    })?;
    chain_from_urdf_str(&text)
}

/// Parses URDF text and extracts its chain.
///
/// # Errors
/// [`UrdfError::Parse`] for malformed XML, otherwise as [`chain_from_urdf`].
pub fn chain_from_urdf_str(text: &str) -> Result<ChainSpec, UrdfError> {
    check_xml_shape(text)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| UrdfError::Parse {
        message: e.to_string(),
    })?;
    chain_from_urdf(&robot)
}

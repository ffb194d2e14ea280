//! From a parsed URDF to the serial chain of moving joints, in plain `f64` arrays.
//!
//! This module depends only on `std`, `urdf-rs` and `thiserror`, so `build.rs` includes it too
//! (to embed the built-in arms as constants) and both paths validate a URDF the same way.
//!
//! Fixed joints are merged: a link attached by fixed joints to the body of a moving joint adds
//! its inertia to that body, and fixed transforms between moving joints are composed into the
//! next joint's placement. Links before the first moving joint are fixed to the world.

use std::collections::HashMap;

/// Revolute (including URDF `continuous`) or prismatic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis by q radians.
    Revolute,
    /// Translation along the axis by q metres.
    Prismatic,
}

/// A 3×3 matrix, row-major.
pub type Mat3 = [[f64; 3]; 3];

/// The inertial parameters of one rigid body, in its link frame.
#[derive(Clone, Debug, PartialEq)]
pub struct BodySpec {
    /// Name of the link the body is built from (after merging fixed children).
    pub link: String,
    /// Mass in kg.
    pub mass: f64,
    /// Centre of mass in the link frame, m.
    pub com: [f64; 3],
    /// Rotational inertia about the centre of mass, link-frame axes, kg·m².
    pub inertia: Mat3,
}

/// One moving joint and the body it moves.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    /// Joint name in the URDF.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Rotation of the joint frame in the previous body's link frame (world for the first joint).
    pub rotation: Mat3,
    /// Origin of the joint frame in the previous body's link frame, m.
    pub translation: [f64; 3],
    /// Unit joint axis in the joint frame.
    pub axis: [f64; 3],
    /// The body this joint moves.
    pub body: BodySpec,
}

/// The base-to-tip chain of a URDF.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainSpec {
    /// The robot name.
    pub name: String,
    /// Moving joints from the base to the tip.
    pub joints: Vec<JointSpec>,
}

/// Why a URDF cannot be turned into a serial chain. Every variant names the element at fault.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfError {
    /// The file could not be read.
    #[error("cannot read URDF file {path}: {message}")]
    Io {
        /// The path given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The XML is not a URDF robot.
    #[error("not a valid URDF: {message}")]
    Parse {
        /// The parser's message.
        message: String,
    },
    /// The number of moving joints differs from the model's compile-time DOF.
    #[error("the URDF has {found} moving joints ({joints}) but the model expects {expected}")]
    DofMismatch {
        /// The compile-time N.
        expected: usize,
        /// Moving joints in the chain.
        found: usize,
        /// Their names, comma separated.
        joints: String,
    },
    /// No link is free of a parent joint, or several are.
    #[error("the URDF must have exactly one root link (a link that is no joint's child); found: {roots}")]
    Root {
        /// The root candidates, comma separated (empty if none: a cycle).
        roots: String,
    },
    /// A joint names a link that does not exist.
    #[error("joint `{joint}` refers to {role} link `{link}`, which is not defined")]
    MissingLink {
        /// The joint.
        joint: String,
        /// "parent" or "child".
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// A link is the child of two joints.
    #[error("link `{link}` is the child of two joints (`{first}`, `{second}`): not a tree")]
    TwoParents {
        /// The link.
        link: String,
        /// One parent joint.
        first: String,
        /// The other.
        second: String,
    },
    /// Moving joints in two branches: no unique base-to-tip chain.
    #[error("the chain is ambiguous: link `{link}` has moving joints in several branches (`{first}`, `{second}`)")]
    Ambiguous {
        /// Where the branches split.
        link: String,
        /// First joint of one branch.
        first: String,
        /// First joint of the other.
        second: String,
    },
    /// A floating, planar or spherical joint.
    #[error("joint `{joint}` has unsupported type {kind}: only revolute, continuous, prismatic and fixed joints are allowed")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its type.
        kind: String,
    },
    /// A zero or non-finite joint axis.
    #[error("joint `{joint}` has an invalid axis {axis:?}: it must be a non-zero finite vector")]
    InvalidAxis {
        /// The joint.
        joint: String,
        /// The axis given.
        axis: [f64; 3],
    },
    /// A moved link without an inertial, or with mass ≤ 0.
    #[error("link `{link}` (moved by joint `{joint}`) has no inertial or a mass ≤ 0 ({mass} kg): every moving body needs a positive mass")]
    MissingInertial {
        /// The link.
        link: String,
        /// The joint that moves it.
        joint: String,
        /// The mass read.
        mass: f64,
    },
    /// Negative mass on a link attached by fixed joints.
    #[error("link `{link}` has a negative mass ({mass} kg)")]
    NegativeMass {
        /// The link.
        link: String,
        /// The mass read.
        mass: f64,
    },
    /// An inertia tensor that no rigid body can have.
    #[error(
        "link `{link}` has a non-physical inertia: {reason} (principal moments {moments:?} kg·m²)"
    )]
    NonPhysicalInertia {
        /// The link.
        link: String,
        /// Not positive definite, or the triangle inequality fails.
        reason: &'static str,
        /// The principal moments found.
        moments: [f64; 3],
    },
    /// The XML nests deeper than any URDF does (a guard against stack exhaustion in the
    /// parser).
    #[error("the XML nests {depth} elements deep (more than {limit}): not a URDF")]
    TooDeep {
        /// The depth reached.
        depth: usize,
        /// The limit.
        limit: usize,
    },
    /// The XML's root element is not `<robot>`.
    #[error("the XML's root element is <{root}>, not <robot>: not a URDF")]
    NotARobot {
        /// The root element's name.
        root: String,
    },
    /// Two links or two joints share a name (URDF names are unique).
    #[error("two {kind}s are named `{name}`: URDF {kind} names must be unique")]
    DuplicateName {
        /// `link` or `joint`.
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// A NaN or an infinity.
    #[error("{element} `{name}` has a non-finite {field}")]
    NotFinite {
        /// "link" or "joint".
        element: &'static str,
        /// Its name.
        name: String,
        /// Which value.
        field: &'static str,
    },
}

/// A rigid transform: rotation (row-major) and translation.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pose {
    r: Mat3,
    t: [f64; 3],
}

const IDENTITY: Pose = Pose {
    r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    t: [0.0; 3],
};

fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

fn mat_vec(a: &Mat3, v: &[f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

fn transpose(a: &Mat3) -> Mat3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[j][i]))
}

impl Pose {
    fn compose(&self, o: &Pose) -> Pose {
        let rt = mat_vec(&self.r, &o.t);
        Pose {
            r: mat_mul(&self.r, &o.r),
            t: [0, 1, 2].map(|i| self.t[i] + rt[i]),
        }
    }
}

/// URDF rpy: R = Rz(yaw)·Ry(pitch)·Rx(roll).
pub fn rpy_to_matrix(rpy: [f64; 3]) -> Mat3 {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn pose_of(p: &urdf_rs::Pose, element: &'static str, name: &str) -> Result<Pose, UrdfError> {
    if !finite(&p.xyz.0) || !finite(&p.rpy.0) {
        return Err(UrdfError::NotFinite {
            element,
            name: name.to_string(),
            field: "origin",
        });
    }
    Ok(Pose {
        r: rpy_to_matrix(p.rpy.0),
        t: p.xyz.0,
    })
}

/// Eigenvalues of a symmetric 3×3 matrix, ascending (closed form, Smith 1961).
pub fn symmetric_eigenvalues(a: &Mat3) -> [f64; 3] {
    let p1 = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
    let q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
    if p1 == 0.0 {
        let mut e = [a[0][0], a[1][1], a[2][2]];
        e.sort_by(|x, y| x.total_cmp(y));
        return e;
    }
    let p2 = (a[0][0] - q).powi(2) + (a[1][1] - q).powi(2) + (a[2][2] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let b = [0, 1, 2].map(|i| [0, 1, 2].map(|j| (a[i][j] - if i == j { q } else { 0.0 }) / p));
    let det = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1])
        - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
        + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
    let phi = (det / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
    let e1 = q + 2.0 * p * phi.cos();
    let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    let e2 = 3.0 * q - e1 - e3;
    let mut e = [e1, e2, e3];
    e.sort_by(|x, y| x.total_cmp(y));
    e
}

/// Checks that an inertia about the centre of mass is that of some rigid body: positive
/// definite and with principal moments satisfying the triangle inequality (relative 1e-9).
pub fn check_inertia(link: &str, inertia: &Mat3) -> Result<(), UrdfError> {
    let m = symmetric_eigenvalues(inertia);
    if !(m[0] > 0.0) {
        return Err(UrdfError::NonPhysicalInertia {
            link: link.to_string(),
            reason: "not positive definite",
            moments: m,
        });
    }
    if m[0] + m[1] < m[2] * (1.0 - 1e-9) {
        return Err(UrdfError::NonPhysicalInertia {
            link: link.to_string(),
            reason: "principal moments violate the triangle inequality",
            moments: m,
        });
    }
    Ok(())
}

/// Mass, centre of mass and inertia about it, in some frame.
#[derive(Clone, Copy, Debug)]
struct MassProps {
    mass: f64,
    com: [f64; 3],
    inertia: Mat3,
}

impl MassProps {
    const NONE: MassProps = MassProps {
        mass: 0.0,
        com: [0.0; 3],
        inertia: [[0.0; 3]; 3],
    };

    /// Expressed in a parent frame where this frame has pose `p`.
    fn transformed(&self, p: &Pose) -> MassProps {
        let c = mat_vec(&p.r, &self.com);
        MassProps {
            mass: self.mass,
            com: [0, 1, 2].map(|i| c[i] + p.t[i]),
            inertia: mat_mul(&mat_mul(&p.r, &self.inertia), &transpose(&p.r)),
        }
    }

    /// The combined body (parallel-axis theorem).
    fn plus(&self, o: &MassProps) -> MassProps {
        let mass = self.mass + o.mass;
        if mass == 0.0 {
            return MassProps::NONE;
        }
        let com = [0, 1, 2].map(|i| (self.mass * self.com[i] + o.mass * o.com[i]) / mass);
        let mut inertia = [[0.0; 3]; 3];
        for part in [self, o] {
            let d = [0, 1, 2].map(|i| part.com[i] - com[i]);
            let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            for i in 0..3 {
                for j in 0..3 {
                    let delta = if i == j { d2 } else { 0.0 };
                    inertia[i][j] += part.inertia[i][j] + part.mass * (delta - d[i] * d[j]);
                }
            }
        }
        MassProps { mass, com, inertia }
    }
}

fn link_mass_props(link: &urdf_rs::Link) -> Result<MassProps, UrdfError> {
    let i = &link.inertial;
    let inertia_raw = [
        [i.inertia.ixx, i.inertia.ixy, i.inertia.ixz],
        [i.inertia.ixy, i.inertia.iyy, i.inertia.iyz],
        [i.inertia.ixz, i.inertia.iyz, i.inertia.izz],
    ];
    if !i.mass.value.is_finite() || !finite(&inertia_raw.concat()) {
        return Err(UrdfError::NotFinite {
            element: "link",
            name: link.name.clone(),
            field: "inertial",
        });
    }
    if i.mass.value < 0.0 {
        return Err(UrdfError::NegativeMass {
            link: link.name.clone(),
            mass: i.mass.value,
        });
    }
    if i.mass.value == 0.0 {
        return Ok(MassProps::NONE);
    }
    check_inertia(&link.name, &inertia_raw)?;
    let origin = pose_of(&i.origin, "link", &link.name)?;
    Ok(MassProps {
        mass: i.mass.value,
        com: [0.0; 3],
        inertia: inertia_raw,
    }
    .transformed(&origin))
}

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

/// Deepest element nesting accepted; real URDFs nest about 6 deep.
pub const MAX_XML_DEPTH: usize = 64;

/// Streams the XML once (quick-xml) before the recursive parser sees it: the root must be
/// `<robot>` and the nesting at most [`MAX_XML_DEPTH`], so that a hostile or broken file is an
/// error instead of a stack overflow.
fn check_xml_shape(text: &str) -> Result<(), UrdfError> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    let mut depth = 0usize;
    let mut root_seen = false;
    loop {
        match reader.read_event() {
            Ok(Event::Start(e)) => {
                if !root_seen {
                    root_seen = true;
                    let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                    if name != "robot" {
                        return Err(UrdfError::NotARobot { root: name });
                    }
                }
                depth += 1;
                if depth > MAX_XML_DEPTH {
                    return Err(UrdfError::TooDeep {
                        depth,
                        limit: MAX_XML_DEPTH,
                    });
                }
            }
            Ok(Event::Empty(e)) => {
                if !root_seen {
                    let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                    if name != "robot" {
                        return Err(UrdfError::NotARobot { root: name });
                    }
                    root_seen = true;
                }
            }
            Ok(Event::End(_)) => depth = depth.saturating_sub(1),
            Ok(Event::Eof) => break,
            Ok(_) => {}
            Err(e) => {
                return Err(UrdfError::Parse {
                    message: format!("at byte {}: {e}", reader.error_position()),
                })
            }
        }
    }
    if !root_seen {
        return Err(UrdfError::Parse {
            message: "no XML element found".into(),
        });
    }
    Ok(())
}

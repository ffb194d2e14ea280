//! Why a URDF cannot be turned into a serial chain.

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
    /// Links in a cycle of joints, not hanging from the root.
    #[error("link `{link}` and {} other link(s) form a cycle of joints that does not hang from the root link `{root}`: not a tree", count - 1)]
    Cycle {
        /// One link of the cycle.
        link: String,
        /// How many links are not reached from the root.
        count: usize,
        /// The root link.
        root: String,
    },
    /// A link's mass beyond any arm's.
    #[error("link `{link}` has <mass value=\"{mass:e}\">: expected at most {max:e} kg")]
    MassOutOfRange {
        /// The link.
        link: String,
        /// Its mass, kg.
        mass: f64,
        /// The largest accepted, kg.
        max: f64,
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
    /// A `<limit>` value that no joint can have (negative, or not finite).
    #[error("joint `{joint}` has <limit {attribute}=\"{value}\">: expected a finite value ≥ 0 (0 or absent: not given)")]
    InvalidLimit {
        /// The joint.
        joint: String,
        /// `velocity` or `effort`.
        attribute: &'static str,
        /// The value read.
        value: f64,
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

//! The kinds of moving joint a chain has. Plain Rust without dependencies, so that `build.rs`
//! (which embeds the built-in arms through the URDF reader) includes this file too.

/// Revolute (including URDF `continuous`) or prismatic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis by q radians.
    Revolute,
    /// Translation along the axis by q metres.
    Prismatic,
}

//! The arm's model: the serial chain of joints and bodies (an immutable model), how it is
//! read (URDF, Denavit–Hartenberg, the built-in arms), its inertial parameters, and the
//! drives' friction and torque ripple.

pub mod builtin;
pub mod chain;
pub mod dh;
pub mod friction;
pub mod from_urdf;
pub mod inertial;
pub mod joint_kind;
pub mod ripple;
pub mod urdf;

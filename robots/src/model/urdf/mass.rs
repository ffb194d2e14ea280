//! Rigid transforms, URDF poses and mass properties: what merging fixed links needs.

use super::error::UrdfError;
use super::spec::Mat3;

/// A rigid transform: rotation (row-major) and translation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Pose {
    pub(super) r: Mat3,
    pub(super) t: [f64; 3],
}

pub(super) const IDENTITY: Pose = Pose {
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
    pub(super) fn compose(&self, o: &Pose) -> Pose {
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

pub(super) fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

pub(super) fn pose_of(
    p: &urdf_rs::Pose,
    element: &'static str,
    name: &str,
) -> Result<Pose, UrdfError> {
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
pub(super) struct MassProps {
    pub(super) mass: f64,
    pub(super) com: [f64; 3],
    pub(super) inertia: Mat3,
}

impl MassProps {
    pub(super) const NONE: MassProps = MassProps {
        mass: 0.0,
        com: [0.0; 3],
        inertia: [[0.0; 3]; 3],
    };

    /// Expressed in a parent frame where this frame has pose `p`.
    pub(super) fn transformed(&self, p: &Pose) -> MassProps {
        let c = mat_vec(&p.r, &self.com);
        MassProps {
            mass: self.mass,
            com: [0, 1, 2].map(|i| c[i] + p.t[i]),
            inertia: mat_mul(&mat_mul(&p.r, &self.inertia), &transpose(&p.r)),
        }
    }

    /// The combined body (parallel-axis theorem).
    pub(super) fn plus(&self, o: &MassProps) -> MassProps {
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

/// The largest link mass a URDF may give, kg: the heaviest industrial arms weigh a few
/// tonnes in all (a 1e308 kg body is a typo, and its torques overflow).
pub const MAX_LINK_MASS: f64 = 1e4;

pub(super) fn link_mass_props(link: &urdf_rs::Link) -> Result<MassProps, UrdfError> {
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
    if i.mass.value > MAX_LINK_MASS {
        return Err(UrdfError::MassOutOfRange {
            link: link.name.clone(),
            mass: i.mass.value,
            max: MAX_LINK_MASS,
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

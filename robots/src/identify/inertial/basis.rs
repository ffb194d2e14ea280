//! The linear basis of one body's inertial parameters θ_b = (m, h, I_o), and the unit models
//! whose observer outputs are the fit's columns.

use nalgebra::{Matrix3, Vector3};

/// The symmetric unit matrices E_ab of the inertia units, in the order xx yy zz xy xz yz.
pub(super) const INERTIA_UNITS: [(usize, usize); 6] =
    [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];

/// One body's parameters in the linear basis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Basis {
    pub(super) m: f64,
    pub(super) h: Vector3<f64>,
    pub(super) io: Matrix3<f64>,
}

pub(super) fn parallel_axis(m: f64, c: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m
}

/// The unit model k of a body (k < 10) as struct parameters (mass, com, inertia about com):
/// the models the observers of the regressor run. Unit k = 1..3 is a point mass at e_k, so it
/// moves the mass and the inertia about the origin as well as the first moment; [`pure_columns`]
/// combines the units into the basis directions of [`direction`].
pub(super) fn unit(k: usize) -> (f64, Vector3<f64>, Matrix3<f64>) {
    match k {
        0 => (1.0, Vector3::zeros(), Matrix3::zeros()),
        1..=3 => {
            let mut c = Vector3::zeros();
            c[k - 1] = 1.0;
            (1.0, c, Matrix3::zeros())
        }
        _ => {
            let (a, b) = INERTIA_UNITS[k - 4];
            let mut e = Matrix3::zeros();
            e[(a, b)] = 1.0;
            e[(b, a)] = 1.0;
            (0.0, Vector3::zeros(), e)
        }
    }
}

/// Column k of a body's fit as a direction of the basis θ_b = (m, h, I_o): each parameter on
/// its own. A point mass as the first-moment column would tie a shift of the centre of mass to
/// a change of mass and to an inertia of 1 kg·m² per kg·m, which the inertia's prior then
/// fights: the 2.54 kg tool of the reallike `payload_fast` session was fitted as 3.08 kg with
/// 0.32 kg·m² about its centre (true 0.03), and raised false contacts at fast motions.
pub(super) fn direction(k: usize) -> Basis {
    let mut d = Basis {
        m: 0.0,
        h: Vector3::zeros(),
        io: Matrix3::zeros(),
    };
    match k {
        0 => d.m = 1.0,
        1..=3 => d.h[k - 1] = 1.0,
        _ => d.io = unit(k).2,
    }
    d
}

/// The observer outputs of a body's ten unit models, one row, turned into the basis
/// directions of [`direction`] in place: the point mass at e_k is the pure first moment plus
/// a unit mass plus the inertia E_bb + E_cc (b, c the other two axes), so those are taken off.
pub(super) fn pure_columns(raw: &mut [f64]) {
    let (m, inertia) = (raw[0], [raw[4], raw[5], raw[6]]);
    for k in 1..=3 {
        let others: f64 = (0..3).filter(|a| *a != k - 1).map(|a| inertia[a]).sum();
        raw[k] -= m + others;
    }
}

/// The scale of column k of a body of `mass` kg: the parameter's size, so that a prior of
/// one unit is a relative one.
pub(super) fn scale(k: usize, mass: f64) -> f64 {
    let m = mass.max(1e-3);
    match k {
        0 => m,
        1..=3 => m * 0.1,
        _ => m * 0.01,
    }
}

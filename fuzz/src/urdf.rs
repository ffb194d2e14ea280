//! The URDF loader on any text. Checked: no panic (deep nesting, huge numbers, broken
//! chains are typed errors); a URDF that loads as a 6-joint chain has finite positive masses
//! and gives finite dynamics at a few configurations.

use nalgebra::SVector;
use tauwatch::observer_core::{CoriolisTranspose, Gravity, Inertia};
use tauwatch::robots::{ChainDynamics, SerialChain};

type V6 = SVector<f64, 6>;

/// Runs the checks on one input.
pub fn check(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(chain) = SerialChain::<f64, 6>::from_urdf_str(text) else {
        return;
    };
    for j in &chain.joints {
        assert!(j.mass.is_finite() && j.mass >= 0.0, "mass {}", j.mass);
    }
    let mut dynamics = ChainDynamics::new(chain);
    for (q, qd) in [(0.0, 0.0), (0.7, -1.0), (-2.5, 3.0)] {
        let (q, qd) = (V6::repeat(q), V6::repeat(qd));
        let g = dynamics.gravity(&q);
        let m = dynamics.mass_matrix(&q);
        let c = dynamics.coriolis_transpose_times_velocity(&q, &qd);
        assert!(
            g.iter()
                .chain(m.iter())
                .chain(c.iter())
                .all(|x| x.is_finite()),
            "a loaded URDF gives non-finite dynamics at q = {q:?}"
        );
    }
}

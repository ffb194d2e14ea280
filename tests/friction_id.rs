//! Friction identification on synthetic levels (paper Eq. 36, 40–41): the Levenberg–Marquardt
//! fit recovers a known Stribeck model and is kept; on Coulomb + viscous data the linear fit is
//! kept. And Eq. 40 on a synthetic sweep recovers the levels exactly.

use robots::identify::friction::{
    fit_coulomb_viscous, fit_stribeck, friction_levels, prefer_stribeck, FrictionLevel,
    SweepOptions,
};

const LEVELS: [f64; 10] = [
    0.02, 0.0275, 0.0378, 0.0519, 0.0714, 0.0981, 0.1348, 0.1853, 0.2547, 0.35,
];

fn levels(f: impl Fn(f64) -> f64) -> Vec<FrictionLevel> {
    LEVELS
        .iter()
        .map(|&v| FrictionLevel {
            velocity: v,
            friction: f(v),
            samples: (400, 400),
        })
        .collect()
}

/// λ = (2, 1.5, 1.0, 20): recovered to 1e-6 relative (noise-free levels); kept over the linear
/// fit, whose residual is far larger.
#[test]
fn stribeck_model_is_recovered_and_kept() {
    let truth = [2.0, 1.5, 1.0, 20.0];
    let lv = levels(|v| truth[0] + truth[1] * v + truth[2] * (-truth[3] * v).exp());
    let lin = fit_coulomb_viscous(&lv).unwrap();
    let st = fit_stribeck(&lv, &lin).unwrap();
    let got = [st.lambda1, st.lambda2, st.lambda3, st.lambda4];
    println!(
        "linear rms {:.2e}, Stribeck {got:?} rms {:.2e}",
        lin.rms_residual, st.rms_residual
    );
    for (g, t) in got.iter().zip(truth) {
        assert!(g.is_finite() && ((g - t) / t).abs() < 1e-6, "{got:?}");
    }
    assert!(prefer_stribeck(&lin, &st));
}

/// Coulomb + viscous levels: the linear fit is exact (1e-12) and kept.
#[test]
fn linear_friction_keeps_the_linear_fit() {
    let lv = levels(|v| 1.2 + 0.8 * v);
    let lin = fit_coulomb_viscous(&lv).unwrap();
    assert!((lin.coulomb - 1.2).abs() < 1e-12 && (lin.viscous - 0.8).abs() < 1e-12);
    if let Ok(st) = fit_stribeck(&lv, &lin) {
        assert!(!prefer_stribeck(&lin, &st));
    }
}

/// Eq. 40 on a synthetic sweep: forward and backward passes at 0.1 and 0.3 rad/s over the same
/// positions, torque = gravity-like sin(q) + friction sgn(q̇)(1 + 2|q̇|), with raised-cosine
/// ramps and rests in between; the levels come out at 1.2 and 1.6 N·m (asserted to 1e-3).
#[test]
fn eq40_recovers_the_levels_of_a_synthetic_sweep() {
    let dt = 1e-3;
    let (mut q, mut qd, mut tau) = (Vec::new(), Vec::new(), Vec::new());
    let mut pos = 0.0f64;
    let mut push = |v: f64, pos: &mut f64| {
        *pos += v * dt;
        q.push(*pos);
        qd.push(v);
        let f = if v == 0.0 {
            0.0
        } else {
            v.signum() * (1.0 + 2.0 * v.abs())
        };
        tau.push(3.0 * pos.sin() + f);
    };
    for _ in 0..300 {
        push(0.0, &mut pos);
    }
    for level in [0.1, 0.3] {
        for dir in [1.0, -1.0] {
            for k in 0..100 {
                let s = 0.5 * (1.0 - (std::f64::consts::PI * k as f64 / 100.0).cos());
                push(dir * level * s, &mut pos);
            }
            for _ in 0..400 {
                push(dir * level, &mut pos);
            }
            for k in 0..100 {
                let s = 0.5 * (1.0 + (std::f64::consts::PI * k as f64 / 100.0).cos());
                push(dir * level * s, &mut pos);
            }
            for _ in 0..150 {
                push(0.0, &mut pos);
            }
        }
    }
    let lv = friction_levels(&q, &qd, &tau, dt, &SweepOptions::default()).unwrap();
    println!("{lv:?}");
    assert_eq!(lv.len(), 2);
    // The mean of sin(q) over the same positions cancels between the passes only to the
    // accuracy of the position sets; the friction is exact.
    assert!((lv[0].friction - 1.2).abs() < 1e-3, "{lv:?}");
    assert!((lv[1].friction - 1.6).abs() < 1e-3, "{lv:?}");
}

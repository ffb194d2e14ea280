//! The simulator's new pieces and the paper's friction experiment (Sect. 5.2): sweeps under
//! computed-torque control, Eq. 40, the Eq. 36 fit, and compensation (Fig. 6).

use nalgebra::SVector;
use robots::model::builtin;
use robots::simulation::{PdGains, PointToPoint, Sweep, Trajectory};
use tauwatch::scenarios::{friction_experiment, SimSettings};

/// A sweep trajectory is continuous and at rest between passes; its velocity is the derivative
/// of its position (central differences, 1e-6); a multi-segment trajectory joins its moves.
#[test]
fn sweep_and_segments_are_consistent() {
    let sweep = Sweep::paper(SVector::<f64, 6>::zeros(), 2);
    let t = Trajectory::Sweep(sweep.clone());
    let h = 1e-5;
    let mut k = 0.0;
    while k < sweep.duration() {
        let (q0, _, _) = t.at(k - h);
        let (q1, qd, qdd) = t.at(k);
        let (q2, qd2, _) = t.at(k + h);
        assert!((q2 - q0)
            .iter()
            .zip(qd.iter())
            .all(|(d, v)| (d / (2.0 * h) - v).abs() < 1e-6));
        assert!((qd2 - qd)
            .iter()
            .zip(qdd.iter())
            .all(|(d, a)| (d / h - a).abs() < 1e-2 * (1.0 + a.abs())));
        assert!(q1.iter().all(|v| v.is_finite()));
        k += 0.0137;
    }
    let (end, qd, _) = t.at(sweep.duration() + 1.0);
    assert!(
        end[1].abs() < 1e-12 && qd.norm() == 0.0,
        "back at the start, at rest"
    );
    let a = PointToPoint::<6> {
        from: SVector::zeros(),
        to: SVector::repeat(0.5),
        start: 0.0,
        duration: 1.0,
    };
    let b = PointToPoint {
        from: a.to,
        to: SVector::repeat(-0.2),
        start: 1.5,
        duration: 1.0,
    };
    let s = Trajectory::Segments(vec![a, b]);
    assert!((s.at(1.2).0 - a.to).norm() < 1e-12);
    assert!((s.at(3.0).0 - b.to).norm() < 1e-12);
    let _ = PdGains::<6> {
        kp: SVector::zeros(),
        kd: SVector::zeros(),
    };
}

/// Sect. 5.2 on the simulated UR5 with the paper's Table 1 friction on joints 2–3: the Eq. 36
/// fit recovers λ1..λ3 within 5 % and λ4 within 10 %; compensating the kept model cuts the
/// moving joints' LPOB peak on a collision-free motion by more than 5×.
#[test]
fn friction_experiment_recovers_table1() {
    let f = friction_experiment(&builtin::UR5, &SimSettings::default()).unwrap();
    for j in &f.joints {
        let st = j.stribeck.as_ref().expect("the Eq. 36 fit converges");
        let got = [st.lambda1, st.lambda2, st.lambda3, st.lambda4];
        println!("joint {}: true {:?}, fitted {got:?}", j.joint, j.truth);
        for k in 0..4 {
            let tol = if k == 3 { 0.10 } else { 0.05 };
            assert!(
                got[k].is_finite() && ((got[k] - j.truth[k]) / j.truth[k]).abs() < tol,
                "joint {} λ{}",
                j.joint,
                k + 1
            );
        }
    }
    println!(
        "LPOB peak: {:.2} uncompensated, {:.2} linear, {:.2} kept model (N·m)",
        f.residual_uncompensated, f.residual_linear, f.residual_compensated
    );
    assert!(f.residual_compensated.is_finite());
    assert!(f.residual_compensated * 5.0 < f.residual_uncompensated);
}

/// The measurement chain (robots::simulation::measurement) behind every simulated log: a gear ratio or
/// torque constant ≤ 0, or a negative noise level, is a typed error before anything runs; the
/// defaults log the UR5's currents through n_har = 101, K_dri = 0.125 N·m/A.
#[test]
fn measurement_settings_are_validated() {
    let ok = SimSettings::default().measurement().unwrap();
    let k = ok.current.torque_per_amp();
    assert!(k.iter().all(|v| (v - 12.625).abs() < 1e-12));
    // 0.1 N·m of torque noise is 7.9 mA at the motor.
    assert!((ok.current.noise[0] - 0.1 / 12.625).abs() < 1e-15);
    for bad in [
        SimSettings {
            gear_ratio: 0.0,
            ..SimSettings::default()
        },
        SimSettings {
            torque_constant: f64::NAN,
            ..SimSettings::default()
        },
        SimSettings {
            tau_noise: -0.1,
            ..SimSettings::default()
        },
        SimSettings {
            q_step: f64::INFINITY,
            ..SimSettings::default()
        },
    ] {
        let e = bad.measurement().unwrap_err();
        assert!(e.to_string().contains("expected"), "{e}");
        assert!(friction_experiment(&builtin::UR5, &bad).is_err());
    }
}

/// The suite's run 764 (`tauwatch simulate --suite 900`, seed 1): a 337 N·m impact on link 5
/// at 1.949 s, then the arm's rebound. Its collision is found, and nothing else: before the
/// model torque's change was held in N1's envelope (observer_core::envelope), joint 4's N1 fell
/// from 16 N·m to 0.29 N·m 0.14 s after the impact, under the rebound's −0.24 N·m residual,
/// and a 12 ms "contact" at 2.110 s was the suite's one false alarm. The run is drawn exactly
/// as the suite draws it: scenario 764 of one generator seeded `1 ^ 0x5eed`, simulated with
/// seed 1 + 1000 + 764.
#[test]
fn the_rebound_after_a_large_impact_raises_no_contact() {
    use tauwatch::scenarios::{random_scenario, run_scenario, Noise};
    let mut rng = Noise::new(1 ^ 0x5eed);
    let scenario = (0..=764)
        .map(|i| random_scenario(i, &mut rng))
        .last()
        .unwrap();
    let settings = SimSettings {
        tau_noise: 0.1,
        mismatch: 0.05,
        friction: 0.0,
        seed: 1 + 1000 + 764,
        ..SimSettings::default()
    };
    let o = run_scenario(&builtin::UR5, &scenario, &settings).unwrap();
    for e in &o.episodes {
        println!("{e}");
    }
    assert_eq!(o.run.truth.len(), 1);
    assert!(o.run.truth[0].peak_tau.iter().all(|x| x.is_finite()));
    assert_eq!(o.score.collisions_found, 1, "{:?}", o.score.problems);
    assert_eq!(o.score.false_alarms, 0, "{:?}", o.score.problems);
    assert_eq!(o.episodes.len(), 1);
}

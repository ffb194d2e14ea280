//! Every option, filter and simulator argument validated at construction, with the field and
//! value named.

mod common;

use common::arm::{gains, monitor, motion, DT, V6};
use filters::paper::paper_monitor;
use filters::LowPass1;
use nalgebra::Vector3;
use observer_core::{
    transfer_function, ConfigError, ConvolutionObserver, NoFriction, ObserverOptions,
    StartupOptions, SupervisorOptions,
};
use robots::simulation::{ExternalForce, ForceProfile, PdGains, Simulator};
use robots::{model::builtin, ChainDynamics};

fn sup_error(o: SupervisorOptions<f64, 6>) -> String {
    match paper_monitor(
        ChainDynamics::new(builtin::UR5),
        NoFriction,
        ObserverOptions::new(DT),
        o,
    ) {
        Ok(_) => String::from("accepted"),
        Err(e) => e.to_string(),
    }
}

type Setter = Box<dyn Fn(&mut SupervisorOptions<f64, 6>)>;

/// Item 8: thresholds 0, negative, NaN or infinite, negative or NaN timings, out-of-range
/// fractions are rejected with the field, the joint and the value in the message.
#[test]
fn bad_supervisor_options_are_rejected_by_name() {
    for (bad, value) in [
        (0.0, "0"),
        (-1.0, "-1"),
        (f64::NAN, "NaN"),
        (f64::INFINITY, "inf"),
    ] {
        let mut n = V6::repeat(2.0);
        n[3] = bad;
        let msg = sup_error(SupervisorOptions::new(n, V6::repeat(1.0)));
        assert!(
            msg.contains("lpob_thresholds.rest[4]") && msg.contains(value),
            "{msg}"
        );
        let msg = sup_error(SupervisorOptions::new(V6::repeat(1.0), n));
        assert!(msg.contains("impact_thresholds.rest[4]"), "{msg}");
    }
    let base = SupervisorOptions::new(V6::repeat(1.0), V6::repeat(1.0));
    let cases: [(&str, Setter); 11] = [
        (
            "lpob_envelope.speed",
            Box::new(|o| o.lpob_envelope.speed[2] = -0.1),
        ),
        (
            "lpob_envelope.gravity",
            Box::new(|o| o.lpob_envelope.gravity[0] = f64::NAN),
        ),
        // A collision's own dynamic torque would lift N1 as fast as its residual.
        (
            "lpob_envelope.dynamic",
            Box::new(|o| {
                o.lpob_envelope.dynamic[1] = 0.6;
                o.lpob_envelope.change[1] = 0.4;
            }),
        ),
        (
            "lpob_envelope.hold",
            Box::new(|o| o.lpob_envelope.hold = -1.0),
        ),
        ("onset_fraction", Box::new(|o| o.onset_fraction = 2.0)),
        ("pause_after", Box::new(|o| o.pause_after = f64::NAN)),
        ("pause_after", Box::new(|o| o.pause_after = -0.5)),
        ("resume_after", Box::new(|o| o.resume_after = f64::INFINITY)),
        ("release_fraction", Box::new(|o| o.release_fraction = 1.5)),
        ("isolation.window", Box::new(|o| o.isolation.window = -1.0)),
        (
            "standstill_speed",
            Box::new(|o| o.joint_states.standstill_speed = 0.0),
        ),
    ];
    for (field, set) in cases {
        let mut o = base;
        set(&mut o);
        let msg = sup_error(o);
        assert!(msg.contains(field), "{field}: {msg}");
    }
    let m = monitor();
    let bad = StartupOptions {
        a: V6::repeat(1.0),
        b: V6::zeros(),
        w: V6::repeat(f64::NAN),
        g: V6::zeros(),
        window: 0.5,
        standstill_speed: 1e-3,
    };
    let msg = m.with_startup_correction(bad).err().unwrap().to_string();
    assert!(msg.contains("startup.w"), "{msg}");
    let bad = StartupOptions {
        w: V6::zeros(),
        window: f64::NAN,
        ..bad
    };
    assert!(monitor().with_startup_correction(bad).is_err());
}

transfer_function! {
    /// A pole in the right half-plane.
    Unstable { k } = k / (s - k);
    /// An integrator (marginal).
    Integrator { k } = k / (s + 0 * k);
}

/// Item 8: unstable or marginal filters are rejected at construction (`LowPass1::new(−100)`,
/// `LowPass1::new(0)`, k/(s − k), k/s): their residual would drift or diverge.
#[test]
fn unstable_filters_are_rejected() {
    let o = ObserverOptions::<f64, 6>::new(DT);
    let d = || ChainDynamics::new(builtin::UR5);
    let unstable = |r: Result<(), ConfigError>| {
        assert!(
            matches!(r, Err(ConfigError::UnstableFilter { .. })),
            "{r:?}"
        );
    };
    unstable(ConvolutionObserver::new(d(), NoFriction, LowPass1::new(-100.0), o).map(|_| ()));
    unstable(ConvolutionObserver::new(d(), NoFriction, LowPass1::new(0.0), o).map(|_| ()));
    unstable(ConvolutionObserver::new(d(), NoFriction, Unstable::new(100.0), o).map(|_| ()));
    unstable(ConvolutionObserver::new(d(), NoFriction, Integrator::new(100.0), o).map(|_| ()));
    assert!(ConvolutionObserver::new(d(), NoFriction, LowPass1::new(100.0), o).is_ok());
}

/// The simulator validates its arguments (the simulate issue): a force on link 0 or 7 of a
/// 6-joint arm, dt = 0 or < 0, no substeps, a zero direction, a negative duration are typed
/// errors, not a panic, an endless loop or an empty run.
#[test]
fn simulator_arguments_are_validated() {
    use robots::simulation::SimError;
    let traj = motion([0.0; 6], [0.1; 6], 0.1, 1.0);
    let new =
        |dt: f64, sub: usize| Simulator::new(builtin::UR5, NoFriction, gains(), traj, dt, sub);
    assert!(matches!(new(0.0, 10), Err(SimError::Period(_))));
    assert!(matches!(new(-1e-3, 10), Err(SimError::Period(_))));
    assert!(matches!(new(f64::NAN, 10), Err(SimError::Period(_))));
    assert!(matches!(new(1e-3, 0), Err(SimError::Substeps)));
    let mut sim = new(1e-3, 10).unwrap();
    let hit = |link: usize, dir: [f64; 3], duration: f64| ExternalForce {
        link,
        point: Vector3::new(0.0, 0.0, 0.1),
        direction: Vector3::from(dir),
        profile: ForceProfile::HalfSine {
            start: 0.5,
            duration,
            peak: 100.0,
        },
    };
    assert!(matches!(
        sim.push(hit(0, [0.0, 0.0, 1.0], 0.02)),
        Err(SimError::Link { link: 0, links: 6 })
    ));
    assert!(matches!(
        sim.push(hit(7, [0.0, 0.0, 1.0], 0.02)),
        Err(SimError::Link { link: 7, .. })
    ));
    assert!(sim.push(hit(3, [0.0, 0.0, 0.0], 0.02)).is_err());
    assert!(sim.push(hit(3, [0.0, 0.0, 1.0], -0.02)).is_err());
    assert!(sim.push(hit(3, [0.0, 0.0, 1.0], 0.02)).is_ok());
    assert!(sim.run(-1.0).is_err());
    assert!(sim.run(f64::INFINITY).is_err());
    assert_eq!(sim.run(0.01).unwrap().len(), 10);
    let bad_gains = PdGains {
        kp: V6::repeat(f64::NAN),
        kd: V6::zeros(),
    };
    assert!(Simulator::new(builtin::UR5, NoFriction, bad_gains, traj, 1e-3, 10).is_err());
}

/// The envelope's slope floors are checked where the calibration reads them (a negative or NaN
/// floor is an error naming it), and a hold of 0, which leaves the model torque's change at 0,
/// sets no change floor: the calibration the workflow derives from it (dt / hold) must not turn
/// a valid hold into an infinite floor. On the first 5 s of the vendored `clean` `calib_free`.
#[test]
fn calibration_floors_are_checked_and_a_zero_hold_calibrates() {
    use observer_core::CalibrationOptions;
    use tauwatch::workflow::{fit_detector, no_friction, CalibrationSetup};
    let log: Vec<tauwatch::log::Sample<6>> =
        tauwatch::log::read_log::<6>(&common::cli::session("clean").join("calib_free.csv.gz"))
            .unwrap()
            .into_iter()
            .take(5000)
            .collect();
    let setup = CalibrationSetup::new(builtin::UR5, no_friction(), DT);
    let run = |o: CalibrationOptions<f64>| fit_detector(&setup, &[(&log, &[])], o);
    for bad in [-0.1, f64::NAN] {
        for field in ["envelope_change_floor", "envelope_dynamic_floor"] {
            let mut o = CalibrationOptions::default();
            if field == "envelope_change_floor" {
                o.envelope_change_floor = bad;
            } else {
                o.envelope_dynamic_floor = bad;
            }
            let msg = run(o).err().map(|e| e.to_string()).unwrap_or_default();
            assert!(msg.contains(field), "{field} = {bad}: {msg:?}");
        }
    }
    let zero_hold = CalibrationOptions {
        envelope_hold: 0.0,
        ..CalibrationOptions::default()
    };
    let cal = run(zero_hold).expect("a hold of 0 calibrates");
    let change = cal.calibration.lpob_envelope.change;
    assert!(change.iter().all(|c| c.is_finite()), "{change:?}");
}

//! Detection on data unlike its own model, and inputs that must not blind the monitor.
//!
//! * A simulated UR5 whose plant differs from the observer's model (masses ±5 %, centres of mass
//!   shifted by 1–2 cm, Coulomb + viscous joint friction the observer knows only to 10 %,
//!   measurement noise on τ, q and q̇): calibrated with the library's rule on a collision-free
//!   run and a labeled push run of other motions, then a test run with a push and an impact.
//! * Non-finite and absurd samples: rejected, reported, bridged; the monitor keeps detecting and
//!   never turns a NaN into a number; a long outage restarts the observers; `reset`.
//! * Every option and filter validated at construction, with the field and value named.

mod common;

use common::finite::amax;
use common::scoring::{Score, TruthEvent};
use filters::paper::paper_monitor;
use filters::LowPass1;
use nalgebra::{SVector, Vector3};
use observer_core::{
    transfer_function, CalibrationOptions, ConfigError, ConvolutionObserver, EpisodeKind,
    NoFriction, ObserverOptions, Signal, StartupOptions, SupervisorOptions,
};
use robots::friction::{SmoothStribeck, StribeckParams};
use robots::simulation::{
    ExternalForce, ForceProfile, PdGains, PointToPoint, Sample as SimSample, Simulator,
};
use robots::{builtin, ChainDynamics, SerialChain};
use tauwatch::log::{Label, Sample};
use tauwatch::replay::{build_monitor, calibrate, friction_model, replay};

type V6 = SVector<f64, 6>;
const DT: f64 = 1e-3;

/// A deterministic normal generator (xorshift64* and Box–Muller), so runs repeat exactly.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
    fn vector(&mut self, sigma: f64) -> V6 {
        V6::from_fn(|_, _| sigma * self.normal())
    }
}

/// The simulated arm: the UR5 with masses changed by ±5 % and centres of mass moved by 1–2 cm.
fn plant_model() -> SerialChain<f64, 6> {
    let mut m = builtin::UR5;
    let scale = [1.05, 0.95, 1.04, 0.96, 1.05, 0.95];
    let shift = [0.01, -0.02, 0.015, -0.01, 0.01, -0.01];
    for (i, j) in m.joints.iter_mut().enumerate() {
        j.mass *= scale[i];
        j.inertia *= scale[i];
        j.com += Vector3::new(shift[i], -0.5 * shift[i], 0.5 * shift[i]);
    }
    m
}

const COULOMB: [f64; 6] = [2.0, 1.5, 1.2, 0.4, 0.4, 0.3];
const VISCOUS: [f64; 6] = [1.5, 1.2, 1.0, 0.6, 0.6, 0.5];

fn plant_friction() -> SmoothStribeck<f64, 6> {
    let mut joints = [StribeckParams::zero(); 6];
    for i in 0..6 {
        joints[i].coulomb = COULOMB[i];
        joints[i].viscous = VISCOUS[i];
    }
    SmoothStribeck {
        joints,
        epsilon: 0.02,
    }
}

fn gains() -> PdGains<6> {
    PdGains {
        kp: V6::from([900.0, 900.0, 600.0, 100.0, 100.0, 40.0]),
        kd: V6::from([60.0, 60.0, 45.0, 8.0, 8.0, 3.0]),
    }
}

fn motion(from: [f64; 6], to: [f64; 6], start: f64, duration: f64) -> PointToPoint<6> {
    PointToPoint {
        from: V6::from(from),
        to: V6::from(to),
        start,
        duration,
    }
}

/// Simulates and logs with noise (τ 0.1 N·m, q 1e-5 rad, q̇ 2e-4 rad/s), as a drive would.
fn simulate(
    trajectory: PointToPoint<6>,
    forces: &[ExternalForce],
    seconds: f64,
    seed: u64,
) -> (Vec<Sample<6>>, Vec<SimSample<6>>) {
    let mut sim =
        Simulator::new(plant_model(), plant_friction(), gains(), trajectory, DT, 10).unwrap();
    for f in forces {
        sim.push(*f).unwrap();
    }
    let truth = sim.run(seconds).expect("the simulation stays physical");
    let mut noise = Noise(seed);
    let log = truth
        .iter()
        .map(|s| Sample {
            t: s.t,
            q: s.q + noise.vector(1e-5),
            qd: s.qd + noise.vector(2e-4),
            tau: s.tau_motor + noise.vector(0.1),
        })
        .collect();
    (log, truth)
}

fn force(link: usize, z: f64, direction: [f64; 3], profile: ForceProfile) -> ExternalForce {
    ExternalForce {
        link,
        point: Vector3::new(0.0, 0.0, z),
        direction: Vector3::from(direction).normalize(),
        profile,
    }
}

/// The ground truth of one force from the simulated external torque.
fn truth_event(
    kind: EpisodeKind,
    link: usize,
    start: f64,
    end: f64,
    sim: &[SimSample<6>],
) -> TruthEvent {
    let mut peak = [0.0f64; 6];
    for s in sim.iter().filter(|s| s.t >= start && s.t <= end) {
        for i in 0..6 {
            peak[i] = peak[i].max(s.tau_ext[i].abs());
        }
    }
    TruthEvent {
        kind,
        link,
        t_start: start,
        t_end: end,
        peak_tau: peak,
    }
}

/// The plant differs from the model in masses, centres of mass, friction and noise. The
/// library's calibration (inertial correction, then the threshold rule) on a collision-free run
/// and a labeled push run of two other motions gives a detector that, on a third motion with a
/// 40 N push on link 3 and a 200 N, 15 ms impact on link 2, reports exactly one contact and one
/// collision, with acceptable links, no false alarm, and the collision within 10 ms.
#[test]
fn calibrated_detector_holds_on_a_plant_unlike_its_model() {
    let a = [0.0, -1.2, 1.4, -0.5, 1.2, 0.0];
    let b = [0.6, -0.8, 1.0, -1.0, 1.5, 0.4];
    let c = [-0.4, -1.0, 1.6, -0.7, 0.9, -0.3];
    let (free, _) = simulate(motion(a, b, 0.5, 2.5), &[], 3.5, 1);
    let pushes = [(2usize, 1.0, 1.3), (4, 3.0, 1.2)];
    let push_forces: Vec<ExternalForce> = pushes
        .iter()
        .map(|&(link, start, dur)| {
            force(
                link,
                0.15,
                [0.3, 1.0, -0.5],
                ForceProfile::RaisedCosine {
                    start,
                    duration: dur,
                    peak: 30.0,
                },
            )
        })
        .collect();
    let (push_log, _) = simulate(motion(b, c, 0.5, 3.0), &push_forces, 5.0, 2);
    let labels: Vec<Label> = pushes
        .iter()
        .map(|&(link, start, dur)| Label {
            kind: "contact".into(),
            link,
            t_start: start,
            t_end: start + dur,
        })
        .collect();
    // The observer knows the friction only to ±10 % (an identification's error).
    let model_fc: [f64; 6] =
        std::array::from_fn(|i| COULOMB[i] * if i % 2 == 0 { 1.1 } else { 0.9 });
    let model_fv: [f64; 6] =
        std::array::from_fn(|i| VISCOUS[i] * if i % 2 == 0 { 0.9 } else { 1.1 });
    let friction = friction_model(&model_fc, &model_fv);
    let cal = calibrate(
        builtin::UR5,
        friction,
        DT,
        &[(&free, &[]), (&push_log, &labels)],
        CalibrationOptions::default(),
    )
    .unwrap();
    let c2 = &cal.calibration;
    println!(
        "N1 rest {:.2?}\nN1 moving {:.2?}\nN2 rest {:.2?}\nN2 moving {:.2?}",
        c2.lpob.rest, c2.lpob.moving, c2.impact.rest, c2.impact.moving
    );
    if let Some(i) = &cal.inertial {
        println!(
            "inertial fit: rms {:.3} -> {:.3} N·m",
            i.rms_before, i.rms_after
        );
    }
    let test_forces = [
        force(
            3,
            0.25,
            [0.0, 0.3, -1.0],
            ForceProfile::RaisedCosine {
                start: 0.8,
                duration: 1.2,
                peak: 40.0,
            },
        ),
        force(
            2,
            0.2,
            [0.2, -1.0, 0.1],
            ForceProfile::HalfSine {
                start: 2.9,
                duration: 0.015,
                peak: 200.0,
            },
        ),
    ];
    let (test_log, test_truth) = simulate(motion(c, a, 0.5, 3.0), &test_forces, 4.5, 3);
    let mut monitor = build_monitor(cal.model, friction, DT, c2.supervisor_options()).unwrap();
    let r = replay(&mut monitor, &test_log);
    for e in &r.episodes {
        println!("{e}");
    }
    let truth = [
        truth_event(EpisodeKind::Contact, 3, 0.8, 2.0, &test_truth),
        truth_event(EpisodeKind::Collision, 2, 2.9, 2.915, &test_truth),
    ];
    let mut score = Score::default();
    score.add("simulated", &truth, &r.episodes);
    for p in &score.problems {
        println!("  {p}");
    }
    assert!(r.faults.is_empty());
    assert_eq!(score.found, 2);
    assert_eq!(score.false_alarms, 0);
    assert_eq!(score.kind_right, 2);
    assert_eq!(score.link_right, 2);
    let delay = score.max_delay_ms();
    assert!(delay.is_finite() && delay <= 10.0, "delay {delay} ms");
}

/// A clean simulated run with a 150 N impact on link 2 at 2.6 s, for the fault tests.
fn impact_run() -> Vec<SimSample<6>> {
    let mut sim = Simulator::new(
        builtin::UR5,
        NoFriction,
        gains(),
        motion(
            [0.0, -1.2, 1.4, -0.5, 1.2, 0.0],
            [0.8, -0.6, 0.8, -0.9, 1.6, 0.5],
            0.2,
            3.0,
        ),
        DT,
        10,
    )
    .unwrap();
    sim.push(force(
        2,
        0.2,
        [0.0, 0.0, -1.0],
        ForceProfile::HalfSine {
            start: 2.6,
            duration: 0.02,
            peak: 150.0,
        },
    ))
    .unwrap();
    sim.run(3.0).unwrap()
}

fn monitor() -> filters::paper::PaperMonitor<f64, ChainDynamics<f64, 6>, NoFriction, 6> {
    paper_monitor(
        ChainDynamics::new(builtin::UR5),
        NoFriction,
        ObserverOptions::new(DT),
        SupervisorOptions::new(V6::repeat(1.0), V6::repeat(1.0)),
    )
    .unwrap()
}

/// Item 8: NaN in q, +∞ in τ, NaN in q̇ and a 1e9 N·m spike, one sample each, before an impact:
/// each is rejected and reported (bridged by the last valid sample), every output stays finite,
/// nothing is detected before the impact, the impact is a collision within 10 ms, and the
/// episodes' JSON parses with no NaN or infinity in it.
#[test]
fn bad_samples_are_rejected_and_the_monitor_keeps_detecting() {
    let run = impact_run();
    let mut m = monitor();
    let mut faults = Vec::new();
    let mut episodes = Vec::new();
    for (k, s) in run.iter().enumerate() {
        let (mut q, mut qd, mut tau) = (s.q, s.qd, s.tau_motor);
        match k {
            1000 => q[1] = f64::NAN,
            1200 => tau[2] = f64::INFINITY,
            1400 => qd[0] = f64::NAN,
            1500 => tau[4] = 1e9,
            _ => {}
        }
        let out = m.step(&q, &qd, &tau);
        assert!(
            amax(&out.lpob).is_finite()
                && amax(&out.bpob).is_finite()
                && amax(&out.impact).is_finite(),
            "sample {k}"
        );
        if let Some(f) = out.fault {
            faults.push((k, f));
        }
        episodes.extend(out.closed);
    }
    episodes.extend(m.finish());
    let at: Vec<(usize, Signal, usize, bool)> = faults
        .iter()
        .map(|(k, f)| (*k, f.signal, f.joint, f.bridged))
        .collect();
    assert_eq!(
        at,
        [
            (1000, Signal::Position, 2, true),
            (1200, Signal::Torque, 3, true),
            (1400, Signal::Velocity, 1, true),
            (1500, Signal::Torque, 5, true)
        ]
    );
    assert_eq!(episodes.len(), 1, "{episodes:?}");
    assert_eq!(episodes[0].kind, EpisodeKind::Collision);
    assert!(episodes[0].t_detect >= 2.6 && episodes[0].t_detect <= 2.61);
    let json = serde_json::to_string(&episodes[0]).unwrap();
    assert!(!json.contains("NaN") && !json.contains("inf"));
    let back: observer_core::Episode<f64, 6> = serde_json::from_str(&json).unwrap();
    assert_eq!(back, episodes[0], "an episode survives JSON unchanged");
}

/// A 50 ms outage (all NaN): the first five samples are bridged, then the observers stop and
/// restart at the next valid sample; no false alarm follows the restart and the later impact is
/// still detected. `reset` returns the monitor to its constructed state (same outputs again).
#[test]
fn a_long_outage_restarts_the_observers_and_reset_starts_over() {
    let run = impact_run();
    let mut m = monitor();
    let mut bridged = 0;
    let mut stopped = 0;
    let mut episodes = Vec::new();
    let nan = V6::repeat(f64::NAN);
    for (k, s) in run.iter().enumerate() {
        let out = if (1500..1550).contains(&k) {
            m.step(&nan, &nan, &nan)
        } else {
            m.step(&s.q, &s.qd, &s.tau_motor)
        };
        assert!(amax(&out.lpob).is_finite());
        match out.fault {
            Some(f) if f.bridged => bridged += 1,
            Some(_) => stopped += 1,
            None => {}
        }
        episodes.extend(out.closed);
    }
    episodes.extend(m.finish());
    assert_eq!((bridged, stopped), (5, 45));
    assert_eq!(episodes.len(), 1, "{episodes:?}");
    assert_eq!(episodes[0].kind, EpisodeKind::Collision);

    m.reset();
    let mut fresh = monitor();
    for s in run.iter().take(800) {
        let a = m.step(&s.q, &s.qd, &s.tau_motor);
        let b = fresh.step(&s.q, &s.qd, &s.tau_motor);
        assert_eq!(a.lpob, b.lpob);
        assert_eq!(a.impact, b.impact);
    }
}

/// `step_block` (the dynamics of four samples at once, in SIMD lanes) gives the outputs of `step`
/// one by one, compared with `==` field by field (events and episodes included), on the impact
/// run with single bad samples and a 50 ms outage, cut into blocks of irregular lengths (so
/// that bridged, stopped and restarted samples fall inside a batch of four and in the
/// remainders). The sink sees the monitor as the step left it and the sample of the output, and
/// its error stops the block.
#[test]
fn step_block_equals_step_one_by_one() {
    let run = impact_run();
    let nan = V6::repeat(f64::NAN);
    let samples: Vec<(V6, V6, V6)> = run
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let (mut q, mut qd, mut tau) = (s.q, s.qd, s.tau_motor);
            match k {
                1001 => q[1] = f64::NAN,
                1202 => tau[2] = f64::INFINITY,
                1403 => qd[0] = f64::NAN,
                1500 => tau[4] = 1e9,
                1700..=1749 => (q, qd, tau) = (nan, nan, nan),
                _ => {}
            }
            (q, qd, tau)
        })
        .collect();
    let mut one = monitor();
    let expected: Vec<_> = samples
        .iter()
        .map(|(q, qd, tau)| one.step(q, qd, tau))
        .collect();
    assert!(expected.iter().any(|o| o.closed.is_some()));
    assert!(expected.iter().any(|o| o.fault.is_some_and(|f| !f.bridged)));

    let mut m = monitor();
    let mut got = Vec::new();
    let mut at = 0;
    for len in [1usize, 2, 3, 4, 5, 7, 64, 1023, 4, 9].iter().cycle() {
        if at >= samples.len() {
            break;
        }
        let end = (at + len).min(samples.len());
        m.step_block(&samples[at..end], |m, s, o| {
            assert!(
                std::ptr::eq(s, &samples[got.len()]),
                "the sample of this output"
            );
            assert_eq!(m.supervisor().priority(), o.priority);
            got.push(*o);
            Ok::<(), ()>(())
        })
        .unwrap();
        at = end;
    }
    assert_eq!(got.len(), expected.len());
    for (k, (a, b)) in got.iter().zip(&expected).enumerate() {
        // A fault's value may be NaN: compare it bit for bit, the rest with `==`.
        let fault = |o: &observer_core::MonitorOutput<f64, 6>| {
            o.fault
                .map(|f| (f.signal, f.joint, f.bridged, f.value.to_bits()))
        };
        let same = a.lpob == b.lpob
            && a.bpob == b.bpob
            && a.impact == b.impact
            && a.priority == b.priority
            && a.event == b.event
            && a.closed == b.closed
            && fault(a) == fault(b);
        assert!(same, "sample {k}: {a:?} != {b:?}");
    }
    assert_eq!(m.finish(), one.finish());

    let mut m = monitor();
    let mut seen = 0;
    let r = m.step_block(&samples[..100], |_, _, _| {
        seen += 1;
        if seen == 10 {
            Err("full disk")
        } else {
            Ok(())
        }
    });
    assert_eq!((r, seen), (Err("full disk"), 10));
}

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
    let cases: [(&str, Setter); 7] = [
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

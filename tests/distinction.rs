//! Issue 4 items 4–5: the supervisor's three priorities and timings (Sect. 4.3, 5.5) on
//! synthetic residuals with exact timings, the full LPOB + BPOB monitor on a simulated UR5
//! run, and the start-of-motion correction of Eq. 34.

#[path = "common/sim.rs"]
mod sim;

use filters::paper::paper_monitor;
use nalgebra::SVector;
use observer_core::{
    CollisionReaction, EventKind, NoFriction, ObserverOptions, Priority, Reaction, StartupOptions,
    Supervisor, SupervisorOptions,
};
use robots::friction::SmoothStribeck;
use robots::{builtin, ChainDynamics};
use sim::{force, impact, push, run, run_with, DT};

type V6 = SVector<f64, 6>;

fn thresholds() -> SupervisorOptions<f64, 6> {
    SupervisorOptions::new(V6::repeat(5.0), V6::repeat(5.0))
}

/// Drives a supervisor with residual functions of time; returns (time, event) pairs.
fn drive(
    sup: &mut Supervisor<f64, 6>,
    seconds: f64,
    lpob: impl Fn(f64) -> V6,
    bpob: impl Fn(f64) -> V6,
) -> Vec<(f64, observer_core::Event<f64, 6>)> {
    let n = (seconds / DT).round() as usize;
    (0..n)
        .filter_map(|k| {
            let t = k as f64 * DT;
            sup.step(t, &lpob(t), &bpob(t)).map(|e| (t, e))
        })
        .collect()
}

fn on_joint3(v: f64) -> V6 {
    V6::from([0.0, 4.0, v, 0.0, 0.0, 0.0])
}

/// A contact of 1.2 s on link 3: start at 1.0 s, pause 0.5 s later, resume 2 s after it ends
/// (sample times exact to one period). Priority is Contact from start to resume.
#[test]
fn contact_pauses_after_half_a_second_and_resumes_two_seconds_after() {
    let mut sup = Supervisor::new(thresholds());
    let events = drive(
        &mut sup,
        5.0,
        |t| on_joint3(if (1.0..2.2).contains(&t) { 8.0 } else { 0.0 }),
        |_| V6::repeat(1.0),
    );
    let kinds: Vec<EventKind> = events.iter().map(|(_, e)| e.kind).collect();
    assert_eq!(
        kinds,
        [
            EventKind::ContactStart,
            EventKind::ContactPause,
            EventKind::ContactResume
        ]
    );
    let near = |a: f64, b: f64| (a - b).abs() <= 1.5 * DT;
    assert!(near(events[0].0, 1.0));
    assert!(near(events[1].0, 1.5), "pause at {}", events[1].0);
    assert!(near(events[2].0, 4.2), "resume at {}", events[2].0);
    let pause = &events[1].1;
    assert_eq!(pause.reaction, Reaction::Pause);
    assert_eq!(pause.link, Some(3));
    assert_eq!(pause.direction, [0, 0, 1, 0, 0, 0]);
    assert!(near(pause.start_time, 1.0));
    assert_eq!(pause.peak_lpob[2], 8.0);
    assert_eq!(events[2].1.reaction, Reaction::Resume);
    assert_eq!(sup.priority(), Priority::Normal);
}

/// A touch shorter than 0.5 s does not pause the task; a contact that returns during the 2 s
/// wait postpones the resume.
#[test]
fn short_touch_and_returning_contact() {
    let mut sup = Supervisor::new(thresholds());
    let events = drive(
        &mut sup,
        1.0,
        |t| on_joint3(if (0.2..0.5).contains(&t) { -7.0 } else { 0.0 }),
        |_| V6::zeros(),
    );
    let kinds: Vec<EventKind> = events.iter().map(|(_, e)| e.kind).collect();
    assert_eq!(kinds, [EventKind::ContactStart, EventKind::ContactEnd]);
    assert_eq!(events[0].1.direction[2], -1);

    let mut sup = Supervisor::new(thresholds());
    let lp = |t: f64| {
        on_joint3(if (0.0..1.0).contains(&t) || (2.0..2.3).contains(&t) {
            9.0
        } else {
            0.0
        })
    };
    let events = drive(&mut sup, 6.0, lp, |_| V6::zeros());
    let kinds: Vec<EventKind> = events.iter().map(|(_, e)| e.kind).collect();
    assert_eq!(
        kinds,
        [
            EventKind::ContactStart,
            EventKind::ContactPause,
            EventKind::ContactResume
        ]
    );
    assert!(
        (events[2].0 - 4.3).abs() <= 1.5 * DT,
        "resume at {}",
        events[2].0
    );
}

/// The BPOB over N2 is a collision: one event at once, with the retreat direction, latched
/// (no later events, priority stays Collision) until reset. JSON output parses.
#[test]
fn collision_is_immediate_and_latched() {
    let mut opts = thresholds();
    opts.reaction = CollisionReaction::Retreat;
    let mut sup = Supervisor::new(opts);
    let lp = |t: f64| {
        if t >= 3.0 {
            V6::from([0.0, -12.0, -6.0, 0.0, 0.0, 0.0])
        } else {
            V6::zeros()
        }
    };
    let bp = |t: f64| {
        if (3.0..3.03).contains(&t) {
            V6::from([0.0, -9.0, -3.0, 0.0, 0.0, 0.0])
        } else {
            V6::zeros()
        }
    };
    let events = drive(&mut sup, 5.0, lp, bp);
    assert_eq!(events.len(), 1, "latched: {events:?}");
    let (t, e) = &events[0];
    assert!((t - 3.0).abs() <= 1.5 * DT);
    assert_eq!(e.kind, EventKind::Collision);
    assert_eq!(e.link, Some(3));
    assert_eq!(
        e.reaction,
        Reaction::Retreat {
            joint: 3,
            direction: -1
        }
    );
    assert_eq!(sup.priority(), Priority::Collision);
    let mut json = String::new();
    e.write_json(&mut json).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["kind"], "collision");
    assert_eq!(v["link"], 3);
    assert_eq!(v["reaction"]["retreat"]["direction"], -1);
    assert_eq!(v["peak_lpob"][1], -12.0);
    sup.reset();
    assert_eq!(sup.priority(), Priority::Normal);
}

/// The full monitor on a simulated UR5 run: a 1.5 s push on link 3 (30 N) is a contact that
/// pauses the task; a 20 ms, 120 N impact on link 2 at 2.6 s is a collision detected within
/// 15 ms and isolated to link 2. Thresholds N1 = N2 = 5 N·m on joints 1–3.
#[test]
fn monitor_on_simulated_push_then_impact() {
    let samples = run(
        &[
            force(3, push(0.5, 1.5, 30.0), true),
            force(2, impact(2.6, 0.02, 120.0), true),
        ],
        3.2,
    );
    let sup = SupervisorOptions::new(
        V6::from([5.0, 5.0, 5.0, 2.0, 2.0, 2.0]),
        V6::from([5.0, 5.0, 5.0, 2.0, 2.0, 2.0]),
    );
    let mut m = paper_monitor(
        ChainDynamics::new(builtin::UR5),
        NoFriction,
        ObserverOptions::new(DT),
        sup,
    )
    .unwrap();
    let mut events = Vec::new();
    for s in &samples {
        if let Some(e) = m.step(&s.q, &s.qd, &s.tau_motor).event {
            println!(
                "{:>6.3} s {:?} link {:?} start {:.3}",
                e.detection_time, e.kind, e.link, e.start_time
            );
            events.push(e);
        }
    }
    let kinds: Vec<EventKind> = events.iter().map(|e| e.kind).collect();
    assert_eq!(
        kinds,
        [
            EventKind::ContactStart,
            EventKind::ContactPause,
            EventKind::Collision
        ]
    );
    // While the push builds up, joint 2 (longer lever arm) crosses its threshold first, so the
    // scan of Eq. 32 can only name link 2 at the start; once joint 3 exceeds too it names link 3.
    assert!(matches!(events[0].link, Some(2) | Some(3)));
    assert_eq!(events[1].link, Some(3));
    assert!((events[1].detection_time - events[0].detection_time - 0.5).abs() <= 1.5 * DT);
    let hit = &events[2];
    assert_eq!(hit.link, Some(2));
    assert!(
        hit.detection_time >= 2.6 && hit.detection_time - 2.6 < 0.015,
        "latency {}",
        hit.detection_time - 2.6
    );
    assert_eq!(hit.reaction, Reaction::Stop);
}

fn plant() -> SmoothStribeck<f64, 6> {
    sim::heavy_joint_friction(6.0)
}

/// The observer's friction model lacks the Stribeck breakaway term (as a Coulomb + viscous fit
/// would), so while the arm leaves standstill the residual shows a burst near the 6 N·m
/// breakaway. Item 4: with Δτ = a·W (a = 1, W = 6.5 N·m, b = 0) during 0.5 s after motion onset,
/// no joint exceeds N1 = 3 N·m in that window; without it the LPOB does (a false alarm); and a
/// real 120 N impact at 0.35 s, inside the window, is still detected.
#[test]
fn startup_correction_removes_onset_false_alarm_only() {
    let model_friction = {
        let mut f = plant();
        for j in &mut f.joints {
            j.stribeck = 0.0;
        }
        f
    };
    let startup = StartupOptions {
        a: V6::repeat(1.0),
        b: V6::zeros(),
        w: V6::from([6.5, 6.5, 6.5, 0.0, 0.0, 0.0]),
        g: V6::zeros(),
        window: 0.5,
        standstill_speed: 1e-3,
    };
    let sup = SupervisorOptions::new(V6::repeat(3.0), V6::repeat(50.0));
    let window_peak = |samples: &[robots::simulation::Sample<6>], corrected: bool| {
        let m = paper_monitor(
            ChainDynamics::new(builtin::UR5),
            model_friction,
            ObserverOptions::new(DT),
            sup,
        )
        .unwrap();
        let mut m = if corrected {
            m.with_startup_correction(startup)
        } else {
            m
        };
        let mut peak: f64 = 0.0;
        let mut first_event = None;
        for s in samples {
            let out = m.step(&s.q, &s.qd, &s.tau_motor);
            if s.t < 0.65 {
                peak = peak.max(out.lpob.abs().max());
                if first_event.is_none() {
                    first_event = out.event.map(|e| e.detection_time);
                }
            }
        }
        (peak, first_event)
    };
    let quiet = run_with(plant(), &[], 0.7);
    let (raw, raw_event) = window_peak(&quiet, false);
    let (fixed, fixed_event) = window_peak(&quiet, true);
    println!("onset LPOB peak without correction {raw:.2} N·m (event {raw_event:?}), with {fixed:.2} N·m (event {fixed_event:?})");
    assert!(
        raw > 3.0 && raw_event.is_some(),
        "the scenario must show the onset false alarm"
    );
    assert!(fixed < 3.0 && fixed_event.is_none());
    let hit = run_with(plant(), &[force(3, impact(0.35, 0.02, 120.0), true)], 0.7);
    let (_, hit_event) = window_peak(&hit, true);
    let t = hit_event.expect("the impact inside the onset window is detected");
    assert!((0.35..0.37).contains(&t), "detected at {t}");
}

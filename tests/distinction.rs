//! The supervisor (Sect. 4.3, 5.5) on synthetic residuals with exact timings: episodes and
//! their hysteresis, the contact/collision shape test, isolation after the peak, the reaction
//! timings; the full LPOB + BPOB monitor on simulated UR5 runs; the start-of-motion correction
//! of Eq. 34.

#[path = "common/finite.rs"]
mod finite;
use finite::{amax, nan_max};
#[path = "common/sim.rs"]
mod sim;

use filters::paper::paper_monitor;
use nalgebra::SVector;
use observer_core::{
    CollisionReaction, Episode, EpisodeKind, Event, EventKind, Motion, NoFriction, ObserverOptions,
    Priority, Reaction, StartupOptions, Supervisor, SupervisorOptions,
};
use robots::model::friction::SmoothStribeck;
use robots::{model::builtin, ChainDynamics};
use sim::{force, impact, push, run, run_with, DT};

type V6 = SVector<f64, 6>;

fn thresholds() -> SupervisorOptions<f64, 6> {
    SupervisorOptions::new(V6::repeat(5.0), V6::repeat(5.0))
}

/// What a supervisor produced over a run.
#[derive(Default, Debug)]
struct Trace {
    events: Vec<(f64, Event<f64, 6>)>,
    closed: Vec<Episode<f64, 6>>,
}

/// Drives a supervisor (joints at rest) with LPOB and impact-band functions of time; the BPOB
/// is taken equal to the impact band.
fn drive(
    sup: &mut Supervisor<f64, 6>,
    seconds: f64,
    lpob: impl Fn(f64) -> V6,
    impact: impl Fn(f64) -> V6,
) -> Trace {
    let mut tr = Trace::default();
    let n = (seconds / DT).round() as usize;
    for k in 0..n {
        let t = k as f64 * DT;
        let y = impact(t);
        let zero = V6::zeros();
        let at_rest = Motion {
            qd: &zero,
            dynamic: &zero,
            model: &zero,
            gravity: &zero,
            spread: &zero,
        };
        let out = sup.step(t, &at_rest, &lpob(t), &y, &y);
        if let Some(e) = out.event {
            tr.events.push((t, e));
        }
        if let Some(e) = out.closed {
            tr.closed.push(e);
        }
    }
    tr
}

fn kinds(tr: &Trace) -> Vec<EventKind> {
    tr.events.iter().map(|(_, e)| e.kind).collect()
}

/// A force on link 3: joint 3 sees `v`, joint 2 (shorter lever here) 40 % of it.
fn on_joint3(v: f64) -> V6 {
    V6::from([0.0, 0.4 * v, v, 0.0, 0.0, 0.0])
}

fn near(a: f64, b: f64) -> bool {
    a.is_finite() && (a - b).abs() <= 1.5 * DT
}

/// A contact of 1.2 s on link 3: start at 1.0 s, pause 0.5 s later, resume 2 s after it ends
/// (exact to one sample). One episode, closed at the resume, ending when the contact went, with
/// both actions. Priority is Contact from start to resume.
#[test]
fn contact_pauses_after_half_a_second_and_resumes_two_seconds_after() {
    let mut sup = Supervisor::new(thresholds()).unwrap();
    let tr = drive(
        &mut sup,
        5.0,
        |t| on_joint3(if (1.0..2.2).contains(&t) { 8.0 } else { 0.0 }),
        |_| V6::repeat(1.0),
    );
    assert_eq!(
        kinds(&tr),
        [
            EventKind::ContactStart,
            EventKind::ContactPause,
            EventKind::ContactResume
        ]
    );
    assert!(near(tr.events[0].0, 1.0));
    assert!(near(tr.events[1].0, 1.5), "pause at {}", tr.events[1].0);
    assert!(near(tr.events[2].0, 4.2), "resume at {}", tr.events[2].0);
    let pause = &tr.events[1].1;
    assert_eq!(pause.reaction, Reaction::Pause);
    assert_eq!(pause.link, Some(3));
    assert_eq!(pause.direction, [0, 0, 1, 0, 0, 0]);
    assert!(near(pause.t_start, 1.0));
    assert_eq!(pause.peak_lpob[2], 8.0);
    assert_eq!(sup.priority(), Priority::Normal);
    assert_eq!(tr.closed.len(), 1);
    let ep = &tr.closed[0];
    assert_eq!(ep.kind, EpisodeKind::Contact);
    assert!(near(ep.t_end.unwrap(), 2.2), "end {:?}", ep.t_end);
    let actions: Vec<Reaction> = ep.actions().map(|a| a.reaction).collect();
    assert_eq!(actions, [Reaction::Pause, Reaction::Resume]);
}

/// A touch shorter than 0.5 s does not pause the task and ends once the residual has stayed
/// below the release level for the release time (0.1 s); the episode's end is when it went.
#[test]
fn short_touch_ends_without_pausing() {
    let mut sup = Supervisor::new(thresholds()).unwrap();
    let tr = drive(
        &mut sup,
        1.0,
        |t| on_joint3(if (0.2..0.5).contains(&t) { -7.0 } else { 0.0 }),
        |_| V6::zeros(),
    );
    assert_eq!(kinds(&tr), [EventKind::ContactStart, EventKind::ContactEnd]);
    assert_eq!(tr.events[0].1.direction[2], -1);
    assert!(near(tr.events[1].0, 0.6), "end event at {}", tr.events[1].0);
    assert_eq!(tr.closed.len(), 1);
    assert!(near(tr.closed[0].t_end.unwrap(), 0.5));
}

/// A new touch while the task waits to resume is a new episode; the task stays paused and
/// resumes 2 s after the second touch ends.
#[test]
fn returning_contact_is_a_new_episode_and_postpones_the_resume() {
    let mut sup = Supervisor::new(thresholds()).unwrap();
    let lp = |t: f64| {
        on_joint3(if (0.1..1.0).contains(&t) || (2.0..2.3).contains(&t) {
            9.0
        } else {
            0.0
        })
    };
    let tr = drive(&mut sup, 6.0, lp, |_| V6::zeros());
    assert_eq!(
        kinds(&tr),
        [
            EventKind::ContactStart,
            EventKind::ContactPause,
            EventKind::ContactStart,
            EventKind::ContactResume
        ]
    );
    assert!(near(tr.events[3].0, 4.3), "resume at {}", tr.events[3].0);
    assert_eq!(tr.closed.len(), 2);
    assert!(near(tr.closed[0].t_end.unwrap(), 1.0));
    assert!(near(tr.closed[1].t_end.unwrap(), 2.3));
}

/// Hysteresis: a push whose LPOB wiggles across N1 (5 ± 1.5 N·m at 7 Hz for 1.5 s) is one
/// episode, not one per crossing.
#[test]
fn a_wiggling_contact_is_one_episode() {
    let mut sup = Supervisor::new(thresholds()).unwrap();
    let tr = drive(
        &mut sup,
        3.0,
        |t| {
            let v = if (0.5..2.0).contains(&t) {
                5.0 + 1.5 * (2.0 * std::f64::consts::PI * 7.0 * t).sin()
            } else {
                0.0
            };
            on_joint3(v)
        },
        |_| V6::zeros(),
    );
    let starts = kinds(&tr)
        .iter()
        .filter(|k| **k == EventKind::ContactStart)
        .count();
    assert_eq!(starts, 1, "{:?}", kinds(&tr));
}

/// The impact band over N2 with the LPOB over N1 on the same joint is a collision: one event at
/// once, with the retreat direction; the link is decided after the window and reported by
/// `collision_isolated`; latched until reset. JSON output parses.
#[test]
fn collision_is_immediate_latched_and_isolated_after_the_peak() {
    let mut opts = thresholds();
    opts.reaction = CollisionReaction::Retreat;
    let mut sup = Supervisor::new(opts).unwrap();
    // Joint 2 rises first; joint 3 crosses 8 ms later (the LPOB lags the force on the distal
    // joint by its share of the lever arm): the hit is on link 3.
    let lp = |t: f64| {
        let s = ((t - 3.0) / 0.01).clamp(0.0, 1.0);
        let s3 = ((t - 3.008) / 0.01).clamp(0.0, 1.0);
        let decay = if t > 3.03 {
            (-(t - 3.03) / 0.01).exp()
        } else {
            1.0
        };
        V6::from([0.0, -12.0 * s * decay, -9.0 * s3 * decay, 0.0, 0.0, 0.0])
    };
    let y = |t: f64| {
        if (3.0..3.03).contains(&t) {
            V6::from([0.0, -9.0, -6.0, 0.0, 0.0, 0.0])
        } else {
            V6::zeros()
        }
    };
    let tr = drive(&mut sup, 5.0, lp, y);
    assert_eq!(
        kinds(&tr),
        [
            EventKind::Collision,
            EventKind::CollisionIsolated,
            EventKind::CollisionEnd
        ],
        "{tr:?}"
    );
    let (t, e) = &tr.events[0];
    assert!(*t >= 3.0 && *t - 3.0 <= 0.005, "reaction at {t}");
    assert_eq!(e.link, Some(2), "at detection only joint 2 has risen");
    assert_eq!(
        e.reaction,
        Reaction::Retreat {
            joint: 2,
            direction: -1
        }
    );
    assert_eq!(tr.events[1].1.link, Some(3), "decided after the peak");
    assert_eq!(tr.closed.len(), 1);
    assert_eq!(tr.closed[0].link, Some(3));
    assert_eq!(tr.closed[0].direction, [0, -1, -1, 0, 0, 0]);
    assert_eq!(sup.priority(), Priority::Collision);
    let json = serde_json::to_string(&tr.closed[0]).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["kind"], "collision");
    assert_eq!(v["link"], 3);
    assert_eq!(v["actions"][0]["action"]["retreat"]["direction"], -1);
    assert_eq!(v["peak_lpob"][1], -12.0);
    let json = serde_json::to_string(&e).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["kind"], "collision");
    assert_eq!(
        serde_json::from_str::<observer_core::Event<f64, 6>>(&json).unwrap(),
        *e
    );
    sup.reset();
    assert_eq!(sup.priority(), Priority::Normal);
}

/// The LPOB crosses N1 a few ms before the impact band crosses N2: the contact that opened is
/// the collision's own rise, so the event has one episode, a collision.
#[test]
fn a_contact_that_turns_into_a_collision_within_the_window_is_one_episode() {
    let mut sup = Supervisor::new(thresholds()).unwrap();
    let lp = |t: f64| on_joint3(if (1.0..1.05).contains(&t) { 9.0 } else { 0.0 });
    let y = |t: f64| on_joint3(if (1.003..1.02).contains(&t) { 6.0 } else { 0.0 });
    let tr = drive(&mut sup, 2.0, lp, |t| {
        let mut v = y(t);
        v[1] = 0.0;
        v
    });
    assert_eq!(tr.closed.len(), 1, "{:?}", tr.closed);
    assert_eq!(tr.closed[0].kind, EpisodeKind::Collision);
    assert!(near(tr.closed[0].t_start, 1.0));
    assert!(near(tr.closed[0].t_detect, 1.003));
}

/// The shape test: an impact band above N2 on a joint whose LPOB is far larger (a strong push's
/// leakage, ratio < ρ = 0.25) is not a collision; neither is a fast wiggle on a joint whose LPOB
/// is below N1 (stick-slip).
#[test]
fn impact_band_alone_is_not_a_collision() {
    let mut sup = Supervisor::new(thresholds()).unwrap();
    let tr = drive(
        &mut sup,
        2.0,
        |t| on_joint3(if (0.5..1.5).contains(&t) { 40.0 } else { 0.0 }),
        |t| on_joint3(if (0.5..1.5).contains(&t) { 8.0 } else { 0.0 }),
    );
    assert!(tr.closed.iter().all(|e| e.kind == EpisodeKind::Contact));
    let mut sup = Supervisor::new(thresholds()).unwrap();
    let tr = drive(
        &mut sup,
        2.0,
        |t| on_joint3(if (0.5..1.5).contains(&t) { 3.0 } else { 0.0 }),
        |t| on_joint3(if (0.5..0.51).contains(&t) { 8.0 } else { 0.0 }),
    );
    assert!(tr.events.is_empty(), "{:?}", kinds(&tr));
}

/// A zero-model dynamics: with G = P = Cᵀq̇ = 0 the residual is −f*τ, so feeding τ = −τ_ext
/// runs the real filters on a chosen external torque.
#[derive(Clone, Copy)]
struct NoDynamics;

impl observer_core::Inertia<f64, 6> for NoDynamics {
    fn mass_matrix(&mut self, _q: &V6) -> nalgebra::SMatrix<f64, 6, 6> {
        nalgebra::SMatrix::zeros()
    }
}
impl observer_core::CoriolisTranspose<f64, 6> for NoDynamics {
    fn coriolis_transpose_times_velocity(&mut self, _q: &V6, _qd: &V6) -> V6 {
        V6::zeros()
    }
}
impl observer_core::Gravity<f64, 6> for NoDynamics {
    fn gravity(&mut self, _q: &V6) -> V6 {
        V6::zeros()
    }
}
impl observer_core::ObserverDynamics<f64, 6> for NoDynamics {}

/// Episodes of the paper monitor fed the external torque `tau_ext(t)` on joint 2 through the
/// real LPOB, BPOB and impact band, with N1 = 0.1 N·m and N2 = 0.7 N·m (the calibration floors).
fn filtered_episodes(tau_ext: impl Fn(f64) -> f64, seconds: f64) -> Vec<Episode<f64, 6>> {
    let sup = SupervisorOptions::new(V6::repeat(0.1), V6::repeat(0.7));
    let mut m = paper_monitor(NoDynamics, NoFriction, ObserverOptions::new(DT), sup).unwrap();
    let mut out = Vec::new();
    for k in 0..(seconds / DT) as usize {
        let t = k as f64 * DT;
        let tau = V6::from([0.0, -tau_ext(t), 0.0, 0.0, 0.0, 0.0]);
        if let Some(e) = m.step(&V6::zeros(), &V6::zeros(), &tau).closed {
            out.push(e);
        }
    }
    out.extend(m.finish());
    out
}

/// The physics behind the impact floor (observer-core `calibration`): with the shape test, a
/// raised-cosine push of 100 N·m over 1 s (twice the strongest push of the UR5 sessions) is a
/// contact, while half-sine impacts of only 3 N·m are collisions, detected within 10 ms of their
/// start when they last 10–25 ms (the impacts of the UR5 sessions) and within 15 ms at 50 ms.
#[test]
fn strong_pushes_stay_contacts_and_weak_impacts_are_collisions() {
    for (amp, dur) in [(100.0, 1.0), (50.0, 1.0), (20.0, 1.8)] {
        let eps = filtered_episodes(
            |t| {
                let s = t - 0.2;
                if (0.0..dur).contains(&s) {
                    amp * 0.5 * (1.0 - (2.0 * std::f64::consts::PI * s / dur).cos())
                } else {
                    0.0
                }
            },
            dur + 1.0,
        );
        println!("push {amp} N·m over {dur} s: {eps:?}");
        assert_eq!(eps.len(), 1);
        assert_eq!(eps[0].kind, EpisodeKind::Contact, "push {amp} N·m {dur} s");
    }
    for dur in [0.010, 0.025, 0.050] {
        let eps = filtered_episodes(
            |t| {
                let s = t - 0.2;
                if (0.0..dur).contains(&s) {
                    3.0 * (std::f64::consts::PI * s / dur).sin()
                } else {
                    0.0
                }
            },
            0.6,
        );
        assert_eq!(eps.len(), 1, "{eps:?}");
        assert_eq!(eps[0].kind, EpisodeKind::Collision, "impact of {dur} s");
        let delay = eps[0].t_detect - 0.2;
        println!(
            "3 N·m impact of {dur} s: detected after {:.1} ms",
            delay * 1e3
        );
        let limit = if dur <= 0.025 { 0.010 } else { 0.015 };
        assert!(delay <= limit, "delay {delay}");
    }
}

/// The full monitor on a simulated UR5 run: a 1.5 s push on link 3 (30 N) is a contact that
/// pauses the task; a 20 ms, 120 N impact on link 2 at 2.6 s is a collision detected within
/// 10 ms and isolated to link 2, with an immediate stop. With the Butterworth BPOB pair
/// (`filters::paper::butterworth_monitor`, issue 10) and the same thresholds the episodes are the
/// same, but the 4-pole band-pass lags: the LPOB opens a contact at 2.604 s and the band
/// upgrades it to the collision at 2.612 s (measured; within 15 ms, inside the 50 ms upgrade
/// window, so it stays one collision episode).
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
        V6::from([2.0, 2.0, 2.0, 1.0, 1.0, 1.0]),
        V6::from([1.0, 1.0, 1.0, 1.0, 1.0, 1.0]),
    );
    let dynamics = || ChainDynamics::new(builtin::UR5);
    let opts = ObserverOptions::new(DT);
    check_push_then_impact(
        "paper",
        paper_monitor(dynamics(), NoFriction, opts, sup).unwrap(),
        &samples,
        0.010,
    );
    check_push_then_impact(
        "Butterworth BPOB",
        filters::paper::butterworth_monitor(dynamics(), NoFriction, opts, sup).unwrap(),
        &samples,
        0.015,
    );
}

fn check_push_then_impact<B, const O: usize>(
    name: &str,
    mut m: observer_core::CollisionMonitor<
        f64,
        ChainDynamics<f64, 6>,
        NoFriction,
        filters::LowPass1<f64>,
        B,
        1,
        O,
        6,
    >,
    samples: &[robots::simulation::Simulated<6>],
    latency: f64,
) where
    B: observer_core::ConvolutionFilter<f64, O> + Copy,
{
    let mut events = Vec::new();
    let mut closed = Vec::new();
    for s in samples {
        let out = m.step(&s.q, &s.qd, &s.tau);
        if let Some(e) = out.event {
            println!(
                "{name}: {:>6.3} s {:?} link {:?} start {:.3}",
                e.t_detect, e.kind, e.link, e.t_start
            );
            events.push(e);
        }
        closed.extend(out.closed);
    }
    closed.extend(m.finish());
    let k: Vec<EventKind> = events.iter().map(|e| e.kind).collect();
    assert_eq!(
        &k[..2],
        [EventKind::ContactStart, EventKind::ContactPause],
        "{name}"
    );
    assert!((events[1].t_detect - events[0].t_detect - 0.5).abs() <= 1.5 * DT);
    let hit = events
        .iter()
        .find(|e| e.kind == EventKind::Collision)
        .unwrap_or_else(|| panic!("{name}: no collision in {k:?}"));
    assert!(
        hit.t_detect >= 2.6 && hit.t_detect - 2.6 < latency,
        "{name}: latency {}",
        hit.t_detect - 2.6
    );
    assert_eq!(hit.reaction, Reaction::Stop);
    assert_eq!(closed.len(), 2, "{name}: {closed:?}");
    assert_eq!(closed[0].kind, EpisodeKind::Contact);
    assert_eq!(closed[0].link, Some(3));
    assert_eq!(closed[1].kind, EpisodeKind::Collision);
    assert_eq!(closed[1].link, Some(2));
}

fn plant() -> SmoothStribeck<f64, 6> {
    sim::heavy_joint_friction(6.0)
}

/// The observer's friction model lacks the Stribeck breakaway term (as a Coulomb + viscous fit
/// would), so while the arm leaves standstill the residual shows a burst near the 6 N·m
/// breakaway. With Δτ = a·W (a = 1, W = 6.5 N·m, b = 0) during 0.5 s after motion onset, no
/// joint exceeds N1 = 3 N·m in that window; without it the LPOB does (a false alarm); and a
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
    let sup = SupervisorOptions::new(V6::repeat(3.0), V6::repeat(1.0));
    let window_peak = |samples: &[robots::simulation::Simulated<6>], corrected: bool| {
        let m = paper_monitor(
            ChainDynamics::new(builtin::UR5),
            model_friction,
            ObserverOptions::new(DT),
            sup,
        )
        .unwrap();
        let mut m = if corrected {
            m.with_startup_correction(startup).unwrap()
        } else {
            m
        };
        let mut peak: f64 = 0.0;
        let mut first_event = None;
        for s in samples {
            let out = m.step(&s.q, &s.qd, &s.tau);
            if s.t < 0.65 {
                assert!(out.lpob.iter().all(|v| v.is_finite()));
                peak = nan_max(peak, amax(&out.lpob));
                if first_event.is_none() {
                    first_event = out.event.map(|e| e.t_detect);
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

/// Issue 17: peaks belong to their own episode. A contact of 9 N·m on joint 3 is open (past
/// the upgrade window) when an impact of 60 N·m hits joint 5: the contact closes with its own
/// peaks (9 on joint 3, nothing on joint 5) and the collision carries the impact's; the same
/// for a new touch of 30 N·m on joint 5 while a paused contact waits to resume.
#[test]
fn a_new_episode_s_first_sample_is_not_the_last_one_s() {
    let mut sup = Supervisor::new(thresholds()).unwrap();
    let lp = |t: f64| {
        let mut v = on_joint3(if (0.5..1.0).contains(&t) { 9.0 } else { 0.0 });
        if (0.8..0.85).contains(&t) {
            v[4] = 60.0;
        }
        v
    };
    let y = |t: f64| {
        let mut v = V6::zeros();
        if (0.8..0.82).contains(&t) {
            v[4] = 40.0;
        }
        v
    };
    let tr = drive(&mut sup, 1.5, lp, y);
    assert_eq!(tr.closed.len(), 2, "{:?}", tr.closed);
    let (contact, collision) = (&tr.closed[0], &tr.closed[1]);
    assert_eq!(contact.kind, EpisodeKind::Contact);
    assert_eq!(collision.kind, EpisodeKind::Collision);
    assert!(near(collision.t_detect, 0.8), "{collision}");
    assert_eq!(contact.peak_lpob[2], 9.0, "{contact}");
    assert_eq!(contact.peak_lpob[4], 0.0, "{contact}");
    assert_eq!(contact.peak_bpob[4], 0.0, "{contact}");
    assert_eq!(collision.peak_lpob[4], 60.0, "{collision}");

    // A contact long enough to pause (0.5 s), gone at 1.0 s; a new touch at 1.5 s, before
    // the resume (2 s after it went).
    let mut sup = Supervisor::new(thresholds()).unwrap();
    let lp = |t: f64| {
        let mut v = on_joint3(if (0.2..1.0).contains(&t) { 9.0 } else { 0.0 });
        if (1.5..1.8).contains(&t) {
            v[4] = 30.0;
        }
        v
    };
    let tr = drive(&mut sup, 2.5, lp, |_| V6::zeros());
    assert!(!tr.closed.is_empty(), "{:?}", kinds(&tr));
    let first = &tr.closed[0];
    assert_eq!(first.kind, EpisodeKind::Contact);
    assert!(near(first.t_end.unwrap(), 1.0), "{first}");
    assert_eq!(first.peak_lpob[2], 9.0, "{first}");
    assert_eq!(first.peak_lpob[4], 0.0, "{first}");
    assert_eq!(first.link, Some(3), "{first}");
    // The new touch, still open at the end: its own peak.
    let second = sup.close_episode(2.5).expect("the new touch is open");
    assert_eq!(second.peak_lpob[4], 30.0, "{second}");
    assert_eq!(second.peak_lpob[2], 0.0, "{second}");
}

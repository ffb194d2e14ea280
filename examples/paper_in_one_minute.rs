//! The paper in one minute: a UR5 follows a point-to-point motion, is pushed by a hand (a slow
//! 30 N push on the forearm, link 3) and later hit (a 20 ms, 120 N impact on the upper arm,
//! link 2). The LPOB (19.5 Hz) sees both; the BPOB (4.6–19.5 Hz) only the impact; the
//! supervisor pauses for the contact and stops for the collision.
//!
//! Run with `cargo run --release --example paper_in_one_minute`.

use filters::paper::paper_monitor;
use nalgebra::{SVector, Vector3};
use observer_core::{CollisionReaction, NoFriction, ObserverOptions, SupervisorOptions};
use robots::simulation::{ExternalForce, ForceProfile, PdGains, PointToPoint, Simulator};
use robots::{model::builtin, ChainDynamics};

type V6 = SVector<f64, 6>;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dt = 1e-3;
    let motion = PointToPoint {
        from: V6::from([0.0, -1.2, 1.4, -0.5, 1.2, 0.0]),
        to: V6::from([0.8, -0.6, 0.8, -0.9, 1.6, 0.5]),
        start: 0.2,
        duration: 3.0,
    };
    let gains = PdGains {
        kp: V6::from([400.0, 400.0, 300.0, 50.0, 50.0, 20.0]),
        kd: V6::from([40.0, 40.0, 30.0, 5.0, 5.0, 2.0]),
    };
    let mut sim = Simulator::new(builtin::UR5, NoFriction, gains, motion, dt, 10)?;
    let down = Vector3::new(0.0, 0.0, -1.0);
    sim.push(ExternalForce {
        link: 3,
        point: Vector3::new(0.0, 0.0, 0.2),
        direction: down,
        profile: ForceProfile::RaisedCosine {
            start: 0.5,
            duration: 1.5,
            peak: 30.0,
        },
    })?;
    sim.push(ExternalForce {
        link: 2,
        point: Vector3::new(0.0, 0.0, 0.2),
        direction: down,
        profile: ForceProfile::HalfSine {
            start: 2.6,
            duration: 0.02,
            peak: 120.0,
        },
    })?;

    let thresholds = V6::from([5.0, 5.0, 5.0, 2.0, 2.0, 2.0]);
    let mut sup = SupervisorOptions::new(thresholds, thresholds);
    sup.reaction = CollisionReaction::Retreat;
    let mut monitor = paper_monitor(
        ChainDynamics::new(builtin::UR5),
        NoFriction,
        ObserverOptions::new(dt),
        sup,
    )?;

    println!(
        "UR5, 1 kHz, LPOB 19.5 Hz + BPOB 4.6–19.5 Hz, thresholds N1 (LPOB) = N2 (impact band) = {:?} N·m",
        thresholds.as_slice()
    );
    println!(
        "hand push: 30 N on link 3 over 0.5–2.0 s; impact: 120 N on link 2 for 20 ms at 2.6 s\n"
    );
    let (mut peak_l, mut peak_b) = (V6::zeros(), V6::zeros());
    let (mut push_l, mut push_b) = (0.0f64, 0.0f64);
    let mut episodes = Vec::new();
    for s in sim.run(3.4)? {
        let out = monitor.step(&s.q, &s.qd, &s.tau);
        episodes.extend(out.closed);
        peak_l = peak_l.zip_map(&out.lpob, |p, r| p.max(r.abs()));
        peak_b = peak_b.zip_map(&out.bpob, |p, r| p.max(r.abs()));
        if s.t < 2.5 {
            push_l = push_l.max(out.lpob[1].abs());
            push_b = push_b.max(out.bpob[1].abs());
        }
        if let Some(e) = out.event {
            let json = serde_json::to_string(&e)?;
            println!(
                "t = {:.3} s  {:<15} link {:<4} direction {:?}",
                e.t_detect,
                e.kind.name(),
                e.link.map_or("-".to_string(), |l| l.to_string()),
                e.direction
            );
            println!("  {json}");
        }
    }
    episodes.extend(monitor.finish());
    println!("\nepisodes (one line per incident):");
    for e in &episodes {
        println!("  {e}");
    }
    println!("\npeak |residual| per joint over the run (N·m):");
    println!("  LPOB {:.2?}", peak_l.as_slice());
    println!("  BPOB {:.2?}", peak_b.as_slice());
    println!("during the hand push (joint 2): LPOB {push_l:.2} N·m, BPOB {push_b:.2} N·m — the BPOB filters the slow contact out");
    Ok(())
}

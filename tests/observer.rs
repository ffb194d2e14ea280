//! Issue 4: the convolution-filtering observer on simulated UR5 runs (tests/common/sim.rs).
//! Expected values come from the simulator's ground truth τ_ext = Jᵀ F and from an independent
//! implementation of De Luca's momentum observer inside this file.

#[path = "common/finite.rs"]
mod finite;
use finite::{amax, nan_max};
#[path = "common/sim.rs"]
mod sim;

use filters::paper::{bpob, lpob};
use filters::{BandPass2, ButterworthLowPass2, LowPass1};
use observer_core::transfer_function;
use observer_core::{
    detect, ConvolutionObserver, Discretization, JointFriction, MotorModel, NoFriction,
    ObserverDynamics, ObserverOptions, ObserverStart, ResidualFilter,
};
use robots::model::friction::SmoothStribeck;
use robots::{model::builtin, ChainDynamics};
use sim::{force, impact, max_abs, push, run, run_with, DT};

#[path = "common/residuals.rs"]
mod residuals;
use residuals::{dynamics, filtered_truth, options, V6};

/// An observer on `f` over `samples`: (largest |r − f * τ_ext|, peak |f * τ_ext|), NaN-aware.
fn tracking<const O: usize, F>(f: F, samples: &[robots::simulation::Simulated<6>]) -> (f64, f64)
where
    F: observer_core::ConvolutionFilter<f64, O> + Copy,
{
    let truth = filtered_truth(&f, samples);
    let mut obs = ConvolutionObserver::new(dynamics(), NoFriction, f, options()).unwrap();
    let mut err = 0.0f64;
    let mut peak = 0.0f64;
    for (s, want) in samples.iter().zip(&truth) {
        err = nan_max(err, amax(&(obs.step(&s.q, &s.qd, &s.tau) - want)));
        peak = nan_max(peak, amax(want));
    }
    (err, peak)
}

/// Item 3: the LPOB residual equals De Luca's generalized-momentum observer
/// r = K[P − P(0) − ∫(τ + Cᵀq̇ − G − F + r)dt], here integrated with the implicit trapezoid
/// rule for the sampled model terms and the residual, and exactly for the motor torque, which
/// the simulated drive holds over each period (τ_{k−1}·dt). Both are the same continuous system;
/// their discretizations differ by O(dt²).
/// Tolerance: 2e-3 of the residual's peak over a run with a push and an impact.
#[test]
fn lpob_equals_de_luca_momentum_observer() {
    let samples = run(
        &[
            force(3, push(0.8, 1.0, 40.0), true),
            force(2, impact(2.3, 0.02, 150.0), false),
        ],
        3.2,
    );
    let k = 2.0 * std::f64::consts::PI * 19.5;
    let mut obs = lpob(dynamics(), NoFriction, options()).unwrap();
    let mut dyn_ = dynamics();
    // De Luca: r_k (1 + K dt/2) = K (P_k − P_0 − I_{k−1} − dt/2 (u_{k−1} + r_{k−1} + u_k) − dt τ_{k−1})
    // with u = Cᵀq̇ − G the sampled model terms.
    let mut p0 = V6::zeros();
    let mut integral = V6::zeros();
    let mut prev: Option<(V6, V6, V6)> = None; // (u, r, τ) at k−1
    let mut worst = 0.0f64;
    let mut peak = 0.0f64;
    for (i, s) in samples.iter().enumerate() {
        let r_obs = obs.step(&s.q, &s.qd, &s.tau);
        let t = dyn_.observer_terms(&s.q, &s.qd);
        let u = t.coriolis_transpose - t.gravity;
        let r = if i == 0 {
            p0 = t.momentum;
            V6::zeros()
        } else {
            let (u_prev, r_prev, tau_prev) = prev.unwrap();
            let r =
                (t.momentum - p0 - integral - (u_prev + r_prev + u) * (DT / 2.0) - tau_prev * DT)
                    * k
                    / (1.0 + k * DT / 2.0);
            integral += (u_prev + r_prev + u + r) * (DT / 2.0) + tau_prev * DT;
            r
        };
        prev = Some((u, r, s.tau));
        worst = nan_max(worst, amax(&(r_obs - r)));
        peak = nan_max(peak, amax(&r));
    }
    println!("LPOB vs De Luca: max difference {worst:.3e} N·m, residual peak {peak:.2} N·m, ratio {:.2e}", worst / peak);
    assert!(peak > 5.0, "the run must excite the observer");
    assert!(
        worst < 2e-3 * peak,
        "LPOB and De Luca differ by {worst} (peak {peak})"
    );
}

/// Item 6: the LPOB residual tracks the true external torque Jᵀ F with the filter's lag: it is
/// within 1% of the peak of f * τ_ext (same filter applied to the truth), while the unfiltered
/// τ_ext differs from it by far more (the lag of 1/K ≈ 8 ms on a 20 ms impact).
#[test]
fn residual_tracks_filtered_external_torque() {
    let samples = run(
        &[
            force(3, push(0.8, 1.0, 40.0), true),
            force(3, impact(2.3, 0.02, 150.0), true),
        ],
        3.0,
    );
    let f = LowPass1::<f64>::from_cutoff_hz(19.5, DT).unwrap();
    let truth = filtered_truth(&f, &samples);
    let mut obs = lpob(dynamics(), NoFriction, options()).unwrap();
    let mut err_filtered = 0.0f64;
    let mut err_raw = 0.0f64;
    let mut peak = 0.0f64;
    for (s, want) in samples.iter().zip(&truth) {
        let r = obs.step(&s.q, &s.qd, &s.tau);
        err_filtered = nan_max(err_filtered, amax(&(r - want)));
        err_raw = nan_max(err_raw, amax(&(r - s.tau_ext)));
        peak = nan_max(peak, amax(want));
    }
    println!(
        "LPOB vs f*tau_ext: {err_filtered:.3e} N·m; vs raw tau_ext: {err_raw:.3}; peak {peak:.2}"
    );
    assert!(err_filtered < 0.01 * peak, "{err_filtered} vs peak {peak}");
    assert!(err_raw > 10.0 * err_filtered);
}

/// Item 6, Sect. 5.3: a slow push (raised cosine over 1.5 s, content < 2 Hz) is seen by the
/// LPOB and attenuated by the BPOB (below a quarter of the LPOB peak), while a 20 ms impact
/// drives the BPOB to more than half of the LPOB peak. With N1 = N2 = 5 N·m on joint 2, the
/// push trips only the LPOB and the impact trips the BPOB.
#[test]
fn bpob_separates_slow_push_from_impact() {
    let peaks = |forces: &[robots::simulation::ExternalForce]| {
        let samples = run(forces, 3.0);
        let mut l = lpob(dynamics(), NoFriction, options()).unwrap();
        let mut b = bpob(dynamics(), NoFriction, options()).unwrap();
        let mut pl = 0.0f64;
        let mut pb = 0.0f64;
        for s in &samples {
            pl = nan_max(pl, l.step(&s.q, &s.qd, &s.tau)[1].abs());
            pb = nan_max(pb, b.step(&s.q, &s.qd, &s.tau)[1].abs());
        }
        (pl, pb)
    };
    let (push_l, push_b) = peaks(&[force(3, push(0.8, 1.5, 30.0), true)]);
    let (hit_l, hit_b) = peaks(&[force(3, impact(1.0, 0.02, 120.0), true)]);
    println!("push: LPOB {push_l:.2} BPOB {push_b:.2}; impact: LPOB {hit_l:.2} BPOB {hit_b:.2} (joint 2, N·m)");
    assert!(push_l > 5.0 && push_b < 5.0);
    assert!(push_b < 0.25 * push_l);
    assert!(hit_b > 5.0);
    assert!(hit_b > 0.5 * hit_l);
}

/// Item 6, Sect. 5.3: a force on link 2 moves joint 2's residual and not joint 3's (its
/// lever arm about joint 3 is zero); a force on link 3 moves both. Joint 3's residual stays
/// below 1% of joint 2's for the link-2 push; both exceed 3 N·m for the link-3 push. The
/// isolation of Eq. 32 names link 2 and link 3 respectively.
#[test]
fn force_on_link_2_moves_joint_2_only() {
    for (link, expect_j3) in [(2usize, false), (3, true)] {
        let samples = run(&[force(link, push(0.8, 1.0, 40.0), true)], 2.2);
        let mut obs = lpob(dynamics(), NoFriction, options()).unwrap();
        let rs: Vec<V6> = samples
            .iter()
            .map(|s| obs.step(&s.q, &s.qd, &s.tau))
            .collect();
        let j2 = max_abs(rs.iter().map(|r| r[1]));
        let j3 = max_abs(rs.iter().map(|r| r[2]));
        println!("force on link {link}: peak |r2| = {j2:.3}, |r3| = {j3:.3} N·m");
        assert!(j2 > 3.0);
        if expect_j3 {
            assert!(j3 > 3.0);
        } else {
            assert!(j3 < 0.01 * j2);
        }
        let thresholds = V6::from([3.0, 2.0, 2.0, 1.0, 1.0, 1.0]);
        let at_peak = rs
            .iter()
            .max_by(|a, b| a[1].abs().total_cmp(&b[1].abs()))
            .unwrap();
        let d = detect(at_peak, &thresholds);
        assert_eq!(d.link, Some(link));
        // A downward push on the raised arm: the same sign as the true external torque.
        let truth = samples
            .iter()
            .max_by(|a, b| a.tau_ext[1].abs().total_cmp(&b.tau_ext[1].abs()))
            .unwrap();
        assert_eq!(d.direction[1], truth.tau_ext[1].signum() as i8);
    }
}

/// Item 1: started while the arm moves (at t = 1.5 s, mid-motion, |q̇| up to 0.3 rad/s), the
/// observer shows no start transient (|r| < 1e-3 N·m over the next 0.5 s, no external force),
/// whereas ignoring P(0) (starting the same filters from zero momentum) gives a transient
/// larger than 1 N·m.
#[test]
fn start_while_moving_has_no_transient() {
    let samples = run(&[], 2.0);
    let tail = &samples[1500..];
    assert!(
        amax(&tail[0].qd) > 0.1,
        "the arm must be moving at the start"
    );
    let moving = ObserverOptions {
        start: ObserverStart::Moving,
        ..options()
    };
    let mut obs = lpob(dynamics(), NoFriction, moving).unwrap();
    let good = max_abs(tail.iter().map(|s| amax(&obs.step(&s.q, &s.qd, &s.tau))));
    let mut naive = ResidualFilter::<f64, _, 1, 6>::new(
        LowPass1::new(2.0 * std::f64::consts::PI * 19.5),
        DT,
        Discretization::FirstOrderHold,
        Discretization::ZeroOrderHold,
        ObserverStart::Moving,
    )
    .unwrap();
    let mut d = dynamics();
    // The same filters started as if the arm were at rest (P(0) and the input history zero).
    naive.start(&V6::zeros(), &V6::zeros(), &V6::zeros(), &V6::zeros());
    let bad = max_abs(
        tail.iter()
            .map(|s| amax(&naive.step(&d.observer_terms(&s.q, &s.qd), &V6::zeros(), &s.tau))),
    );
    println!("start mid-motion: with P(0) term {good:.2e} N·m, without {bad:.2} N·m");
    assert!(good < 1e-3);
    assert!(bad > 1.0);
}

/// Issue 16, item 5: started mid-motion, the model's dynamic torque f * (Mq̈ + Cq̇), which the
/// thresholds' envelope holds for 0.1 s, is the motion's own from the start on: the convolution
/// begun at t₀ is the one begun at 0 less its past decaying with the filter,
/// D(t) = D₀(t) − e^{−ω(t−t₀)}·D₀(t₀) for the first-order LPOB (exact for its discretization,
/// whose pole is e^{−ω·dt}: 1e-9 N·m allows the rounding; measured 1e-13). The −f·P(t₀) start
/// term belongs to it; kept with G + F instead, D started at f(0⁺)·P(t₀) (127 N·m here) and
/// raised N1 for the envelope's hold after each restart. The residual is the same as the
/// observer's without the dynamic torque (1e-9 N·m).
#[test]
fn start_while_moving_gives_the_dynamic_torque_no_transient() {
    let samples = run(&[], 2.0);
    let omega = 2.0 * std::f64::consts::PI * 19.5;
    let make = || {
        ResidualFilter::<f64, _, 1, 6>::new(
            LowPass1::new(omega),
            DT,
            Discretization::FirstOrderHold,
            Discretization::ZeroOrderHold,
            ObserverStart::Moving,
        )
        .unwrap()
    };
    let mut from_zero = make().keeping_dynamic_torque();
    let mut restarted = make().keeping_dynamic_torque();
    let mut plain = make();
    let mut d = dynamics();
    let k0 = 1500;
    assert!(amax(&samples[k0].qd) > 0.1, "the arm must be moving at t₀");
    let (mut err, mut peak, mut residual_err, mut first) = (0.0f64, 0.0f64, 0.0f64, f64::NAN);
    let mut d0_at_start = V6::zeros();
    for (k, s) in samples.iter().enumerate() {
        let terms = d.observer_terms(&s.q, &s.qd);
        from_zero.step(&terms, &V6::zeros(), &s.tau);
        let d0 = *from_zero.dynamic_torque();
        if k < k0 {
            continue;
        }
        if k == k0 {
            d0_at_start = d0;
        }
        let r = restarted.step(&terms, &V6::zeros(), &s.tau);
        let r_plain = plain.step(&terms, &V6::zeros(), &s.tau);
        residual_err = nan_max(residual_err, amax(&(r - r_plain)));
        let decay = (-omega * (k - k0) as f64 * DT).exp();
        let want = d0 - d0_at_start * decay;
        err = nan_max(err, amax(&(restarted.dynamic_torque() - want)));
        peak = nan_max(peak, amax(&d0));
        if k == k0 {
            first = amax(restarted.dynamic_torque());
        }
    }
    let p0 = amax(&d.observer_terms(&samples[k0].q, &samples[k0].qd).momentum);
    println!(
        "restart mid-motion: |D| at t₀ {first:.3e} N·m (f(0)·|P| = {:.2}), largest |D − expected| {err:.3e} of peak {peak:.2} N·m, residual difference {residual_err:.1e}",
        omega * p0
    );
    assert!(first.is_finite() && first < 0.05 * omega * p0);
    assert!(err.is_finite() && err <= 1e-9);
    assert!(residual_err.is_finite() && residual_err <= 1e-9);
}

fn plant_friction() -> SmoothStribeck<f64, 6> {
    sim::heavy_joint_friction(1.0)
}

/// Item 1, Sect. 4.2: with friction in the plant, compensation with the same model keeps the
/// collision-free residual below 0.01 N·m; switched off, the residual shows the friction
/// (over 1.5 N·m) — the improvement of the paper's Fig. 5.
#[test]
fn friction_compensation_is_switchable() {
    let samples = run_with(plant_friction(), &[], 3.0);
    let mut obs = lpob(dynamics(), plant_friction(), options()).unwrap();
    let on = max_abs(samples.iter().map(|s| amax(&obs.step(&s.q, &s.qd, &s.tau))));
    obs.reset();
    obs.set_friction_compensation(false);
    let off = max_abs(samples.iter().map(|s| amax(&obs.step(&s.q, &s.qd, &s.tau))));
    println!("collision-free residual with friction compensation {on:.3e}, without {off:.3} N·m");
    assert!(on < 0.01);
    assert!(off > 1.5);
}

/// Item 1: motor currents with τ = n_har·K_dri·i_m give the same residual as the torques
/// (relative 1e-12).
#[test]
fn motor_current_input() {
    let samples = run(&[force(3, push(0.5, 0.6, 30.0), true)], 1.5);
    let motor = MotorModel {
        gear_ratio: V6::from([101.0, 101.0, 101.0, 101.0, 101.0, 101.0]),
        torque_constant: V6::from([0.125, 0.125, 0.125, 0.09, 0.09, 0.09]),
    };
    let mut by_torque = lpob(dynamics(), NoFriction, options()).unwrap();
    let mut by_current = lpob(
        dynamics(),
        NoFriction,
        ObserverOptions { motor, ..options() },
    )
    .unwrap();
    for s in &samples {
        let current = s
            .tau
            .component_div(&motor.gear_ratio.component_mul(&motor.torque_constant));
        let a = by_torque.step(&s.q, &s.qd, &s.tau);
        let b = by_current.step_current(&s.q, &s.qd, &current);
        let (d, scale) = (amax(&(a - b)), amax(&a));
        assert!(
            scale.is_finite() && d <= 1e-12 * scale.max(1.0),
            "{d} vs {scale}"
        );
    }
}

/// Item 2: a higher-order filter needs no new observer code: a 2nd-order Butterworth observer
/// tracks its own f * τ_ext within 1% of the peak.
#[test]
fn butterworth_observer_without_new_code() {
    let samples = run(&[force(3, push(0.8, 1.0, 40.0), true)], 2.2);
    let f = ButterworthLowPass2::<f64>::from_cutoff_hz(19.5, DT).unwrap();
    let (err, peak) = tracking(f, &samples);
    println!("Butterworth observer vs f*tau_ext: {err:.3e} (peak {peak:.2})");
    assert!(err < 0.01 * peak);
}

transfer_function! {
    DesignButter3 { wc } = butterworth(3, wc);
    DesignBessel4 { wc } = bessel(4, wc);
    DesignCheby3 { wc } = chebyshev1(3, 1, wc);
    DesignButterBp4 { w1, w2 } = butterworth_bandpass(2, w1, w2);
}

/// Issue 10: an observer built on each design function tracks its own f * τ_ext within 1 % of
/// the peak (push and impact on link 3), with no observer code of its own — the ḟ counterpart
/// comes from the macro as for any F.
#[test]
fn design_function_observers_without_new_code() {
    let samples = run(
        &[
            force(3, push(0.5, 1.0, 40.0), true),
            force(3, impact(1.8, 0.02, 150.0), true),
        ],
        2.3,
    );
    fn check<const O: usize, F>(name: &str, f: F, samples: &[robots::simulation::Simulated<6>])
    where
        F: observer_core::ConvolutionFilter<f64, O> + Copy,
    {
        let (err, peak) = tracking(f, samples);
        println!("{name} observer vs f*tau_ext: {err:.3e} (peak {peak:.2})");
        assert!(
            peak > 1.0 && err < 0.01 * peak,
            "{name}: {err} vs peak {peak}"
        );
    }
    let wc = 2.0 * std::f64::consts::PI * 19.5;
    check("butterworth(3)", DesignButter3::new(wc), &samples);
    check("bessel(4)", DesignBessel4::new(wc), &samples);
    check("chebyshev1(3, 1 dB)", DesignCheby3::new(wc), &samples);
    let (w1, w2) = (2.0 * std::f64::consts::PI * 4.6, wc);
    check(
        "butterworth_bandpass(2)",
        DesignButterBp4::new(w1, w2),
        &samples,
    );
}

/// Issue 10, item 5: the paper's first-order BPOB (BandPass2) against a four-pole Butterworth
/// band-pass over the same 4.6–19.5 Hz band, on the same simulated push (60 N raised cosine
/// over 1.5 s, content < 2 Hz) and impact (150 N half-sine over 20 ms), both on link 3.
/// Separation = peak |BPOB| on the impact / peak |BPOB| on the push (larger separates contact
/// from collision better); delay = from the impact's start until the BPOB exceeds twice the
/// push's peak (the lowest N2 that keeps the push a contact).
#[test]
fn butterworth_bpob_against_the_papers() {
    let pushed = run(&[force(3, push(0.5, 1.5, 60.0), true)], 2.5);
    let hit = run(&[force(3, impact(0.8, 0.02, 150.0), true)], 1.2);
    fn stats<const O: usize, F>(
        f: F,
        pushed: &[robots::simulation::Simulated<6>],
        hit: &[robots::simulation::Simulated<6>],
    ) -> (f64, f64, f64)
    where
        F: observer_core::ConvolutionFilter<f64, O> + Copy,
    {
        let peak = |samples: &[robots::simulation::Simulated<6>]| {
            let mut obs = ConvolutionObserver::new(dynamics(), NoFriction, f, options()).unwrap();
            samples
                .iter()
                .map(|s| amax(&obs.step(&s.q, &s.qd, &s.tau)))
                .collect::<Vec<f64>>()
        };
        let p = peak(pushed).into_iter().fold(0.0, nan_max);
        let trace = peak(hit);
        let i = trace.iter().cloned().fold(0.0, nan_max);
        let delay = hit
            .iter()
            .zip(&trace)
            .find(|(s, r)| s.t >= 0.8 && **r > 2.0 * p)
            .map_or(f64::INFINITY, |(s, _)| (s.t - 0.8) * 1e3);
        (p, i, delay)
    }
    let first = stats(
        BandPass2::<f64>::from_band_hz(4.6, 19.5, DT).unwrap(),
        &pushed,
        &hit,
    );
    let butter = stats(
        filters::ButterworthBandPass4::<f64>::from_band_hz(4.6, 19.5, DT).unwrap(),
        &pushed,
        &hit,
    );
    for (name, (p, i, d)) in [("paper BandPass2", first), ("Butterworth 4-pole", butter)] {
        println!(
            "{name}: push peak {p:.2} N·m, impact peak {i:.2} N·m, separation {:.1}, delay {d:.1} ms",
            i / p
        );
        assert!(p.is_finite() && i.is_finite() && d.is_finite());
    }
    // Measured: the Butterworth's steeper low skirt cuts the push far more than the impact.
    assert!(butter.1 / butter.0 > 3.0 * (first.1 / first.0));
    assert!(butter.2 <= first.2 + 2.0);
}

/// The BPOB also tracks its own filter of the truth (1% of peak), and the observers run in f32
/// within 0.05 N·m of f64.
#[test]
fn bpob_tracks_and_f32_runs() {
    let samples = run(&[force(3, impact(1.0, 0.02, 120.0), true)], 1.6);
    let f = BandPass2::<f64>::from_band_hz(4.6, 19.5, DT).unwrap();
    let truth = filtered_truth(&f, &samples);
    let mut b64 = bpob(dynamics(), NoFriction, options()).unwrap();
    let mut b32 = bpob(
        ChainDynamics::new(builtin::UR5.cast::<f32>()),
        NoFriction,
        ObserverOptions::<f32, 6>::new(DT as f32),
    )
    .unwrap();
    let (mut err, mut peak, mut err32) = (0.0f64, 0.0f64, 0.0f64);
    for (s, want) in samples.iter().zip(&truth) {
        let r = b64.step(&s.q, &s.qd, &s.tau);
        let r32 = b32.step(
            &s.q.map(|v| v as f32),
            &s.qd.map(|v| v as f32),
            &s.tau.map(|v| v as f32),
        );
        err = nan_max(err, amax(&(r - want)));
        err32 = nan_max(err32, amax(&(r - r32.map(f64::from))));
        peak = nan_max(peak, amax(want));
    }
    println!("BPOB vs f*tau_ext: {err:.3e} (peak {peak:.2}); f32 vs f64: {err32:.3e} N·m");
    assert!(err < 0.01 * peak);
    assert!(err32 < 0.05);
}

/// Friction models: the paper's Eq. 36 preset is odd-symmetric and zero at rest.
#[test]
fn paper_friction_is_odd() {
    let f = robots::model::friction::PaperFriction::<f64, 6>::table1();
    let v = V6::from([0.0, 0.2, -0.2, 0.0, 0.0, 0.0]);
    let out = f.friction(&v);
    assert_eq!(out[0], 0.0);
    assert!((out[1] + f.friction(&(-v))[1]).abs() < 1e-12);
    assert!(out[1] > 7.0 && out[2] < -3.0);
    assert_eq!(f.friction(&V6::zeros()), V6::zeros());
}

/// Every discretization gives a working observer: a small collision-free residual and tracking
/// of the filtered truth during a push (within 5% of its peak). The second-order methods — the
/// first-order hold (the default) and plain Tustin — keep the collision-free residual below
/// 1e-3 N·m; the zero-order hold, first order on these smooth signals, is worse than both
/// (below 0.5 N·m). Prewarping trades exactness away from the prewarp frequency.
#[test]
fn every_discretization_works_and_foh_is_most_accurate() {
    let quiet = run(&[], 2.0);
    let pushed = run(&[force(3, push(0.5, 1.0, 40.0), true)], 2.0);
    let f = LowPass1::<f64>::from_cutoff_hz(19.5, DT).unwrap();
    let truth = filtered_truth(&f, &pushed);
    let mut free = Vec::new();
    for method in [
        Discretization::FirstOrderHold,
        Discretization::ZeroOrderHold,
        Discretization::Tustin { prewarp_hz: None },
        Discretization::Tustin {
            prewarp_hz: Some(19.5),
        },
    ] {
        let opts = ObserverOptions {
            discretization: method,
            ..options()
        };
        let mut obs = lpob(dynamics(), NoFriction, opts).unwrap();
        let quiet_peak = max_abs(quiet.iter().map(|s| amax(&obs.step(&s.q, &s.qd, &s.tau))));
        obs.reset();
        let mut err = 0.0f64;
        let mut peak = 0.0f64;
        for (s, want) in pushed.iter().zip(&truth) {
            err = nan_max(err, amax(&(obs.step(&s.q, &s.qd, &s.tau) - want)));
            peak = nan_max(peak, amax(want));
        }
        println!("{method:?}: collision-free peak {quiet_peak:.2e} N·m, tracking error {:.2}% of {peak:.1}", 100.0 * err / peak);
        assert!(quiet_peak < 0.5);
        assert!(err < 0.05 * peak);
        free.push(quiet_peak);
    }
    assert!(free[0] < 1e-3 && free[2] < 1e-3);
    assert!(free[1] > 10.0 * free[0].max(free[2]));
}

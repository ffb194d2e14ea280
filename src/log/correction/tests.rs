use nalgebra::SVector;

use super::{ChannelCorrection, TorqueDelay};
use crate::log::{ColumnMap, Sample};

fn sample(k: usize) -> Sample<6> {
    let x = k as f64;
    Sample {
        t: x * 1e-3,
        q: SVector::repeat(x),
        qd: SVector::repeat(-x),
        tau: SVector::repeat(10.0 * x),
    }
}

fn correction(delay: f64) -> ChannelCorrection<6> {
    let mut map = ColumnMap::<6>::csv();
    map.q_sign[1] = -1.0;
    map.q_offset[2] = 0.5;
    map.torque_gain[3] = -2.0;
    map.torque_delay = delay;
    ChannelCorrection::of(&map)
}

/// Each state gets the torque of 3 periods later and its values corrected (expected values
/// by hand: q₂ = 2 → −2 on joint 2, 2.5 on joint 3; τ of sample 5 = 50, ×−2 on joint 4);
/// the last 3 states, whose torque was never logged, are dropped. Pushed one at a time, the
/// same samples come out, the first 3 pushes giving none.
#[test]
fn logged_and_streamed_samples_are_realigned_alike() {
    let c = correction(3e-3);
    assert!(!c.is_identity());
    let samples: Vec<Sample<6>> = (0..10).map(sample).collect();
    let logged = c.log(&samples, 1e-3);
    assert_eq!(logged.len(), 7);
    let mut live = TorqueDelay::new(c.delay(), Some(1e-3));
    let mut streamed = Vec::new();
    for (k, s) in samples.iter().enumerate() {
        live.push(c.values(s));
        let out = live.pop(Some(1e-3));
        assert_eq!(out.is_some(), k >= 3, "push {k}");
        streamed.extend(out);
    }
    assert_eq!(streamed, logged);
    let s = logged[2];
    assert_eq!(
        (s.t, s.q[0], s.q[1], s.q[2], s.qd[1]),
        (2e-3, 2.0, -2.0, 2.5, 2.0)
    );
    assert_eq!((s.tau[0], s.tau[3]), (50.0, -100.0));
}

/// Across a gap (samples 4 and 5 missing) the states whose torque fell in it (2 and 3, with a
/// delay of 2 periods) are dropped; the others keep the torque of exactly 2 periods later.
#[test]
fn a_state_whose_torque_fell_in_a_gap_is_dropped() {
    let samples: Vec<Sample<6>> = (0..10)
        .filter(|k| !(4..6).contains(k))
        .map(sample)
        .collect();
    let out = ChannelCorrection::<6>::torque_delay(2e-3).log(&samples, 1e-3);
    let kept: Vec<(f64, f64)> = out.iter().map(|s| (s.q[0], s.tau[0])).collect();
    assert_eq!(
        kept,
        vec![(0.0, 20.0), (1.0, 30.0), (6.0, 80.0), (7.0, 90.0)]
    );
}

/// Before the period is known nothing is ready; once it is, the held samples come out.
#[test]
fn nothing_is_ready_before_the_period_is_known() {
    let mut d = TorqueDelay::<6>::new(1e-3, None);
    d.push(sample(0));
    assert_eq!(d.pop(None), None);
    d.push(sample(1));
    assert_eq!(
        d.pop(Some(1e-3)).map(|s| (s.t, s.tau[0])),
        Some((0.0, 10.0))
    );
    assert_eq!(d.pop(Some(1e-3)), None);
}

/// The default layout corrects nothing; a file's scales fold into the products.
#[test]
fn the_default_layout_is_the_identity() {
    let c = ChannelCorrection::of(&ColumnMap::<6>::csv());
    assert!(c.is_identity());
    assert_eq!(c.values(&sample(4)), sample(4));
    let e = correction(0.0).encoded(0.5, &SVector::repeat(3.0));
    let s = sample(2);
    assert_eq!(
        (e.q(&s.q)[1], e.q(&s.q)[2], e.tau(&s.tau)[3]),
        (-1.0, 1.5, -120.0)
    );
}

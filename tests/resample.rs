//! Issue 8, item 4: irregular time stamps are rejected, or resampled on request
//! (`ColumnMap::resample`, `--resample` on the command line, `resample` in `[input]`).
//! Expected values: a log whose q, q̇ and τ are linear in t is reproduced exactly (1e-12) at
//! every point of the output grid, whatever the jitter of the input stamps (linear
//! interpolation is exact on linear signals); a gap of more than 10 periods ends a segment:
//! nothing is interpolated across it, the grid resumes at its first point after the gap, and
//! the gap is recorded.

use std::io::Write as _;

use tauwatch::log::{ColumnMap, LogError, LogReader};

fn write_log(dir: &std::path::Path, name: &str, times: &[f64]) -> std::path::PathBuf {
    let p = dir.join(name);
    let mut f = std::fs::File::create(&p).unwrap();
    writeln!(
        f,
        "t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,tau1,tau2,tau3,tau4,tau5,tau6"
    )
    .unwrap();
    for &t in times {
        let row: Vec<String> = std::iter::once(t)
            .chain((0..6).map(|j| 0.1 * j as f64 + 0.5 * t))
            .chain((0..6).map(|j| 0.01 * j as f64 - 2.0 * t))
            .chain((0..6).map(|j| j as f64 + 3.0 * t))
            .map(|v| format!("{v}"))
            .collect();
        writeln!(f, "{}", row.join(",")).unwrap();
    }
    p
}

#[test]
fn irregular_logs_are_rejected_or_resampled() {
    let tmp = tempfile::tempdir().unwrap();
    // 1 ms nominal with ±0.3 ms jitter.
    let times: Vec<f64> = (0..500)
        .map(|k| {
            1e-3 * k as f64
                + if k % 3 == 1 {
                    3e-4
                } else if k % 3 == 2 {
                    -2e-4
                } else {
                    0.0
                }
        })
        .collect();
    let path = write_log(tmp.path(), "jitter.csv", &times);

    let strict: Result<Vec<_>, _> = LogReader::<6>::open(&path, &ColumnMap::csv())
        .unwrap()
        .collect();
    assert!(
        matches!(strict, Err(LogError::IrregularTime { .. })),
        "{strict:?}"
    );

    let map = ColumnMap {
        resample: Some(1e-3),
        ..ColumnMap::csv()
    };
    let mut reader = LogReader::<6>::open(&path, &map).unwrap();
    let samples: Vec<_> = reader.by_ref().collect::<Result<_, _>>().unwrap();
    assert_eq!(reader.dt(), Some(1e-3));
    // The grid covers [t_first, t_last]: 0 … 0.499 s.
    assert_eq!(samples.len(), 500);
    let mut worst = 0.0f64;
    for (k, s) in samples.iter().enumerate() {
        let t = 1e-3 * k as f64;
        assert!((s.t - t).abs() < 1e-12);
        for j in 0..6 {
            for (got, want) in [
                (s.q[j], 0.1 * j as f64 + 0.5 * t),
                (s.qd[j], 0.01 * j as f64 - 2.0 * t),
                (s.tau[j], j as f64 + 3.0 * t),
            ] {
                assert!(got.is_finite());
                worst = worst.max((got - want).abs());
            }
        }
    }
    println!("resampled linear log: worst error {worst:.1e}");
    assert!(worst < 1e-12);
}

#[test]
fn resampling_ends_a_segment_at_a_long_gap_and_refuses_bad_periods() {
    let tmp = tempfile::tempdir().unwrap();
    let mut times: Vec<f64> = (0..100).map(|k| 1e-3 * k as f64).collect();
    times.extend((0..100).map(|k| 0.2 + 1e-3 * k as f64)); // a 0.101 s gap after line 101
    let path = write_log(tmp.path(), "gap.csv", &times);
    let map = ColumnMap {
        resample: Some(1e-3),
        ..ColumnMap::csv()
    };
    let mut reader = LogReader::<6>::open(&path, &map).unwrap();
    let samples: Vec<_> = reader.by_ref().collect::<Result<_, _>>().unwrap();
    // Both segments on the one grid, nothing in between (199 ms of log, 100 + 100 rows).
    assert_eq!(samples.len(), 200);
    assert!((samples[99].t - 0.099).abs() < 1e-12, "{}", samples[99].t);
    assert!((samples[100].t - 0.2).abs() < 1e-12, "{}", samples[100].t);
    for s in &samples {
        assert!(
            (s.q[1] - (0.1 + 0.5 * s.t)).abs() < 1e-12,
            "not interpolated at {}",
            s.t
        );
    }
    let f = reader.repairs();
    assert_eq!(f.gap_count, 1);
    assert_eq!(
        (
            f.gaps[0].t_before,
            f.gaps[0].t_after,
            f.gaps[0].missing,
            f.gaps[0].filled
        ),
        (0.099, 0.2, 100, false)
    );
    for bad in [0.0, -1e-3, f64::NAN] {
        let map = ColumnMap {
            resample: Some(bad),
            ..ColumnMap::csv()
        };
        // Refused when the log is opened, before any sample is read.
        let r = LogReader::<6>::open(&path, &map);
        assert!(
            matches!(r, Err(LogError::ResamplePeriod { .. })),
            "{bad}: {:?}",
            r.err()
        );
    }
}

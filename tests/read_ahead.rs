//! `tauwatch::log::ReadAhead` gives what the plain `LogReader` gives — one by one or a
//! block at a time (`next_block`) — the same samples
//! in the same order, the same error at the same place — on logs longer than several blocks,
//! and stopping early neither hangs nor leaves its thread running. The logs are written here
//! (a UR5-sized sinusoid; the values are irrelevant, only their identity is checked).

use std::io::Write;
use std::path::Path;

use tauwatch::log::{ColumnMap, LogReader, Sample};
use tauwatch::log::{ReadAhead, READ_AHEAD_BLOCK};

fn write_log(path: &Path, rows: usize, bad_row: Option<usize>) {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    writeln!(
        f,
        "t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,tau1,tau2,tau3,tau4,tau5,tau6"
    )
    .unwrap();
    for k in 0..rows {
        let t = k as f64 * 1e-3;
        write!(f, "{t:.3}").unwrap();
        for i in 0..18 {
            if Some(k) == bad_row && i == 7 {
                write!(f, ",oops").unwrap();
            } else {
                write!(f, ",{:.6}", (t + i as f64).sin()).unwrap();
            }
        }
        writeln!(f).unwrap();
    }
}

fn plain(path: &Path) -> Vec<Result<Sample<6>, String>> {
    LogReader::<6>::open(path, &ColumnMap::csv())
        .unwrap()
        .map(|r| r.map_err(|e| e.to_string()))
        .collect()
}

fn ahead(path: &Path) -> Vec<Result<Sample<6>, String>> {
    ReadAhead::new(LogReader::<6>::open(path, &ColumnMap::csv()).unwrap())
        .map(|r| r.map_err(|e| e.to_string()))
        .collect()
}

/// Through `next_block`, after `skip` samples taken one by one (so the first block is a rest).
fn ahead_blocks(path: &Path, skip: usize) -> Vec<Result<Sample<6>, String>> {
    let mut r = ReadAhead::new(LogReader::<6>::open(path, &ColumnMap::csv()).unwrap());
    let mut out: Vec<_> = r
        .by_ref()
        .take(skip)
        .map(|r| r.map_err(|e| e.to_string()))
        .collect();
    while let Some(b) = r.next_block() {
        match b {
            Ok(block) => {
                assert!(!block.is_empty() && block.len() <= READ_AHEAD_BLOCK);
                out.extend(block.iter().map(|s| Ok(*s)));
            }
            Err(e) => out.push(Err(e.to_string())),
        }
    }
    assert!(
        r.next_block().is_none() && r.next().is_none(),
        "ended stays ended"
    );
    out
}

#[test]
fn read_ahead_gives_the_plain_readers_samples_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    // 5.5 blocks; an exact multiple of the block; a bad cell in the fourth block (line 3502).
    for (name, rows, bad) in [
        ("long.csv", READ_AHEAD_BLOCK * 11 / 2, None),
        ("blocks.csv", READ_AHEAD_BLOCK * 3, None),
        ("bad.csv", READ_AHEAD_BLOCK * 5, Some(3500)),
    ] {
        let p = dir.path().join(name);
        write_log(&p, rows, bad);
        let (a, b) = (plain(&p), ahead(&p));
        assert_eq!(a.len(), b.len(), "{name}");
        assert_eq!(a, b, "{name}");
        for skip in [0, 1, 700] {
            assert_eq!(a, ahead_blocks(&p, skip), "{name}, blocks after {skip}");
        }
        match bad {
            Some(k) => {
                // A log with its velocities needs no look-ahead: every row before the bad one
                // is returned (k samples), then the error.
                assert_eq!(a.len(), k + 1, "{name}: samples, then the error");
                let e = a.last().unwrap().as_ref().unwrap_err();
                assert!(e.contains("line 3502") && e.contains("qd2"), "{e}");
            }
            None => assert!(a.iter().all(|r| r.is_ok()) && a.len() == rows, "{name}"),
        }
    }
}

#[test]
fn dropping_it_early_stops_the_reader() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("big.csv");
    write_log(&p, READ_AHEAD_BLOCK * 40, None);
    let mut r = ReadAhead::new(LogReader::<6>::open(&p, &ColumnMap::csv()).unwrap());
    let first: Vec<_> = r.by_ref().take(10).collect();
    assert_eq!(first.len(), 10);
    // Drop joins the thread: this returns (the test would hang otherwise).
    drop(r);
}

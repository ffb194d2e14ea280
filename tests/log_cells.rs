//! `tauwatch::log::LogReader` reads a cell's number whatever surrounds it in the file: blanks
//! before or after it (aligned loggers), double quotes (spreadsheets), or both — the same
//! values, bit for bit, as the plain cells; a blank cell or one with text is an error naming its
//! line and column. The logs are written here.

use tauwatch::log::{ColumnMap, LogReader, Sample};

const HEADER: &str = "t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,tau1,tau2,tau3,tau4,tau5,tau6";

fn read(text: &str) -> Result<Vec<Sample<6>>, String> {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("log.csv");
    std::fs::write(&p, text).unwrap();
    LogReader::<6>::open(&p, &ColumnMap::csv())
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())
}

fn rows(cell: impl Fn(usize, usize, f64) -> String) -> String {
    let mut text = format!("{HEADER}\n");
    for k in 0..5 {
        let t = k as f64 * 1e-3;
        let cells: Vec<String> = (0..19)
            .map(|c| {
                let v = if c == 0 {
                    t
                } else {
                    -0.25 * c as f64 + k as f64 * 1e-4
                };
                cell(k, c, v)
            })
            .collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    text
}

#[test]
fn padded_and_quoted_cells_read_as_plain_ones() {
    let plain = read(&rows(|_, _, v| format!("{v}"))).unwrap();
    assert_eq!(plain.len(), 5);
    type Cell = dyn Fn(usize, usize, f64) -> String;
    let cases: [(&str, &Cell); 4] = [
        ("leading blanks", &|_, _, v| format!("  {v}")),
        ("trailing blanks", &|_, _, v| format!("{v} \t")),
        ("quoted", &|_, _, v| format!("\"{v}\"")),
        ("mixed", &|k, c, v| match (k + c) % 3 {
            0 => format!(" {v}"),
            1 => format!("\"{v}\""),
            _ => format!("{v}"),
        }),
    ];
    for (name, cell) in cases {
        let got = read(&rows(cell)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(got, plain, "{name}");
    }
}

/// A cell that is no number is an error at its line and column. `inf` and `nan` are numbers
/// a logger writes for a bad sample: the reader passes them on, and the monitor rejects,
/// bridges and reports that sample (`tests/cli_errors.rs`, `nonfinite_cells_are_bridged_faults`).
#[test]
fn blank_or_text_cells_are_errors_at_their_line_and_column() {
    for (bad, what) in [("   ", "blank"), ("", "empty"), ("1.5x", "text")] {
        let text = rows(|k, c, v| {
            if k == 3 && c == 14 {
                bad.to_string()
            } else {
                format!("{v}")
            }
        });
        let e = read(&text).unwrap_err();
        assert!(e.contains("line 5") && e.contains("tau2"), "{what}: {e}");
    }
    for bad in ["inf", "-inf", "nan", "1e400"] {
        let text = rows(|k, c, v| {
            if k == 3 && c == 14 {
                bad.to_string()
            } else {
                format!("{v}")
            }
        });
        let got = read(&text).unwrap_or_else(|e| panic!("{bad}: {e}"));
        assert_eq!(got.len(), 5, "{bad}");
        assert!(
            !got[3].tau[1].is_finite(),
            "{bad} reads as a non-finite torque"
        );
    }
}

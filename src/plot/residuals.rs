//! A replay's figure in the style of the paper's: per joint the LPOB residual and the impact
//! band with the LPOB threshold lines ±N1, episodes shaded (contacts green, collisions red).
//!
//! Each joint's axis is symmetric-logarithmic, y ↦ sign(y)·log₁₀(1 + |y|/[`LINEAR_NM`]):
//! linear within ±1 N·m, logarithmic beyond. At one linear scale a 5 N·m push beside a
//! 100 N·m impact is a flat line; here it reaches 40 % of the impact's height. The ticks are
//! round values in N·m, spaced so their labels never touch, and only the last panel labels
//! its time axis, so no label is drawn over a shaded episode.

use std::path::Path;

use observer_core::{Episode, EpisodeKind};
use std::ops::Range;

use plotters::coord::ranged1d::{KeyPointHint, NoDefaultFormatting, ValueFormatter};
use plotters::prelude::*;

use super::envelope::{N, SERIES};
use super::{register_font, Envelope, PlotError};

/// Below this magnitude, N·m, a joint's axis is linear.
pub const LINEAR_NM: f64 = 1.0;

/// The axis coordinate of a torque, N·m.
pub fn symlog(y: f64) -> f64 {
    y.signum() * (y.abs() / LINEAR_NM).ln_1p() / std::f64::consts::LN_10
}

/// The axis' end for a largest torque `ymax`, N·m: 8 % of the axis above it.
fn symexp_scaled(ymax: f64) -> f64 {
    LINEAR_NM * (10f64.powf(1.08 * symlog(ymax)) - 1.0)
}

/// A joint's torque axis: ±`top` N·m on the symmetric-log scale, with its ticks.
struct SymlogAxis {
    top: f64,
    ticks: Vec<f64>,
}

impl SymlogAxis {
    /// Up to ±`top` N·m on a panel `pixels` high: ticks at 0 and at round torques (1, 2, 5 ×
    /// a power of ten), each with its mirror, at least 16 pixels apart.
    fn new(top: f64, pixels: f64) -> Self {
        let gap = 16.0 * 2.0 * symlog(top) / pixels.max(1.0);
        let mut up = vec![0.0];
        for e in -3..7 {
            for m in [1.0, 2.0, 5.0] {
                let v = m * 10f64.powi(e);
                if v <= top && symlog(v) - symlog(up[up.len() - 1]) >= gap {
                    up.push(v);
                }
            }
        }
        let mut ticks: Vec<f64> = up.iter().skip(1).map(|v| -v).rev().collect();
        ticks.extend(up);
        Self { top, ticks }
    }
}

impl Ranged for SymlogAxis {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let top = symlog(self.top);
        let w = (symlog(*value) + top) / (2.0 * top);
        (f64::from(limit.0) + w * f64::from(limit.1 - limit.0)).round() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, _hint: Hint) -> Vec<f64> {
        self.ticks.clone()
    }

    fn range(&self) -> Range<f64> {
        -self.top..self.top
    }
}

impl ValueFormatter<f64> for SymlogAxis {
    /// The torque without trailing zeros (`0.05`, `2`, `-100`).
    fn format(value: &f64) -> String {
        let text = format!("{value:.3}");
        let text = text.trim_end_matches('0').trim_end_matches('.');
        if text == "-0" {
            "0".into()
        } else {
            text.into()
        }
    }
}

/// Draws `envelope` and `episodes` of log `title` into the PNG file `path`.
///
/// # Errors
/// [`PlotError`] when the backend cannot draw or write.
pub fn plot(
    path: &Path,
    title: &str,
    envelope: &Envelope,
    episodes: &[Episode<f64, N>],
) -> Result<(), PlotError> {
    register_font();
    let err = |e: &dyn std::fmt::Display| PlotError {
        file: path.display().to_string(),
        message: e.to_string(),
    };
    if envelope.is_empty() {
        return Err(err(&"no samples"));
    }
    let root = BitMapBackend::new(path, (1400, 1100)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (header, body) = root.split_vertically(40);
    header
        .draw_text(
            &format!("{title}: LPOB residual (blue), impact band (orange), true external torque (black, simulations), ±N1 (grey); contacts green, collisions red; N·m, linear within ±1, logarithmic beyond"),
            &("sans-serif", 18).into_font().color(&BLACK),
            (10, 10),
        )
        .map_err(|e| err(&e))?;
    let t0 = envelope.bins.first().map_or(0.0, |b| b.t);
    let t1 = envelope.bins.last().map_or(1.0, |b| b.t).max(t0 + 1e-3);
    for (j, area) in body.split_evenly((N, 1)).iter().enumerate() {
        let mut ymax = 0.5f64;
        for b in &envelope.bins {
            for s in 0..SERIES {
                for v in [b.lo[s][j], b.hi[s][j]] {
                    if v.is_finite() {
                        ymax = ymax.max(v.abs());
                    }
                }
            }
        }
        let top = symexp_scaled(ymax);
        let last = j == N - 1;
        let x_area = if last { 30 } else { 4 };
        let pixels = f64::from(area.dim_in_pixel().1) - 8.0 - f64::from(x_area);
        let mut chart = ChartBuilder::on(area)
            .margin(4)
            .x_label_area_size(x_area)
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1, SymlogAxis::new(top, pixels))
            .map_err(|e| err(&e))?;
        let mut mesh = chart.configure_mesh();
        mesh.disable_mesh()
            .y_desc(format!("joint {} (N·m)", j + 1))
            .label_style(("sans-serif", 12));
        if last {
            mesh.x_desc("t (s)");
        } else {
            // Only the last panel labels time: another's labels would fall on the panel
            // below it, over its shaded episodes.
            mesh.x_labels(0);
        }
        mesh.draw().map_err(|e| err(&e))?;
        for e in episodes {
            let color = match e.kind {
                EpisodeKind::Contact => RGBColor(200, 240, 200),
                EpisodeKind::Collision => RGBColor(250, 200, 200),
            };
            let end = e.t_end.unwrap_or(t1).max(e.t_start + 0.01);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(e.t_start, -top), (end, top)],
                    color.filled(),
                )))
                .map_err(|e| err(&e))?;
        }
        let line = |s: usize, lo: bool| {
            envelope
                .bins
                .iter()
                .map(move |b| (b.t, if lo { b.lo[s][j] } else { b.hi[s][j] }))
                .filter(|(_, v)| v.is_finite())
        };
        let grey = RGBColor(150, 150, 150);
        for (s, color) in [(0usize, BLUE), (1, RGBColor(230, 120, 0))] {
            for lo in [false, true] {
                chart
                    .draw_series(LineSeries::new(line(s, lo), color.stroke_width(1)))
                    .map_err(|e| err(&e))?;
            }
        }
        for lo in [false, true] {
            chart
                .draw_series(LineSeries::new(line(3, lo), BLACK.stroke_width(1)))
                .map_err(|e| err(&e))?;
        }
        for sign in [1.0, -1.0] {
            chart
                .draw_series(LineSeries::new(
                    envelope.bins.iter().map(move |b| (b.t, sign * b.hi[2][j])),
                    grey.stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
        }
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 5 N·m push beside a 100 N·m impact reaches log₁₀ 6 / log₁₀ 101 = 0.388 of its height
    /// (at one linear scale, 0.05); within ±1 N·m the axis is nearly linear (symlog(0.1) =
    /// log₁₀ 1.1 = 0.0414, 0.96 of the linear 0.0434 at the same slope at 0).
    #[test]
    fn a_push_beside_an_impact_is_visible() {
        let r = symlog(5.0) / symlog(100.0);
        assert!((r - 0.388).abs() < 1e-3, "{r}");
        assert!((symlog(0.1) - 0.0414).abs() < 1e-4);
        assert_eq!(symlog(-5.0), -symlog(5.0));
        assert_eq!(symlog(0.0), 0.0);
    }

    /// The ticks are symmetric, round, inside the axis and at least 16 pixels apart (15 once
    /// each is rounded to a whole pixel) on a
    /// 150-pixel panel, for axes from 0.3 to 3000 N·m.
    #[test]
    fn ticks_are_round_symmetric_and_apart() {
        for top in [0.3, 1.5, 12.0, 120.0, 3000.0] {
            let a = SymlogAxis::new(top, 150.0);
            let n = a.ticks.len();
            assert!(n >= 3 && n % 2 == 1, "{top}: {:?}", a.ticks);
            for (x, y) in a.ticks.iter().zip(a.ticks.iter().rev()) {
                assert_eq!(*x, -*y);
            }
            for w in a.ticks.windows(2) {
                let px = |v: f64| a.map(&v, (0, 150));
                assert!(px(w[1]) - px(w[0]) >= 15, "{top}: {:?}", a.ticks);
                assert!(w[1].abs() <= top);
            }
            assert_eq!(SymlogAxis::format(&-0.0), "0");
            assert_eq!(SymlogAxis::format(&50.0), "50");
            assert_eq!(SymlogAxis::format(&0.05), "0.05");
        }
    }
}

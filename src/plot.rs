//! PNG plots of a replay in the style of the paper's figures: per joint the LPOB residual and
//! the impact band with the LPOB threshold lines ±N1, episodes shaded (contacts green,
//! collisions red). Drawn with `plotters`; labels in the vendored DejaVu Sans.
//!
//! The traces are kept as a min/max envelope over time bins whose width doubles whenever there
//! are more than [`MAX_BINS`], so a plot of an hour-long log takes as little memory as one of a
//! minute.

use std::path::Path;

use observer_core::{Episode, EpisodeKind};
use plotters::prelude::*;

/// Most bins kept per trace.
pub const MAX_BINS: usize = 4096;

const SERIES: usize = 4; // LPOB, impact band, N1, true external torque (NaN: unknown)
const N: usize = 6;

#[derive(Clone, Copy, Debug)]
struct Bin {
    t: f64,
    lo: [[f64; N]; SERIES],
    hi: [[f64; N]; SERIES],
    count: usize,
}

/// A streaming min/max envelope of the residual traces.
#[derive(Debug)]
pub struct Envelope {
    bins: Vec<Bin>,
    width: usize,
}

impl Default for Envelope {
    fn default() -> Self {
        Self::new()
    }
}

impl Envelope {
    /// Empty.
    pub fn new() -> Self {
        Self {
            bins: Vec::with_capacity(MAX_BINS + 1),
            width: 1,
        }
    }

    /// One sample: time, LPOB, impact band, the N1 in force.
    pub fn push(&mut self, t: f64, lpob: &[f64; N], impact: &[f64; N], n1: &[f64; N]) {
        self.push_with_truth(t, lpob, impact, n1, &[f64::NAN; N]);
    }

    /// One sample with the true external torque (simulations).
    pub fn push_with_truth(
        &mut self,
        t: f64,
        lpob: &[f64; N],
        impact: &[f64; N],
        n1: &[f64; N],
        truth: &[f64; N],
    ) {
        let v = [*lpob, *impact, *n1, *truth];
        match self.bins.last_mut() {
            Some(b) if b.count < self.width => {
                for s in 0..SERIES {
                    for j in 0..N {
                        // NaN-aware: a NaN bin stays NaN only until a number arrives.
                        b.lo[s][j] = if b.lo[s][j].is_nan() {
                            v[s][j]
                        } else {
                            b.lo[s][j].min(v[s][j])
                        };
                        b.hi[s][j] = if b.hi[s][j].is_nan() {
                            v[s][j]
                        } else {
                            b.hi[s][j].max(v[s][j])
                        };
                    }
                }
                b.count += 1;
            }
            _ => self.bins.push(Bin {
                t,
                lo: v,
                hi: v,
                count: 1,
            }),
        }
        if self.bins.len() > MAX_BINS {
            let merged: Vec<Bin> = self
                .bins
                .chunks(2)
                .map(|c| {
                    let mut b = c[0];
                    if let Some(o) = c.get(1) {
                        for s in 0..SERIES {
                            for j in 0..N {
                                b.lo[s][j] = b.lo[s][j].min(o.lo[s][j]);
                                b.hi[s][j] = b.hi[s][j].max(o.hi[s][j]);
                            }
                        }
                        b.count += o.count;
                    }
                    b
                })
                .collect();
            self.bins = merged;
            self.width *= 2;
        }
    }

    fn is_empty(&self) -> bool {
        self.bins.is_empty()
    }
}

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../assets/fonts/DejaVuSans.ttf"),
        );
    });
}

/// Why a plot could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("{file}: cannot draw the plot: {message}")]
pub struct PlotError {
    /// The output file.
    pub file: String,
    /// What went wrong.
    pub message: String,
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
            &format!("{title}: LPOB residual (blue), impact band (orange), true external torque (black, simulations), ±N1 (grey); contacts green, collisions red"),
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
        ymax *= 1.1;
        let mut chart = ChartBuilder::on(area)
            .margin(4)
            .x_label_area_size(if j == N - 1 { 30 } else { 4 })
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1, -ymax..ymax)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .y_desc(format!("joint {} (N·m)", j + 1))
            .x_desc(if j == N - 1 { "t (s)" } else { "" })
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| err(&e))?;
        for e in episodes {
            let color = match e.kind {
                EpisodeKind::Contact => RGBColor(200, 240, 200),
                EpisodeKind::Collision => RGBColor(250, 200, 200),
            };
            let end = e.t_end.unwrap_or(t1).max(e.t_start + 0.01);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(e.t_start, -ymax), (end, ymax)],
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

/// The friction experiment (Sect. 5.2) in the style of the paper's Fig. 5 and Fig. 6: per joint,
/// the Eq. 40 levels against speed with the true Eq. 36 curve (black), the Coulomb + viscous fit
/// (blue) and the Eq. 36 fit (red); below, the LPOB of the moving joints on a collision-free
/// motion without compensation (grey), with the linear fit (blue) and with the kept model
/// (green).
///
/// # Errors
/// [`PlotError`] when the backend cannot draw or write.
pub fn plot_friction(
    path: &Path,
    f: &crate::scenarios::FrictionExperiment,
) -> Result<(), PlotError> {
    register_font();
    let err = |e: &dyn std::fmt::Display| PlotError {
        file: path.display().to_string(),
        message: e.to_string(),
    };
    let root = BitMapBackend::new(path, (1400, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (header, body) = root.split_vertically(40);
    header
        .draw_text(
            "friction (Sect. 5.2): Eq. 40 levels (dots), true Eq. 36 (black), Coulomb + viscous fit (blue), Eq. 36 fit (red); LPOB without compensation (grey), linear (blue), kept model (green)",
            &("sans-serif", 16).into_font().color(&BLACK),
            (10, 10),
        )
        .map_err(|e| err(&e))?;
    let (top, bottom) = body.split_vertically(430);
    let cols = f.joints.len().max(1);
    let eq36 = |l: [f64; 4], v: f64| l[0] + l[1] * v + l[2] * (-l[3] * v).exp();
    for (area, j) in top.split_evenly((1, cols)).iter().zip(&f.joints) {
        let vmax = j
            .linear
            .levels
            .iter()
            .map(|l| l.velocity)
            .fold(0.1f64, f64::max)
            * 1.05;
        let fmax = j
            .linear
            .levels
            .iter()
            .map(|l| l.friction)
            .chain([eq36(j.truth, vmax), j.truth[0] + j.truth[2]])
            .fold(0.1f64, f64::max)
            * 1.1;
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .caption(format!("joint {}", j.joint), ("sans-serif", 16))
            .x_label_area_size(34)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..vmax, 0.0..fmax)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("q̇ (rad/s)")
            .y_desc("friction (N·m)")
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| err(&e))?;
        let grid = |g: &dyn Fn(f64) -> f64| {
            (0..=200)
                .map(|k| {
                    let v = vmax * k as f64 / 200.0;
                    (v, g(v))
                })
                .collect::<Vec<_>>()
        };
        chart
            .draw_series(LineSeries::new(
                grid(&|v| eq36(j.truth, v)),
                BLACK.stroke_width(2),
            ))
            .map_err(|e| err(&e))?;
        let (fc, fv) = (j.linear.coulomb, j.linear.viscous);
        chart
            .draw_series(LineSeries::new(
                grid(&|v| fc + fv * v),
                BLUE.stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
        if let Some(st) = &j.stribeck {
            let l = [st.lambda1, st.lambda2, st.lambda3, st.lambda4];
            chart
                .draw_series(LineSeries::new(grid(&|v| eq36(l, v)), RED.stroke_width(1)))
                .map_err(|e| err(&e))?;
        }
        chart
            .draw_series(
                j.linear
                    .levels
                    .iter()
                    .map(|l| Circle::new((l.velocity, l.friction), 4, BLACK.filled())),
            )
            .map_err(|e| err(&e))?;
    }
    let t0 = f.fig6.first().map_or(0.0, |s| s.0);
    let t1 = f.fig6.last().map_or(1.0, |s| s.0).max(t0 + 1e-3);
    for (k, area) in bottom.split_evenly((1, 2)).iter().enumerate() {
        let ymax = f
            .fig6
            .iter()
            .flat_map(|s| s.1.iter().map(move |c| c[k].abs()))
            .filter(|v| v.is_finite())
            .fold(0.5f64, f64::max)
            * 1.1;
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .caption(
                format!("LPOB, joint {} (Fig. 6)", k + 2),
                ("sans-serif", 16),
            )
            .x_label_area_size(34)
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1, -ymax..ymax)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("t (s)")
            .y_desc("N·m")
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| err(&e))?;
        for (c, color) in [
            (0usize, RGBColor(150, 150, 150)),
            (1, BLUE),
            (2, RGBColor(0, 150, 0)),
        ] {
            chart
                .draw_series(LineSeries::new(
                    f.fig6
                        .iter()
                        .map(|s| (s.0, s.1[c][k]))
                        .filter(|(_, v)| v.is_finite()),
                    color.stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
        }
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

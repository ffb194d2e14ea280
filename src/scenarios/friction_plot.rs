//! The friction experiment's figure (Sect. 5.2, the paper's Fig. 5 and Fig. 6).

use std::path::Path;

use plotters::prelude::*;

use crate::plot::{register_font, PlotError};

/// The friction experiment (Sect. 5.2) in the style of the paper's Fig. 5 and Fig. 6: per joint,
/// the Eq. 40 levels against speed with the true Eq. 36 curve (black), the Coulomb + viscous fit
/// (blue) and the Eq. 36 fit (red); below, the LPOB of the moving joints on a collision-free
/// motion without compensation (grey), with the linear fit (blue) and with the kept model
/// (green).
///
/// # Errors
/// [`PlotError`] when the backend cannot draw or write.
pub fn plot_friction(path: &Path, f: &super::FrictionExperiment) -> Result<(), PlotError> {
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

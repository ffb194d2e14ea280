//! PNG plots of a replay in the style of the paper's figures: per joint the LPOB residual and
//! the impact band with the LPOB threshold lines ±N1, episodes shaded (contacts green,
//! collisions red). Drawn with `plotters`; labels in the vendored DejaVu Sans.
//!
//! The traces are kept as a min/max envelope over time bins whose width doubles whenever there
//! are more than [`MAX_BINS`], so a plot of an hour-long log takes as little memory as one of a
//! minute.

mod envelope;
mod residuals;

pub use envelope::{Envelope, MAX_BINS};
pub use residuals::plot;

use plotters::prelude::*;

/// The vendored DejaVu Sans as the plots' "sans-serif", registered once.
pub(crate) fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../../assets/fonts/DejaVuSans.ttf"),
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

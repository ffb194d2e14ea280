//! What the commands write about a run, as [`Sink`]s a session's driver feeds in one pass:
//! the residual CSV, the events JSON, JSON lines, the PNG plot ([`crate::plot`]), the summary
//! ([`LogReplay`]) and the score ([`crate::scoring::Scored`]).

pub mod events;
mod events_file;
mod json_lines;
pub mod output;
mod plot_file;
pub mod residuals;
mod sink;
mod summary;

use std::path::{Path, PathBuf};

pub use events::{
    events_document, events_json, events_json_with_repairs, LogEpisode, LogRepairs, Rejected,
    RejectedSample, Unwatched, REJECTED_LISTED,
};
pub use events_file::EventsFile;
pub use json_lines::JsonLines;
pub use plot_file::PlotFile;
pub use residuals::ResidualCsv;
pub use sink::{Each, Sink};
pub use summary::LogReplay;

/// Why a report file could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// Creating, writing or renaming the file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The report file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// The output path is refused (not a regular file, or one of the run's inputs).
    #[error(transparent)]
    Refused(#[from] output::OutputRefused),
    /// The plot could not be drawn.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// The CSV writer failed.
    #[error("{}: {source}", path.display())]
    Csv {
        /// The report file.
        path: PathBuf,
        /// What the writer said.
        source: csv::Error,
    },
}

impl ReportError {
    fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    fn csv(path: &Path, source: csv::Error) -> Self {
        Self::Csv {
            path: path.to_path_buf(),
            source,
        }
    }
}

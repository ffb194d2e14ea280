//! What the commands write about a replay: the residual CSV, the events JSON, and the plots
//! ([`crate::plot`]), fed in one pass by [`Traces`].

pub mod events;
pub mod output;
pub mod residuals;
pub mod traces;

use std::path::{Path, PathBuf};

pub use events::{
    events_document, events_json, events_json_with_repairs, LogEpisode, LogRepairs, Rejected,
    RejectedSample, Unwatched, REJECTED_LISTED,
};
pub use residuals::ResidualCsv;
pub use traces::Traces;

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

//! The events JSON of one run as a sink: `{"events": [...]}` with the run's repairs and
//! rejected samples, written whole at its end.

use std::path::PathBuf;

use super::{events_document, output, LogReplay, ReportError, Sink};

/// `<name>.events.json` (or any path), written when the run ends.
#[derive(Clone, Debug)]
pub struct EventsFile {
    path: PathBuf,
    /// The log's name in the document (`None`: a document of one run, without `log` keys).
    log: Option<String>,
}

impl EventsFile {
    /// The document at `path`; `log` names the run in it (`None` writes no `log` key).
    pub fn new(path: impl Into<PathBuf>, log: Option<String>) -> Self {
        Self {
            path: path.into(),
            log,
        }
    }
}

impl Sink<6> for EventsFile {
    fn finish(&mut self, run: &LogReplay<6>) -> Result<(), ReportError> {
        let log = self.log.as_deref();
        let json = events_document(
            [(log, run.episodes.as_slice())],
            [(log, &run.repairs)],
            [(log, &run.rejected)],
        );
        output::write_atomic(&self.path, json.as_bytes())
    }
}

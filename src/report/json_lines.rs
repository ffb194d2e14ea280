//! Events and episodes as JSON lines, one object a line as each happens: what a live monitor
//! streams to a pipe, a socket or a log collector. An event line is
//! `{"type":"event","log":…,"kind":…,"t_start":…,…}` (the library's `Event` through serde)
//! and an episode line `{"type":"episode","log":…,"kind":…,"t_start":…,…}` (its `Episode`),
//! the `log` key only where a name was given. Each line is flushed when written.

use std::io::Write;
use std::path::PathBuf;

use observer_core::{Episode, Event};
use serde::Serialize;

use super::{ReportError, Sink};

/// A writer of JSON lines.
#[derive(Debug)]
pub struct JsonLines<W: Write> {
    out: W,
    log: Option<String>,
    /// Where the lines go, for errors.
    target: PathBuf,
}

#[derive(Serialize)]
struct Line<'a, T: Serialize> {
    #[serde(rename = "type")]
    kind: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    log: Option<&'a str>,
    #[serde(flatten)]
    value: &'a T,
}

impl<W: Write> JsonLines<W> {
    /// Lines to `out` (named `target` in errors: a path, or `stdout`); `log` names the run.
    pub fn new(out: W, target: impl Into<PathBuf>, log: Option<String>) -> Self {
        Self {
            out,
            log,
            target: target.into(),
        }
    }

    /// The writer back.
    pub fn into_inner(self) -> W {
        self.out
    }

    fn line<T: Serialize>(&mut self, kind: &'static str, value: &T) -> Result<(), ReportError> {
        let line = Line {
            kind,
            log: self.log.as_deref(),
            value,
        };
        let io = |e: std::io::Error| ReportError::Io {
            path: self.target.clone(),
            source: e,
        };
        serde_json::to_writer(&mut self.out, &line).map_err(|e| io(e.into()))?;
        self.out
            .write_all(b"\n")
            .and_then(|()| self.out.flush())
            .map_err(io)
    }
}

impl<W: Write, const N: usize> Sink<N> for JsonLines<W> {
    fn event(&mut self, e: &Event<f64, N>) -> Result<(), ReportError> {
        self.line("event", e)
    }

    fn episode(&mut self, e: &Episode<f64, N>) -> Result<(), ReportError> {
        self.line("episode", e)
    }
}

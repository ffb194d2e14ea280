//! The events JSON of `observe --json`, `observe --out` and `simulate`: `{"events": [...]}`,
//! one entry per episode (the library's [`Episode`] through serde), with its log's name where
//! several logs share one document.

use observer_core::Episode;
use serde::{Deserialize, Serialize};

use crate::log::LogFaults;

/// One episode and the log it was found in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogEpisode {
    /// The log's name (absent where the document covers one run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log: Option<String>,
    /// The episode.
    #[serde(flatten)]
    pub episode: Episode<f64, 6>,
}

/// What the log reader repaired in one log (only logs with a repair are listed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogRepairs {
    /// The log's name (absent where the document covers one run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log: Option<String>,
    /// The repairs: reordered, repeated and off-grid rows, and the gaps.
    #[serde(flatten)]
    pub faults: LogFaults,
}

/// `{"events": [...]}`, and `"repairs": [...]` when a log needed repairs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventsDocument {
    /// Every episode, log by log, in time order within a log.
    pub events: Vec<LogEpisode>,
    /// What the reader repaired, log by log (gaps ending a segment among them).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub repairs: Vec<LogRepairs>,
}

/// The document for `logs` (name and episodes; a `None` name writes no `log` key), pretty
/// printed with a final newline. Non-finite numbers are `null`, so it is always valid JSON.
pub fn events_json<'a>(
    logs: impl IntoIterator<Item = (Option<&'a str>, &'a [Episode<f64, 6>])>,
) -> String {
    events_json_with_repairs(logs, [])
}

/// As [`events_json`], with the reader's repairs of the logs (clean logs are left out).
pub fn events_json_with_repairs<'a>(
    logs: impl IntoIterator<Item = (Option<&'a str>, &'a [Episode<f64, 6>])>,
    repairs: impl IntoIterator<Item = (Option<&'a str>, &'a LogFaults)>,
) -> String {
    let doc = EventsDocument {
        repairs: repairs
            .into_iter()
            .filter(|(_, f)| !f.is_clean())
            .map(|(name, f)| LogRepairs {
                log: name.map(str::to_string),
                faults: f.clone(),
            })
            .collect(),
        events: logs
            .into_iter()
            .flat_map(|(name, eps)| {
                eps.iter().map(move |e| LogEpisode {
                    log: name.map(str::to_string),
                    episode: *e,
                })
            })
            .collect(),
    };
    // Serializing plain structs of numbers and strings to a String cannot fail.
    serde_json::to_string_pretty(&doc).unwrap_or_else(|_| "{\"events\":[]}".into()) + "\n"
}

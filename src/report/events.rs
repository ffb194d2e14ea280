//! The events JSON of `observe --json`, `observe --out` and `simulate`: `{"events": [...]}`,
//! one entry per episode (the library's [`Episode`] through serde), with its log's name where
//! several logs share one document.

use observer_core::Episode;
use serde::{Deserialize, Serialize};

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

/// `{"events": [...]}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventsDocument {
    /// Every episode, log by log, in time order within a log.
    pub events: Vec<LogEpisode>,
}

/// The document for `logs` (name and episodes; a `None` name writes no `log` key), pretty
/// printed with a final newline. Non-finite numbers are `null`, so it is always valid JSON.
pub fn events_json<'a>(
    logs: impl IntoIterator<Item = (Option<&'a str>, &'a [Episode<f64, 6>])>,
) -> String {
    let doc = EventsDocument {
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

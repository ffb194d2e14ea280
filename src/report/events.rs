//! The events JSON of `observe --json`, `observe --out` and `simulate`: `{"events": [...]}`,
//! one entry per episode (the library's [`Episode`] through serde), with its log's name where
//! several logs share one document.

use observer_core::Episode;
use serde::{Deserialize, Serialize};

use crate::log::Repairs;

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
    pub repairs: Repairs,
}

/// One input sample the monitor rejected: when, and what was wrong. A non-finite value is
/// written as the string `"nan"`, `"inf"` or `"-inf"` (JSON has no such numbers, and `null`
/// would not say which), so the document reads back as it was written.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RejectedSample {
    /// The sample's time, s.
    pub t: f64,
    /// The input, the joint, the value, whether the last valid sample stood in for it, and
    /// why it was rejected (`limit`, `step` or `stuck`).
    #[serde(with = "fault_json")]
    #[serde(flatten)]
    pub fault: observer_core::SampleFault,
}

/// [`observer_core::SampleFault`] with its value as a number or `"nan"`/`"inf"`/`"-inf"`.
mod fault_json {
    use observer_core::{FaultReason, SampleFault, Signal};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    #[serde(untagged)]
    enum Value {
        Number(f64),
        Word(String),
    }

    #[derive(Serialize, Deserialize)]
    struct Fault {
        signal: Signal,
        joint: usize,
        value: Value,
        bridged: bool,
        #[serde(default)]
        reason: FaultReason,
    }

    pub fn serialize<S: Serializer>(f: &SampleFault, s: S) -> Result<S::Ok, S::Error> {
        let value = if f.value.is_finite() {
            Value::Number(f.value)
        } else if f.value.is_nan() {
            Value::Word("nan".into())
        } else if f.value > 0.0 {
            Value::Word("inf".into())
        } else {
            Value::Word("-inf".into())
        };
        Fault {
            signal: f.signal,
            joint: f.joint,
            value,
            bridged: f.bridged,
            reason: f.reason,
        }
        .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<SampleFault, D::Error> {
        let f = Fault::deserialize(d)?;
        let value = match f.value {
            Value::Number(v) => v,
            Value::Word(w) => match w.as_str() {
                "nan" => f64::NAN,
                "inf" => f64::INFINITY,
                "-inf" => f64::NEG_INFINITY,
                other => {
                    return Err(serde::de::Error::custom(format!(
                        "value `{other}`: expected a number, nan, inf or -inf"
                    )))
                }
            },
        };
        Ok(SampleFault {
            signal: f.signal,
            joint: f.joint,
            value,
            bridged: f.bridged,
            reason: f.reason,
        })
    }
}

/// The input samples the monitor rejected in one log: how many, how many were bridged (the
/// others stopped the observers, which restarted at the next valid sample: a new segment),
/// and the first [`REJECTED_LISTED`] of them.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Rejected {
    /// The log's name (absent where the document covers one run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log: Option<String>,
    /// Samples rejected.
    pub count: usize,
    /// Of them, bridged by the last valid sample.
    pub bridged: usize,
    /// The first ones, in time order.
    pub first: Vec<RejectedSample>,
    /// Of them, values beyond the joint limits (a finite position, velocity or torque past its
    /// limit): more than 1 % of a log's samples says the limits are below what the arm
    /// reaches, or the log is not in the settings' units (positions in millirad, degrees).
    #[serde(default)]
    pub beyond_limits: usize,
    /// The windows the monitor could not watch: runs of samples rejected while the observers
    /// were stopped (more than `max_bridged` in a row, or a stuck channel), the first
    /// [`REJECTED_LISTED`] of them. A gap in the log is the reader's (`repairs`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unwatched: Vec<Unwatched>,
    /// Whether the last sample recorded was in an unwatched window.
    #[serde(skip)]
    open: bool,
}

/// A window of samples the monitor could not watch: the observers were stopped from the
/// first sample to the last (they restart at the next valid one, and detection with them).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Unwatched {
    /// The first sample's time, s.
    pub from: f64,
    /// The last sample's time, s.
    pub to: f64,
    /// Samples in it.
    pub samples: usize,
}

/// How many rejected samples a log's entry lists (the count has them all): a log of NaN rows
/// gives a bounded document.
pub const REJECTED_LISTED: usize = 20;

impl Rejected {
    /// Records the monitor's verdict on the sample at `t`: its fault, if it was rejected.
    pub fn record(&mut self, t: f64, fault: Option<observer_core::SampleFault>) {
        match fault {
            Some(f) => self.push(t, f),
            None => self.open = false,
        }
    }

    /// Counts one rejected sample at `t`.
    pub fn push(&mut self, t: f64, fault: observer_core::SampleFault) {
        use observer_core::FaultReason;
        self.count += 1;
        self.bridged += usize::from(fault.bridged);
        self.beyond_limits +=
            usize::from(fault.reason == FaultReason::Limit && fault.value.is_finite());
        if self.first.len() < REJECTED_LISTED {
            self.first.push(RejectedSample { t, fault });
        }
        if fault.bridged {
            self.open = false;
        } else if self.open {
            if let Some(w) = self.unwatched.last_mut() {
                w.to = t;
                w.samples += 1;
            }
        } else {
            self.open = self.unwatched.len() < REJECTED_LISTED;
            if self.open {
                self.unwatched.push(Unwatched {
                    from: t,
                    to: t,
                    samples: 1,
                });
            }
        }
    }

    /// Samples rejected while the observers were stopped (not bridged).
    pub fn unwatched_samples(&self) -> usize {
        self.count - self.bridged
    }
}

/// `{"events": [...]}`, and `"repairs": [...]` when a log needed repairs, `"rejected": [...]`
/// when the monitor rejected input samples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventsDocument {
    /// Every episode, log by log, in time order within a log.
    pub events: Vec<LogEpisode>,
    /// What the reader repaired, log by log (gaps ending a segment among them).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub repairs: Vec<LogRepairs>,
    /// The input samples the monitor rejected, log by log (logs without any are left out).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rejected: Vec<Rejected>,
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
    repairs: impl IntoIterator<Item = (Option<&'a str>, &'a Repairs)>,
) -> String {
    events_document(logs, repairs, [])
}

/// As [`events_json_with_repairs`], with the samples the monitor rejected in each log (`None`
/// names are kept as given; logs without a rejected sample are left out).
pub fn events_document<'a>(
    logs: impl IntoIterator<Item = (Option<&'a str>, &'a [Episode<f64, 6>])>,
    repairs: impl IntoIterator<Item = (Option<&'a str>, &'a Repairs)>,
    rejected: impl IntoIterator<Item = (Option<&'a str>, &'a Rejected)>,
) -> String {
    let doc = EventsDocument {
        rejected: rejected
            .into_iter()
            .filter(|(_, r)| r.count > 0)
            .map(|(name, r)| Rejected {
                log: name.map(str::to_string),
                ..r.clone()
            })
            .collect(),
        repairs: repairs
            .into_iter()
            .filter(|(_, f)| !f.is_clean())
            .map(|(name, f)| LogRepairs {
                log: name.map(str::to_string),
                repairs: f.clone(),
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

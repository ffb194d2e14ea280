//! What the commands write about a replay: the events JSON (here), and the plots
//! ([`crate::plot`]).

pub mod events;

pub use events::{events_json, LogEpisode};

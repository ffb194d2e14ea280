//! Scoring of replayed episodes against a session's ground truth (`<log>.json` `events`), by
//! the rules of the detection issue:
//!
//! * an episode belongs to the truth event whose window [t_start − 10 ms, t_end + 0.1 s]
//!   contains its detection time; an episode that belongs to none is a false alarm, and every
//!   episode after the first inside one event is a false alarm too;
//! * an event is found when an episode belongs to it; its kind is right when the first one's
//!   kind is the event's; its link is right when it is the hit link or the most distal link
//!   whose joint carries ≥ 10 % of the event's peak true torque and ≥ 1 N·m;
//! * a collision's delay is the detection time minus the true start.
//!
//! Used by the tests on the public sessions, by `tauwatch simulate`, and by `tauwatch observe
//! --truth`, through the [`Scored`] sink.

use std::path::Path;

use observer_core::{Episode, EpisodeKind};
use serde::Deserialize;

/// One true external force of a log.
#[derive(Clone, Debug)]
pub struct TruthEvent {
    /// Contact or collision.
    pub kind: EpisodeKind,
    /// The link hit, 1-based.
    pub link: usize,
    /// When the force starts, s.
    pub t_start: f64,
    /// When it ends, s.
    pub t_end: f64,
    /// Peak |τ_ext| per joint over the event, N·m.
    pub peak_tau: [f64; 6],
}

impl TruthEvent {
    /// The links a correct isolation may name: the hit link, or the most distal link whose
    /// joint carries ≥ 10 % of the event's peak torque and ≥ 1 N·m.
    pub fn acceptable_links(&self) -> (usize, Option<usize>) {
        let peak = self.peak_tau.iter().cloned().fold(0.0, f64::max);
        let alt = (0..6)
            .rev()
            .find(|&i| self.peak_tau[i] >= 0.1 * peak && self.peak_tau[i] >= 1.0)
            .map(|i| i + 1);
        (self.link, alt)
    }
}

/// A truth event as the session metadata writes it (other keys are ignored).
#[derive(Deserialize)]
struct TruthRecord {
    kind: EpisodeKind,
    link: usize,
    t_start: f64,
    t_end: f64,
    #[serde(rename = "peak_abs_tau_ext_Nm")]
    peak_tau: [f64; 6],
}

#[derive(Deserialize)]
struct TruthFile {
    #[serde(default)]
    events: Vec<TruthRecord>,
}

/// Reads the `events` of a log's metadata JSON (panics on a malformed file: for tests).
pub fn read_truth(path: &Path) -> Vec<TruthEvent> {
    load_truth(path).unwrap_or_else(|e| panic!("{e}"))
}

/// Reads the `events` of a log's metadata JSON (the sessions' `<log>.json`).
///
/// # Errors
/// A one-line message naming the file and what is wrong with it.
pub fn load_truth(path: &Path) -> Result<Vec<TruthEvent>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let f: TruthFile =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(f.events
        .into_iter()
        .map(|e| TruthEvent {
            kind: e.kind,
            link: e.link,
            t_start: e.t_start,
            t_end: e.t_end,
            peak_tau: e.peak_tau,
        })
        .collect())
}

/// Tallies over any number of logs.
#[derive(Clone, Debug, Default)]
pub struct Score {
    /// True events.
    pub events: usize,
    /// Events with an episode.
    pub found: usize,
    /// True collisions.
    pub collisions: usize,
    /// Collisions with a collision episode.
    pub collisions_found: usize,
    /// Events whose first episode has the right kind.
    pub kind_right: usize,
    /// Events whose first episode names an acceptable link.
    pub link_right: usize,
    /// Episodes outside every event, and second episodes inside one.
    pub false_alarms: usize,
    /// Collision detection delays, ms.
    pub delays_ms: Vec<f64>,
    /// One line per problem, for the report.
    pub problems: Vec<String>,
    /// The events no episode found: the log's name and the event.
    pub missed: Vec<(String, TruthEvent)>,
}

impl Score {
    /// Scores the episodes of one log against its truth.
    pub fn add(&mut self, log: &str, truth: &[TruthEvent], episodes: &[Episode<f64, 6>]) {
        let mut owner = vec![None; episodes.len()];
        for (k, e) in episodes.iter().enumerate() {
            owner[k] = truth
                .iter()
                .position(|t| e.t_detect >= t.t_start - 0.01 && e.t_detect <= t.t_end + 0.1);
            if owner[k].is_none() {
                self.false_alarms += 1;
                self.problems.push(format!("{log}: false alarm {e}"));
            }
        }
        for (j, t) in truth.iter().enumerate() {
            self.events += 1;
            if t.kind == EpisodeKind::Collision {
                self.collisions += 1;
            }
            let mine: Vec<&Episode<f64, 6>> = episodes
                .iter()
                .zip(&owner)
                .filter(|(_, o)| **o == Some(j))
                .map(|(e, _)| e)
                .collect();
            let Some(first) = mine.first() else {
                self.problems.push(format!(
                    "{log}: missed {} on link {} at {:.3} s (peak τ {:?})",
                    t.kind.name(),
                    t.link,
                    t.t_start,
                    t.peak_tau
                ));
                self.missed.push((log.to_string(), t.clone()));
                continue;
            };
            self.found += 1;
            if mine.len() > 1 {
                self.false_alarms += mine.len() - 1;
                for e in &mine[1..] {
                    self.problems
                        .push(format!("{log}: second episode in one event: {e}"));
                }
            }
            if first.kind == t.kind {
                self.kind_right += 1;
            } else {
                self.problems.push(format!(
                    "{log}: {} on link {} at {:.3} s reported as {first}",
                    t.kind.name(),
                    t.link,
                    t.t_start
                ));
            }
            let (hit, alt) = t.acceptable_links();
            if first.link == Some(hit) || (alt.is_some() && first.link == alt) {
                self.link_right += 1;
            } else {
                self.problems.push(format!(
                    "{log}: {} on link {} (alt {:?}, true peaks {:?}) isolated as {:?}: {first}",
                    t.kind.name(),
                    t.link,
                    alt,
                    t.peak_tau,
                    first.link
                ));
            }
            if t.kind == EpisodeKind::Collision {
                if let Some(c) = mine.iter().find(|e| e.kind == EpisodeKind::Collision) {
                    self.collisions_found += 1;
                    self.delays_ms.push((c.t_detect - t.t_start) * 1e3);
                }
            }
        }
    }

    /// The `p`-th percentile (0–100, nearest rank) of the collision delays, ms (NaN without
    /// collisions).
    pub fn delay_percentile_ms(&self, p: f64) -> f64 {
        let mut d = self.delays_ms.clone();
        if d.is_empty() {
            return f64::NAN;
        }
        d.sort_by(|a, b| a.total_cmp(b));
        d[((p.clamp(0.0, 100.0) / 100.0) * (d.len() - 1) as f64).round() as usize]
    }

    /// Median collision delay, ms (NaN without collisions).
    pub fn median_delay_ms(&self) -> f64 {
        self.delay_percentile_ms(50.0)
    }

    /// Largest collision delay, ms (NaN without collisions).
    pub fn max_delay_ms(&self) -> f64 {
        self.delay_percentile_ms(100.0)
    }

    /// Adds another tally.
    pub fn merge(&mut self, o: &Score) {
        self.events += o.events;
        self.found += o.found;
        self.collisions += o.collisions;
        self.collisions_found += o.collisions_found;
        self.kind_right += o.kind_right;
        self.link_right += o.link_right;
        self.false_alarms += o.false_alarms;
        self.delays_ms.extend(&o.delays_ms);
        self.problems.extend(o.problems.iter().cloned());
        self.missed.extend(o.missed.iter().cloned());
    }

    /// A Markdown table row.
    pub fn row(&self, name: &str) -> String {
        format!(
            "| {name} | {}/{} | {}/{} | {} | {}/{} ({:.0} %) | {}/{} ({:.0} %) | {} | {} |",
            self.found,
            self.events,
            self.collisions_found,
            self.collisions,
            self.false_alarms,
            self.kind_right,
            self.found,
            100.0 * self.kind_right as f64 / self.found.max(1) as f64,
            self.link_right,
            self.found,
            100.0 * self.link_right as f64 / self.found.max(1) as f64,
            delay_cell(self.median_delay_ms()),
            delay_cell(self.max_delay_ms())
        )
    }
}

/// A delay as a table shows it: one decimal, or "—" where there is none (no collision: a
/// reader takes "NaN" for a failure).
pub fn delay_cell(ms: f64) -> String {
    if ms.is_finite() {
        format!("{ms:.1}")
    } else {
        "—".into()
    }
}

/// The score as a sink: one run's episodes scored against its truth when it ends.
#[derive(Clone, Debug)]
pub struct Scored {
    log: String,
    truth: Vec<TruthEvent>,
    /// The tally so far.
    pub score: Score,
}

impl Scored {
    /// Scores the run named `log` against `truth`.
    pub fn new(log: impl Into<String>, truth: Vec<TruthEvent>) -> Self {
        Self {
            log: log.into(),
            truth,
            score: Score::default(),
        }
    }
}

impl crate::report::Sink<6> for Scored {
    fn finish(
        &mut self,
        run: &crate::report::LogReplay<6>,
    ) -> Result<(), crate::report::ReportError> {
        self.score.add(&self.log, &self.truth, &run.episodes);
        Ok(())
    }
}

/// The table header matching [`Score::row`].
pub const TABLE_HEADER: &str = "| condition | events found | collisions found | false alarms | kind right | link right | median delay (ms) | max delay (ms) |\n| --- | --- | --- | --- | --- | --- | --- | --- |";

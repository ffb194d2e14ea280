//! What a logger did wrong, as the reader found and repaired it: reordered and repeated rows,
//! rows off the sample grid, and gaps. Every repair is counted, so a report can say what was
//! done to the log (nothing is repaired silently).

use serde::{Deserialize, Serialize};

/// Gaps kept with their times; more are only counted (memory stays bounded).
pub const MAX_GAPS_KEPT: usize = 1000;

/// A stretch of the log without rows.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gap {
    /// The last row before the gap, s.
    pub t_before: f64,
    /// The first row after it, s.
    pub t_after: f64,
    /// Rows missing on the sample grid.
    pub missing: u64,
    /// `true`: short enough to be filled by linear interpolation; `false`: it ends a segment
    /// (the observers restart after it).
    pub filled: bool,
}

impl Gap {
    /// Its duration, s.
    pub fn duration(&self) -> f64 {
        self.t_after - self.t_before
    }
}

/// The repairs made to one log.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Repairs {
    /// Rows written ahead of older rows (earlier in the file than their time stamp says), put
    /// back in order.
    pub reordered: u64,
    /// Rows with the time stamp of another row, dropped (the first one is kept).
    pub duplicates: u64,
    /// Rows off the sample grid (a step that is not a whole number of periods), dropped.
    pub off_grid: u64,
    /// Rows filled in by interpolation across short gaps.
    pub filled: u64,
    /// Every gap (up to [`MAX_GAPS_KEPT`]).
    pub gaps: Vec<Gap>,
    /// Gaps found, kept or not.
    pub gap_count: u64,
    /// The file ended inside a record (a bag whose recording was cut short): what was read
    /// before is the log, and this says so.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truncated: Option<String>,
}

impl Repairs {
    /// Nothing was repaired.
    pub fn is_clean(&self) -> bool {
        self.reordered == 0
            && self.duplicates == 0
            && self.off_grid == 0
            && self.filled == 0
            && self.gap_count == 0
            && self.truncated.is_none()
    }

    /// Gaps that end a segment.
    pub fn segments_ended(&self) -> impl Iterator<Item = &Gap> {
        self.gaps.iter().filter(|g| !g.filled)
    }

    pub(crate) fn add_gap(&mut self, gap: Gap) {
        self.gap_count += 1;
        if self.gaps.len() < MAX_GAPS_KEPT {
            self.gaps.push(gap);
        }
    }
}

impl std::fmt::Display for Repairs {
    /// One clause per kind of repair, e.g. "2 gaps (longest 0.217 s, 1 ending a segment),
    /// 70 duplicate rows dropped, 141 rows reordered"; "clean" when there was none.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.is_clean() {
            return f.write_str("clean");
        }
        let mut parts = Vec::new();
        if self.gap_count > 0 {
            let longest = self.gaps.iter().map(Gap::duration).fold(0.0, f64::max);
            let ended = self.segments_ended().count();
            parts.push(format!(
                "{} gap(s) (longest {longest:.3} s, {ended} ending a segment, {} row(s) filled)",
                self.gap_count, self.filled
            ));
        }
        if self.duplicates > 0 {
            parts.push(format!("{} duplicate row(s) dropped", self.duplicates));
        }
        if self.reordered > 0 {
            parts.push(format!("{} row(s) reordered", self.reordered));
        }
        if self.off_grid > 0 {
            parts.push(format!("{} off-grid row(s) dropped", self.off_grid));
        }
        if let Some(why) = &self.truncated {
            parts.push(why.clone());
        }
        f.write_str(&parts.join(", "))
    }
}

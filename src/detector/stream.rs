//! A log streamed through a session in blocks, as `observe` replays it: memory flat in the
//! log's length, the dynamics of four samples at a time in SIMD lanes, and optionally the
//! parsing on a thread of its own.

use super::{DetectorError, Session};
use crate::log::{LogReader, ReadAhead, Repairs, Sample};
use crate::report::Sink;

/// Samples stepped together (a multiple of the four SIMD lanes; small enough to stay in cache).
pub const STEP_BLOCK: usize = 256;

/// Steps `head` (samples already read, e.g. to find the period) and then the rest of `reader`
/// through `session`, handing every output to `sink`; with `read_ahead` the log is parsed on
/// a thread of its own. Returns what the reader repaired in the log. Stops at the first error
/// of the log or the sink.
///
/// # Errors
/// The log's first error or the sink's first error.
pub fn stream_log<const N: usize>(
    session: &mut Session<N>,
    head: &[Sample<N>],
    reader: LogReader<N>,
    read_ahead: bool,
    sink: &mut impl Sink<N>,
) -> Result<Repairs, DetectorError> {
    let mut block = Vec::with_capacity(STEP_BLOCK);
    block.extend_from_slice(head);
    if read_ahead {
        // The reader thread's blocks are stepped where they are.
        session.step_read(&block, sink)?;
        let mut ahead = ReadAhead::new(reader);
        while let Some(b) = ahead.next_block() {
            session.step_read(b?, sink)?;
        }
        Ok(ahead.repairs().cloned().unwrap_or_default())
    } else {
        let mut reader = reader;
        for smp in reader.by_ref() {
            block.push(smp?);
            if block.len() == STEP_BLOCK {
                session.step_read(&block, sink)?;
                block.clear();
            }
        }
        session.step_read(&block, sink)?;
        Ok(reader.repairs().clone())
    }
}

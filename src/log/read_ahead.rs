//! A log read ahead on a second thread: parsing, most of a replay's time, overlaps with the
//! monitor. For a single long log on a machine with a core to spare (`tauwatch observe` uses it
//! when there are fewer logs than cores; with more logs, each core replays its own).
//!
//! The samples arrive in order, in blocks of [`READ_AHEAD_BLOCK`] through a channel holding at most
//! [`DEPTH`] blocks, and the emptied blocks go back to the reader: memory stays flat in the log
//! length and nothing is allocated per block once the pipeline is full. An error arrives where
//! the plain reader would give it, as the last item.

use std::sync::mpsc::{channel, sync_channel, Receiver, Sender};
use std::thread::JoinHandle;

use super::error::LogError;
use super::reader::LogReader;
use super::repairs::Repairs;
use super::Sample;

/// Samples per block the reader thread hands over.
pub const READ_AHEAD_BLOCK: usize = 1024;
/// Blocks read ahead of the consumer.
pub const DEPTH: usize = 4;

enum Message<const N: usize> {
    Block(Vec<Sample<N>>),
    /// The log ended, with the error that ended it, if any, and the reader's repairs.
    End(Option<LogError>, Repairs),
}

/// An iterator over the samples of a [`LogReader`] that is read on its own thread.
pub struct ReadAhead<const N: usize> {
    full: Option<Receiver<Message<N>>>,
    empty: Sender<Vec<Sample<N>>>,
    block: Vec<Sample<N>>,
    /// The next sample of `block` to return.
    at: usize,
    ended: bool,
    repairs: Option<Repairs>,
    thread: Option<JoinHandle<()>>,
}

impl<const N: usize> ReadAhead<N> {
    /// Starts reading `reader` (from where it is) on a new thread.
    pub fn new(mut reader: LogReader<N>) -> Self {
        let (full_tx, full) = sync_channel::<Message<N>>(DEPTH);
        let (empty, empty_rx) = channel::<Vec<Sample<N>>>();
        let thread = std::thread::spawn(move || loop {
            let mut block = empty_rx
                .try_recv()
                .unwrap_or_else(|_| Vec::with_capacity(READ_AHEAD_BLOCK));
            block.clear();
            let mut end = None;
            while block.len() < READ_AHEAD_BLOCK {
                match reader.next() {
                    Some(Ok(s)) => block.push(s),
                    Some(Err(e)) => {
                        end = Some(Some(e));
                        break;
                    }
                    None => {
                        end = Some(None);
                        break;
                    }
                }
            }
            // A send fails only when the consumer is gone: then stop reading.
            if !block.is_empty() && full_tx.send(Message::Block(block)).is_err() {
                return;
            }
            if let Some(e) = end {
                let _ = full_tx.send(Message::End(e, reader.repairs().clone()));
                return;
            }
        });
        Self {
            full: Some(full),
            empty,
            block: Vec::new(),
            at: 0,
            ended: false,
            repairs: None,
            thread: Some(thread),
        }
    }
}

impl<const N: usize> ReadAhead<N> {
    /// The reader's repairs ([`LogReader::faults`]), once the log has ended.
    pub fn repairs(&self) -> Option<&Repairs> {
        self.repairs.as_ref()
    }

    /// The samples not yet returned, a block at a time (the rest of the current block first),
    /// for a consumer that steps whole blocks: no copy of the samples one by one. The error
    /// that ended the log comes last, as from the iterator; then `None`.
    pub fn next_block(&mut self) -> Option<Result<&[Sample<N>], LogError>> {
        loop {
            if self.at < self.block.len() {
                let start = self.at;
                self.at = self.block.len();
                return Some(Ok(&self.block[start..]));
            }
            if self.ended {
                return None;
            }
            if let Err(end) = self.receive() {
                return end.map(Err);
            }
        }
    }

    /// Sends the spent block back to the reader for reuse and takes the next one; `Err` when
    /// the log has ended, with the error that ended it, if any.
    fn receive(&mut self) -> Result<(), Option<LogError>> {
        let _ = self.empty.send(std::mem::take(&mut self.block));
        self.at = 0;
        match self.full.as_ref().and_then(|rx| rx.recv().ok()) {
            Some(Message::Block(b)) => {
                self.block = b;
                Ok(())
            }
            Some(Message::End(e, repairs)) => {
                self.ended = true;
                self.repairs = Some(repairs);
                Err(e)
            }
            // The reader thread died without a word (it panicked): say so, once.
            None => {
                self.ended = true;
                Err(Some(LogError::Io {
                    file: "<read-ahead thread>".into(),
                    source: std::io::Error::other("the log reader stopped unexpectedly"),
                }))
            }
        }
    }
}

impl<const N: usize> Iterator for ReadAhead<N> {
    type Item = Result<Sample<N>, LogError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(s) = self.block.get(self.at) {
                self.at += 1;
                return Some(Ok(*s));
            }
            if self.ended {
                return None;
            }
            if let Err(end) = self.receive() {
                return end.map(Err);
            }
        }
    }
}

impl<const N: usize> Drop for ReadAhead<N> {
    fn drop(&mut self) {
        // Closing the channel stops the reader at its next block; wait for it so that no
        // thread outlives the replay.
        drop(self.full.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

//! The bytes of a log: plain or gzip-compressed files, numbers in cells, and lines found again
//! for an error message.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use super::error::LogError;

/// Opens a log, decompressing gzip: a file whose first bytes are gzip's magic number
/// (1f 8b), whatever its name says (`.gz`, `.GZ`, none).
pub(super) fn open(path: &Path) -> Result<Box<dyn Read + Send>, LogError> {
    use std::io::BufRead;
    let io = |source| LogError::Io {
        file: path.to_path_buf(),
        source,
    };
    let f = File::open(path).map_err(io)?;
    let mut r = BufReader::with_capacity(1 << 16, f);
    let head = r.fill_buf().map_err(io)?;
    if head.starts_with(&[0x1f, 0x8b]) {
        Ok(Box::new(flate2::read::MultiGzDecoder::new(r)))
    } else {
        Ok(Box::new(r))
    }
}

/// Opens a log whose fields are separated by runs of blanks (spaces, tabs): each run becomes
/// one comma and as many spaces, so the byte offsets (and the lines errors name) are the
/// file's; blanks at the start or end of a line stay blanks, which the number parser allows.
pub(super) fn open_blank_separated(path: &Path) -> Result<Box<dyn Read + Send>, LogError> {
    Ok(Box::new(Blanks {
        inner: open(path)?,
        out: std::collections::VecDeque::new(),
        run: 0,
        in_line: false,
        buf: vec![0; 1 << 16],
    }))
}

/// The blank-run transform of [`open_blank_separated`].
struct Blanks<R> {
    inner: R,
    out: std::collections::VecDeque<u8>,
    /// Blanks held since the last field character of the line.
    run: usize,
    /// A field character has been seen on this line.
    in_line: bool,
    buf: Vec<u8>,
}

impl<R: Read> Read for Blanks<R> {
    fn read(&mut self, dst: &mut [u8]) -> std::io::Result<usize> {
        while self.out.is_empty() {
            let n = self.inner.read(&mut self.buf)?;
            if n == 0 {
                // The end: held blanks stay blanks.
                self.out.extend(std::iter::repeat_n(b' ', self.run));
                self.run = 0;
                break;
            }
            for &b in &self.buf[..n] {
                match b {
                    b' ' | b'\t' if self.in_line => self.run += 1,
                    b' ' | b'\t' => self.out.push_back(b' '),
                    b'\n' | b'\r' => {
                        self.out.extend(std::iter::repeat_n(b' ', self.run));
                        self.out.push_back(b);
                        self.run = 0;
                        self.in_line = false;
                    }
                    _ => {
                        if self.run > 0 {
                            self.out.push_back(b',');
                            self.out.extend(std::iter::repeat_n(b' ', self.run - 1));
                            self.run = 0;
                        }
                        self.out.push_back(b);
                        self.in_line = true;
                    }
                }
            }
        }
        let n = dst.len().min(self.out.len());
        for (d, b) in dst.iter_mut().zip(self.out.drain(..n)) {
            *d = b;
        }
        Ok(n)
    }
}

/// A cell's number as written, `None` for anything that is not a number (text, an empty
/// cell); `nan`, `inf` and an overflow such as `1e400` are numbers, non-finite ones (a logger's
/// way of saying a sample is bad, which the monitor rejects and bridges).
#[inline(always)]
pub(super) fn written_number(text: &[u8]) -> Option<f64> {
    match fast_float2::parse::<f64, _>(text) {
        Ok(v) => Some(v),
        Err(_) => {
            let trimmed = text.trim_ascii();
            if trimmed.len() == text.len() {
                return None;
            }
            fast_float2::parse::<f64, _>(trimmed).ok()
        }
    }
}

/// The 1-based line of the row the reader found when it started at byte `offset` of the
/// (decompressed) stream: the lines before `offset`, then the blank lines the reader skipped.
/// Only errors need a line, so the file is read again here rather than lines being counted on
/// every row; 0 if the file can no longer be read.
pub(super) fn line_at(path: &Path, offset: u64) -> u64 {
    let Ok(mut r) = open(path) else {
        return 0;
    };
    // In blocks, not byte by byte: an error near the end of a long log reads it all again.
    let mut buf = vec![0u8; 1 << 16];
    let (mut at, mut newlines) = (0u64, 0u64);
    loop {
        let n = match r.read(&mut buf) {
            Ok(0) => return newlines + 1,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(_) => return newlines + 1,
        };
        for &b in &buf[..n] {
            if at >= offset && b != b'\n' && b != b'\r' {
                return newlines + 1;
            }
            newlines += u64::from(b == b'\n');
            at += 1;
        }
    }
}

/// The longest line a text log may have, bytes: a row of 6 joints is about 200 bytes, and
/// a 1 MiB line is no log's (a gzip of zeros is one endless line).
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// The longest header a text log may have, bytes.
pub const MAX_HEADER_BYTES: usize = 64 << 10;

/// A text log's bytes with every line bounded: a read fails once a line (the first, the
/// header: [`MAX_HEADER_BYTES`]; any other: [`MAX_LINE_BYTES`]) has grown past its bound, so
/// no reader buffers more than that of one line.
pub(super) struct LineBound<R> {
    inner: R,
    /// Bytes of the line in progress so far.
    line: usize,
    /// Whether the line in progress is the first.
    first: bool,
}

impl<R> LineBound<R> {
    pub(super) fn new(inner: R) -> Self {
        Self {
            inner,
            line: 0,
            first: true,
        }
    }
}

/// Why [`LineBound`] stopped a read (in the `io::Error` it returns).
#[derive(Debug)]
pub(super) struct LineTooLong {
    /// The bound, bytes.
    pub(super) limit: usize,
    /// Whether it is the header's.
    pub(super) header: bool,
}

impl std::fmt::Display for LineTooLong {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} longer than {} KiB: no log's (a row of 6 joints is about 200 bytes)",
            if self.header { "a header" } else { "a line" },
            self.limit >> 10
        )
    }
}

impl std::error::Error for LineTooLong {}

impl<R: Read> Read for LineBound<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        let chunk = &buf[..n];
        if self.first {
            match chunk.iter().position(|&b| b == b'\n') {
                Some(p) => {
                    self.first = false;
                    self.line += p;
                }
                None => self.line += n,
            }
            if self.line > MAX_HEADER_BYTES {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    LineTooLong {
                        limit: MAX_HEADER_BYTES,
                        header: true,
                    },
                ));
            }
            if self.first {
                return Ok(n);
            }
        }
        // Lines inside one read are shorter than the read; the one left open at its end goes on.
        match chunk.iter().rposition(|&b| b == b'\n') {
            Some(p) => self.line = n - p - 1,
            None => self.line += n,
        }
        if self.line > MAX_LINE_BYTES {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                LineTooLong {
                    limit: MAX_LINE_BYTES,
                    header: false,
                },
            ));
        }
        Ok(n)
    }
}

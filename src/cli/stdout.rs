//! The commands' reports on standard output. `println!` panics when stdout goes away
//! (`tauwatch observe … | head` closes the pipe after ten lines); here a closed pipe quietly
//! ends the printing and the command carries on to write its output files, and any other
//! write error (a full disk behind a redirection) is reported once at exit, with code 2.

use std::io::Write;
use std::sync::Mutex;

enum State {
    Open,
    /// The reader went away: print nothing more.
    Closed,
    /// Writing failed otherwise: reported at exit.
    Failed(String),
}

static STATE: Mutex<State> = Mutex::new(State::Open);

/// Writes `args` (and a newline if `newline`) unless stdout has closed or failed.
pub fn write(args: std::fmt::Arguments, newline: bool) {
    let mut state = STATE.lock().unwrap_or_else(|p| p.into_inner());
    if !matches!(*state, State::Open) {
        return;
    }
    let mut out = std::io::stdout().lock();
    let written = out.write_fmt(args).and_then(|()| {
        if newline {
            out.write_all(b"\n")
        } else {
            Ok(())
        }
    });
    match written {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => *state = State::Closed,
        Err(e) => *state = State::Failed(format!("standard output: {e}")),
    }
}

/// Flushes stdout; then the write error other than a closed pipe, if there was one.
pub fn failure() -> Option<String> {
    let mut state = STATE.lock().unwrap_or_else(|p| p.into_inner());
    if matches!(*state, State::Open) {
        if let Err(e) = std::io::stdout().flush() {
            if e.kind() != std::io::ErrorKind::BrokenPipe {
                *state = State::Failed(format!("standard output: {e}"));
            }
        }
    }
    match &*state {
        State::Failed(e) => Some(e.clone()),
        _ => None,
    }
}

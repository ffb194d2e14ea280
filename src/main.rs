//! The `tauwatch` command-line program: a thin shell over the library's [`tauwatch::cli`]. It
//! parses the command line, dispatches to one module per subcommand, and reports an error
//! once, on one line naming the file, line and column, with exit code 2.
//!
//! Exit codes: 0 success; 2 bad input (a log, a settings file, a URDF, an argument); 3 a log
//! of which less than half was watched (see `tauwatch::cli::Completion`).

fn main() -> std::process::ExitCode {
    tauwatch::cli::main()
}

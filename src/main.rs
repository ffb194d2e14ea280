//! The `tauwatch` command-line program: the parser and one module per subcommand ([`cli`]),
//! each of which parses its flags, calls the library's operation and presents its result. It
//! reports an error once, on one line naming the file, line and column, with exit code 2.
//!
//! Exit codes: 0 success; 2 bad input (a log, a settings file, a URDF, an argument); 3 a log
//! of which less than half was watched (see `cli::Completion`).

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}

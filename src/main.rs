//! The `tauwatch` command-line program. Its subcommands (`simulate`, replay, calibration) arrive
//! with their issues; until then it prints what the project offers and how to run it.

const USAGE: &str = "\
tauwatch — sensorless collision detection and contact/collision distinction for robot arms
(Li, Ye, Wu 2019: convolution-filtering dynamic model, LPOB + BPOB observers)

usage: tauwatch [--help | --version]

No subcommands yet. The library crates are usable today:
  observer-core   transfer functions, discretization, filter banks, dynamics traits, observer
  filters         LowPass1, BandPass2, Butterworth filters declared with transfer_function!
  robots          SerialChain<T, N> arm models, URDF loading, built-in arms, friction models

Try:  cargo run --release --example paper_in_one_minute
";

fn main() {
    let arg = std::env::args().nth(1);
    match arg.as_deref() {
        None | Some("--help") | Some("-h") => print!("{USAGE}"),
        Some("--version") | Some("-V") => println!("tauwatch {}", env!("CARGO_PKG_VERSION")),
        Some(other) => {
            eprintln!("tauwatch: unknown argument `{other}`\n\n{USAGE}");
            std::process::exit(2);
        }
    }
}

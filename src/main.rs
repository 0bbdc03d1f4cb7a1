//! The `triax` command line: thin wrappers that parse, call the library and print.

mod cli;

fn main() -> std::process::ExitCode {
    cli::run()
}

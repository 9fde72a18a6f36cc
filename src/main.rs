//! The `domegen` command; it lives in the library (`src/cli/`), which parses flags into
//! validated library types, runs the library and maps errors to exit codes (2 = usage,
//! 1 = failure).

fn main() -> std::process::ExitCode {
    domegen::cli_main()
}

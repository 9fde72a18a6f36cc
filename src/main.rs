//! The `domegen` command: parses flags into validated library types, runs the
//! library, maps errors to exit codes (2 = usage, 1 = failure). No model code here.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    // Ctrl-C, SIGTERM and SIGHUP remove the run's temporary files and locks.
    if let Err(e) = domegen::export::interrupt::install() {
        eprintln!("warning: cannot handle signals ({e}); an interrupted run may leave temporary files for the next run to sweep");
    }
    let job = match cli::parse() {
        Ok(job) => job,
        Err(cli::Exit::Clap(e)) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
        Err(cli::Exit::Usage(msg)) => {
            eprintln!("error: {msg}");
            return ExitCode::from(2);
        }
    };
    match cli::run(&job) {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) if e.is_usage() => {
            eprintln!("error: {}", cli::describe(&e));
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("error: {}", cli::describe(&e));
            ExitCode::from(1)
        }
    }
}

//! `chimes` binary: parses the command line and prints any error as one line (no backtrace).
mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    restore_default_sigpipe();
    let cli = cli::Cli::parse();
    match cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // `{:#}` joins the context chain on one line: "reading x.hdr: x.hdr: line 3: ..."
            eprintln!("error: {e:#}");
            std::process::ExitCode::from(2)
        }
    }
}

/// Rust ignores SIGPIPE, so a closed pipe (`chimes bands hyspex | head -1`) turns the next `println!` into a
/// panic. Restore the default action so the process ends quietly, as Unix filters do.
#[cfg(unix)]
fn restore_default_sigpipe() {
    // SAFETY: called first thing in `main`, before any other thread exists; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

#[cfg(not(unix))]
fn restore_default_sigpipe() {}

//! Shared by the tests that run the `chimes` binary: one way to run it, read its output and check that a
//! failure is the one-line `error: …` message (exit code 2) naming what was wrong.
#![allow(dead_code)]
use std::path::Path;
use std::process::{Command, Output};

/// Run `chimes ARGS` in the test's working directory.
pub fn chimes(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_chimes"))
        .args(args)
        .output()
        .expect("run chimes")
}

/// Run `chimes ARGS` with `dir` as the working directory.
pub fn chimes_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_chimes"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run chimes")
}

/// Run `chimes ARGS` and require success, showing stderr otherwise.
pub fn chimes_ok(args: &[&str]) -> Output {
    let out = chimes(args);
    assert!(
        out.status.success(),
        "chimes {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Standard output followed by standard error, as text.
pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Assert a failed run with exit code 2 and one `error:` line on stderr containing every `needle`.
pub fn assert_error(out: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "expected failure, stderr: {err}");
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{err}"
    );
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "one-line error expected: {err}");
    assert!(lines[0].starts_with("error: "), "{err}");
    for n in needles {
        assert!(lines[0].contains(n), "missing {n:?} in: {err}");
    }
}

/// Write `text` to `dir/name` and return the path as a string.
pub fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write test input");
    p.display().to_string()
}

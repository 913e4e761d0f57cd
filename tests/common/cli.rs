//! Running the `bristle` binary from the tests.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The binary, as a command to configure.
pub(crate) fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bristle"))
}

/// Runs `bristle args…` in `dir`.
pub(crate) fn run_in(dir: &Path, args: &[&str]) -> Output {
    bin()
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run bristle")
}

/// A fresh, empty directory of this test process: `bristle-<tag>-<pid>-<name>`.
pub(crate) fn tmpdir(tag: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bristle-{tag}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// What the run printed on stderr.
pub(crate) fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `bristle args…` in `dir`: (whether it succeeded, its stderr).
pub(crate) fn outcome(dir: &Path, args: &[&str]) -> (bool, String) {
    let o = run_in(dir, args);
    (o.status.success(), stderr(&o))
}

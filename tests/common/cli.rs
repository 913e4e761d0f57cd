//! Running the `bristle` binary from the tests.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The binary, as a command to configure.
pub(crate) fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_bristle"));
    // Tests write only inside temporary directories: the GPU pipeline cache too.
    c.env("BRISTLE_CACHE_DIR", cache_dir());
    c
}

/// The GPU pipeline cache of the tests' runs (shared by the test processes: its files are
/// renamed into place whole).
pub(crate) fn cache_dir() -> PathBuf {
    std::env::temp_dir().join("bristle-tests-pipeline-cache")
}

/// Runs `bristle args…` in `dir`.
pub(crate) fn run_in(dir: &Path, args: &[&str]) -> Output {
    bin()
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run bristle")
}

/// A test's scratch directory: removed with everything in it when dropped, unless the test
/// is failing (a panic unwinding), when it stays to be looked at. Derefs to the directory
/// (or to the folder inside it that [`TestDir::into_sub`] names).
pub(crate) struct TestDir {
    root: PathBuf,
    path: PathBuf,
}

impl TestDir {
    /// The same scratch directory (still removed as a whole), dereferencing to `name` inside it.
    pub(crate) fn into_sub(mut self, name: &str) -> TestDir {
        self.path = self.root.join(name);
        self
    }
}

impl std::ops::Deref for TestDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for TestDir {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

impl Drop for TestDir {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.root);
        }
    }
}

/// A fresh, empty directory of this test process, `bristle-<tag>-<pid>-<name>` in the
/// system's temporary directory, removed when the test has passed.
pub(crate) fn tmpdir(tag: &str, name: &str) -> TestDir {
    let d = std::env::temp_dir().join(format!("bristle-{tag}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    TestDir {
        root: d.clone(),
        path: d,
    }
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

/// Starts a long surface run (400 × 400 points with spin, CPU) writing `out` in `dir`, waits
/// until it is under way (its staged output exists), sends it `signal` (`INT`, `TERM`, …)
/// and returns its exit code.
#[cfg(unix)]
pub(crate) fn interrupted_surface(dir: &Path, out: &str, signal: &str) -> Option<i32> {
    let mut child = bin()
        .current_dir(dir)
        .args([
            "surface",
            "--sx",
            "-0.3:0.3:400",
            "--sy",
            "-0.3:0.3:400",
            "--phi",
            "1.0",
            "--out",
            out,
            "--engine",
            "cpu",
            "--chunk",
            "2000",
            "--quiet",
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("run bristle");
    let t0 = std::time::Instant::now();
    while std::fs::read_dir(dir).map_or(0, |d| d.count()) == 0 && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let _ = Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status();
    child.wait().expect("wait for bristle").code()
}

/// A command line's words: `words("surface --sx 0:0.1:3")` (no quoting; a word with a
/// space or an empty word is written out instead).
pub(crate) fn words(line: &str) -> Vec<&str> {
    line.split_whitespace().collect()
}

//! Output that never destroys anything.
//!
//! A run's outputs (a CSV, its JSON sidecar, plots) form one [`OutputSet`]:
//!
//! * a **regular file** (or a path that does not exist yet) is written to a hidden temporary
//!   file in the directory of its *final* target — a symlink is followed, and the file it
//!   points at is the one replaced — and renamed into place only when the whole set commits;
//! * a **non-regular file** (a FIFO, a character device such as `/dev/null` or `/dev/stdout`)
//!   is written through, never replaced; `-` is standard output;
//! * an output that is the same file as an input or as another output of the set is refused
//!   before anything is written, naming both;
//! * a **plot directory** is staged as a hidden sibling directory and holds, after the commit,
//!   exactly the plots of the run that wrote it (plots of an earlier run that this one does
//!   not write are removed; other files are left alone);
//! * the commit takes an advisory lock on the directory of the first output, so that two runs
//!   on the same outputs end with one run's complete set, never a mix.
//!
//! Every temporary path lives in a process-wide registry until it is committed or removed,
//! so that a signal handler can remove them all ([`abort_staged`]) before the process exits.

use crate::error::{Error, Result};
pub use crate::number::{num, write_num};
use std::collections::HashSet;
use std::ffi::OsString;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// Temporary paths (files and staging directories) not yet committed or removed.
static STAGED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static COUNTER: AtomicU64 = AtomicU64::new(0);

fn staged() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    STAGED.lock().unwrap_or_else(|e| e.into_inner())
}

fn remove_path(p: &Path) {
    if p.is_dir() {
        let _ = std::fs::remove_dir_all(p);
    } else {
        let _ = std::fs::remove_file(p);
    }
}

/// Removes every temporary output path of this process and keeps the registry locked, so
/// that no commit can start afterwards: call it from a signal handler right before exiting.
pub fn abort_staged() {
    let g = staged();
    for p in g.iter() {
        remove_path(p);
    }
    // Hold the lock until the process exits: a commit in progress finished before we got it,
    // and none can start now.
    std::mem::forget(g);
}

/// Maps an I/O error while writing `path` into the library error.
pub fn io_err(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Standard output, locked, where it is open: refused with a message where the process was
/// started with it closed (`>&-`). The standard library discards writes to a closed standard
/// output and reports them done, so a run would say it wrote what went nowhere. Its write
/// errors (a full disk, a closed pipe) name standard output.
pub fn stdout() -> Result<StdoutSink> {
    check_stdout()?;
    Ok(StdoutSink(std::io::stdout().lock()))
}

/// Refuses a closed standard output ([`stdout`]) without taking it.
fn check_stdout() -> Result<()> {
    if stdout_is_open() {
        return Ok(());
    }
    Err(Error::Output(
        "standard output is closed: nothing written there could be kept (redirect it to a \
         file, or give --out FILE where the command has one)"
            .into(),
    ))
}

/// Whether the process was given a standard output. A closed one (`>&-`) is not seen as
/// closed: the standard library opens /dev/null in its place as the process starts (so that
/// no file opened later takes descriptor 1), read-write — where a shell's `> /dev/null`
/// opens it write-only. On Linux that is told from /proc; elsewhere every standard output
/// counts as open.
fn stdout_is_open() -> bool {
    #[cfg(target_os = "linux")]
    {
        let null = std::fs::read_link("/proc/self/fd/1").is_ok_and(|p| p == Path::new("/dev/null"));
        if null {
            let flags = std::fs::read_to_string("/proc/self/fdinfo/1")
                .ok()
                .and_then(|t| {
                    t.lines()
                        .find_map(|l| l.strip_prefix("flags:").map(|v| v.trim().to_owned()))
                })
                .and_then(|v| u32::from_str_radix(&v, 8).ok());
            // O_ACCMODE = 3, O_RDWR = 2.
            return !matches!(flags, Some(f) if f & 3 == 2);
        }
    }
    true
}

/// Lines handed to standard output through [`stdout`] so far (what an interrupted run has
/// written there: a signal cannot take it back).
static STDOUT_LINES: AtomicU64 = AtomicU64::new(0);

/// The lines written to standard output through [`stdout`] so far.
pub fn stdout_lines() -> u64 {
    STDOUT_LINES.load(Ordering::Relaxed)
}

/// Locked standard output whose errors say that they are standard output's ([`stdout`]).
pub struct StdoutSink(std::io::StdoutLock<'static>);

impl Write for StdoutSink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.0.write(buf).map_err(stdout_error)?;
        let lines = buf[..n].iter().filter(|&&b| b == b'\n').count() as u64;
        STDOUT_LINES.fetch_add(lines, Ordering::Relaxed);
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush().map_err(stdout_error)
    }
}

fn stdout_error(e: std::io::Error) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("cannot write to standard output: {e}"))
}

/// Removes the temporaries of `target` that a killed run left (SIGKILL, a power cut): the
/// hidden `.NAME.PID.N.tmp` files and plot stagings beside it, by bristle's own naming, whose
/// process no longer exists. Nothing else: not another name, not a live process's (another
/// run writing the same target now), not our own. Linux only, where /proc tells whether a
/// process lives; elsewhere they stay.
fn remove_stale_temporaries(target: &Path) {
    #[cfg(target_os = "linux")]
    {
        let Some(name) = target.file_name().and_then(|n| n.to_str()) else {
            return;
        };
        let dir = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        let prefix = format!(".{name}.");
        for e in entries.flatten() {
            let file = e.file_name();
            let Some(rest) = file.to_str().and_then(|f| f.strip_prefix(&prefix)) else {
                continue;
            };
            let Some(rest) = rest.strip_suffix(".tmp") else {
                continue;
            };
            let mut parts = rest.split('.');
            let (Some(pid), Some(n), None) = (parts.next(), parts.next(), parts.next()) else {
                continue;
            };
            let digits = |t: &str| !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit());
            if !(digits(pid) && digits(n)) || pid == std::process::id().to_string() {
                continue;
            }
            if Path::new("/proc").join(pid).exists() {
                continue;
            }
            let p = e.path();
            // A symlink is never followed: only bristle's own files and directories go.
            match std::fs::symlink_metadata(&p) {
                Ok(m) if m.is_file() => {
                    let _ = std::fs::remove_file(&p);
                }
                Ok(m) if m.is_dir() => {
                    let _ = std::fs::remove_dir_all(&p);
                }
                _ => {}
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = target;
}

/// The final file a path designates — symlinks followed (also a dangling one, whose
/// target is then created), relative links resolved against the link's directory — and
/// whether the path or any link on its way lies in /dev or /proc (standard streams, file
/// descriptors, devices: such an output is written through, never replaced).
fn resolve(path: &Path) -> Result<(PathBuf, bool)> {
    let in_system = |p: &Path| {
        let abs = if p.is_absolute() {
            p.to_path_buf()
        } else {
            std::env::current_dir().map_or_else(|_| p.to_path_buf(), |d| d.join(p))
        };
        abs.starts_with("/dev") || abs.starts_with("/proc")
    };
    let mut p = path.to_path_buf();
    let mut system = false;
    for _ in 0..40 {
        system |= in_system(&p);
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let t = std::fs::read_link(&p).map_err(io_err(path))?;
                p = match p.parent() {
                    Some(d) if t.is_relative() => d.join(t),
                    _ => t,
                };
            }
            _ => return Ok((p, system)),
        }
    }
    Err(Error::Output(format!(
        "`{}`: too many levels of symbolic links",
        path.display()
    )))
}

/// An absolute, normalized name for a path that may not exist: the canonical parent joined
/// with the file name.
fn identity_path(p: &Path) -> PathBuf {
    if let Ok(c) = std::fs::canonicalize(p) {
        return c;
    }
    let parent = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let parent = std::fs::canonicalize(parent).unwrap_or_else(|_| parent.to_path_buf());
    match p.file_name() {
        Some(n) => parent.join(n),
        None => parent,
    }
}

/// What identifies a file: device and inode where it exists (Unix), else its absolute path.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum FileId {
    #[cfg(unix)]
    Inode(u64, u64),
    Path(PathBuf),
}

fn file_id(p: &Path) -> FileId {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let Ok(m) = std::fs::metadata(p) {
            return FileId::Inode(m.dev(), m.ino());
        }
    }
    FileId::Path(identity_path(p))
}

fn is_char_device(p: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        std::fs::metadata(p).is_ok_and(|m| m.file_type().is_char_device())
    }
    #[cfg(not(unix))]
    {
        let _ = p;
        false
    }
}

/// How one output is written.
#[derive(Debug, Clone)]
enum Kind {
    /// To `tmp`, renamed onto `target` at the commit.
    Staged { target: PathBuf, tmp: PathBuf },
    /// Straight into a FIFO or device (opened by the path the user gave).
    Through,
    /// Standard output (`-`).
    Stdout,
}

/// One output of an [`OutputSet`]: a handle returned by [`OutputSet::file`].
#[derive(Debug, Clone)]
pub struct OutputFile {
    /// The path as the user gave it (for messages).
    pub path: PathBuf,
    kind: Kind,
}

impl OutputFile {
    /// Whether this output is a regular file (replaced atomically at the commit); `false` for
    /// standard output, FIFOs and devices, which are written through.
    pub fn is_regular(&self) -> bool {
        matches!(self.kind, Kind::Staged { .. })
    }
}

/// A staged plot directory.
#[derive(Debug, Clone)]
pub struct PlotDir {
    /// The directory as the user gave it.
    pub path: PathBuf,
    target: PathBuf,
    staging: PathBuf,
    written: Vec<String>,
}

/// The outputs of one run, committed together (see the module documentation).
#[derive(Debug)]
pub struct OutputSet {
    inputs: Vec<(PathBuf, FileId)>,
    outputs: Vec<(PathBuf, FileId)>,
    files: Vec<OutputFile>,
    dirs: Vec<PlotDir>,
    committed: bool,
}

impl OutputSet {
    /// A set whose outputs must differ from every file in `inputs` (parameter files, tables).
    pub fn new(inputs: &[&Path]) -> OutputSet {
        OutputSet {
            inputs: inputs
                .iter()
                .map(|p| (p.to_path_buf(), file_id(p)))
                .collect(),
            outputs: Vec::new(),
            files: Vec::new(),
            dirs: Vec::new(),
            committed: false,
        }
    }

    fn claim(&mut self, given: &Path, id: FileId, allow_repeat: bool) -> Result<()> {
        if let Some((p, _)) = self.inputs.iter().find(|(_, i)| *i == id) {
            return Err(Error::Output(format!(
                "output `{}` is the same file as the input `{}`: refusing to overwrite an input",
                given.display(),
                p.display()
            )));
        }
        if !allow_repeat {
            if let Some((p, _)) = self.outputs.iter().find(|(_, i)| *i == id) {
                return Err(Error::Output(format!(
                    "outputs `{}` and `{}` are the same file: give each output its own path",
                    p.display(),
                    given.display()
                )));
            }
        }
        self.outputs.push((given.to_path_buf(), id));
        Ok(())
    }

    /// Adds an output file; nothing is created yet. `-` is standard output.
    pub fn file(&mut self, path: &Path) -> Result<OutputFile> {
        if path.as_os_str() == "-" {
            check_stdout()?;
            return Ok(OutputFile {
                path: path.to_path_buf(),
                kind: Kind::Stdout,
            });
        }
        // What the path is, by the kernel's own resolution (`/dev/stdout` ->
        // `/proc/self/fd/1` -> `pipe:[…]` is not a path one could follow by hand), and the
        // file it designates, by following its links.
        let meta = std::fs::metadata(path).ok();
        if meta.as_ref().is_some_and(|m| m.is_dir()) {
            return Err(Error::Output(format!(
                "output `{}` is a directory: give a file name",
                path.display()
            )));
        }
        let (target, system) = resolve(path)?;
        // A FIFO, a device, or anything reached through /dev or /proc (`/dev/stdout`
        // redirected to a file is a regular file, but one the caller opened) is written
        // into, never replaced. The same character device twice (`/dev/null`) is harmless.
        let through = system || meta.as_ref().is_some_and(|m| !m.is_file());
        let kind = if through {
            self.claim(path, file_id(path), is_char_device(path))?;
            Kind::Through
        } else {
            self.claim(path, file_id(&target), false)?;
            remove_stale_temporaries(&target);
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let name = target
                .file_name()
                .map_or_else(|| "out".into(), |n| n.to_os_string());
            let mut tmp: OsString = ".".into();
            tmp.push(name);
            tmp.push(format!(".{}.{n}.tmp", std::process::id()));
            Kind::Staged {
                tmp: target.with_file_name(tmp),
                target,
            }
        };
        let f = OutputFile {
            path: path.to_path_buf(),
            kind,
        };
        self.files.push(f.clone());
        Ok(f)
    }

    /// Writes `f` through `body`: into its temporary file (committed later), or straight into
    /// the FIFO, device or standard output.
    pub fn write<F>(&mut self, f: &OutputFile, body: F) -> Result<()>
    where
        F: FnOnce(&mut dyn Write) -> Result<()>,
    {
        match &f.kind {
            Kind::Stdout => {
                // Streamed (a surface to a pipe can be larger than memory).
                let mut w = std::io::BufWriter::new(stdout()?);
                body(&mut w)?;
                w.flush().map_err(|e| Error::Output(e.to_string()))
            }
            _ => self.write_send(f, |w| body(w)),
        }
    }

    /// [`OutputSet::write`] for writers that need a `Send` sink (the Parquet writer): a
    /// file as there; standard output through a buffer written when `body` is done.
    pub fn write_send<F>(&mut self, f: &OutputFile, body: F) -> Result<()>
    where
        F: FnOnce(&mut (dyn Write + Send)) -> Result<()>,
    {
        let io = io_err(&f.path);
        match &f.kind {
            Kind::Stdout => {
                let mut buf: Vec<u8> = Vec::new();
                body(&mut buf)?;
                let mut out = stdout()?;
                let put = |e: std::io::Error| Error::Output(e.to_string());
                out.write_all(&buf).map_err(put)?;
                out.flush().map_err(put)
            }
            Kind::Through => {
                let file = OpenOptions::new().write(true).open(&f.path).map_err(&io)?;
                let mut w = std::io::BufWriter::new(file);
                body(&mut w)?;
                w.flush().map_err(io)
            }
            Kind::Staged { tmp, .. } => {
                staged().push(tmp.clone());
                let file = File::create(tmp).map_err(&io)?;
                let mut w = std::io::BufWriter::new(file);
                let res = body(&mut w).and_then(|()| w.flush().map_err(&io));
                drop(w);
                res
            }
        }
    }

    /// Writes `f` with the bytes `data`.
    pub fn write_bytes(&mut self, f: &OutputFile, data: &[u8]) -> Result<()> {
        let p = f.path.clone();
        self.write(f, |w| w.write_all(data).map_err(io_err(&p)))
    }

    /// Adds a plot directory; its plots are staged in a hidden sibling directory.
    pub fn plot_dir(&mut self, path: &Path) -> Result<usize> {
        let (target, _) = resolve(path)?;
        if target.exists() && !target.is_dir() {
            return Err(Error::Output(format!(
                "plot directory `{}` exists and is not a directory",
                path.display()
            )));
        }
        self.claim(path, file_id(&target), false)?;
        remove_stale_temporaries(&target);
        let name = target
            .file_name()
            .map_or_else(|| "plots".into(), |n| n.to_os_string());
        let mut s: OsString = ".".into();
        s.push(name);
        s.push(format!(
            ".{}.{}.tmp",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let staging = target.with_file_name(s);
        if let Some(parent) = staging.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| {
                Error::Output(format!(
                    "cannot create the plot directory `{}`: {e}",
                    path.display()
                ))
            })?;
        }
        staged().push(staging.clone());
        // Errors name the user's directory, not the hidden staging beside it.
        std::fs::create_dir(&staging).map_err(io_err(path))?;
        self.dirs.push(PlotDir {
            path: path.to_path_buf(),
            target,
            staging,
            written: Vec::new(),
        });
        Ok(self.dirs.len() - 1)
    }

    /// Writes one plot `name` into plot directory `dir` (an index from [`OutputSet::plot_dir`]).
    pub fn write_plot(&mut self, dir: usize, name: &str, data: &[u8]) -> Result<()> {
        let d = &self.dirs[dir];
        let final_path = d.target.join(name);
        // A plot must not be an input either (`--plots .` beside `--params fig.svg`).
        let id = file_id(&final_path);
        if let Some((p, _)) = self.inputs.iter().find(|(_, i)| *i == id) {
            return Err(Error::Output(format!(
                "plot `{}` is the same file as the input `{}`",
                final_path.display(),
                p.display()
            )));
        }
        let p = d.staging.join(name);
        // A full disk names the user's plot, not its staging temporary.
        std::fs::write(&p, data).map_err(io_err(&d.path.join(name)))?;
        self.dirs[dir].written.push(name.to_string());
        Ok(())
    }

    /// Names of the plots written so far into plot directory `dir`.
    pub fn plots_written(&self, dir: usize) -> &[String] {
        &self.dirs[dir].written
    }

    /// Moves every staged output into place under the lock; `stale` are file names an
    /// earlier run may have left in a plot directory (removed unless this run wrote them).
    pub fn commit(mut self, stale: &[&str]) -> Result<()> {
        let lock_dir = self
            .files
            .iter()
            .find_map(|f| match &f.kind {
                Kind::Staged { target, .. } => Some(identity_path(target)),
                _ => None,
            })
            .or_else(|| self.dirs.first().map(|d| identity_path(&d.target)))
            .and_then(|p| p.parent().map(Path::to_path_buf));
        let guard = staged();
        // An advisory lock on the directory of the first output serializes the commits of
        // concurrent runs writing there.
        let lock = lock_dir.and_then(|d| File::open(d).ok());
        if let Some(l) = &lock {
            let _ = l.lock();
        }
        let res = self.move_into_place(stale);
        if let Some(l) = &lock {
            let _ = l.unlock();
        }
        drop(guard);
        if res.is_ok() {
            self.committed = true;
        }
        res
    }

    fn move_into_place(&self, stale: &[&str]) -> Result<()> {
        for f in &self.files {
            if let Kind::Staged { target, tmp } = &f.kind {
                if tmp.exists() {
                    std::fs::rename(tmp, target).map_err(io_err(&f.path))?;
                }
            }
        }
        for d in &self.dirs {
            if !d.target.exists() {
                std::fs::rename(&d.staging, &d.target).map_err(io_err(&d.path))?;
                continue;
            }
            let mine: HashSet<&str> = d.written.iter().map(String::as_str).collect();
            for s in stale.iter().filter(|s| !mine.contains(**s)) {
                let p = d.target.join(s);
                if p.is_file() {
                    std::fs::remove_file(&p).map_err(io_err(&p))?;
                }
            }
            for n in &d.written {
                std::fs::rename(d.staging.join(n), d.target.join(n)).map_err(io_err(&d.path))?;
            }
            let _ = std::fs::remove_dir(&d.staging);
        }
        Ok(())
    }
}

impl Drop for OutputSet {
    /// An uncommitted set removes its temporary files and staging directories.
    fn drop(&mut self) {
        let mut g = staged();
        for f in &self.files {
            if let Kind::Staged { tmp, .. } = &f.kind {
                if !self.committed {
                    let _ = std::fs::remove_file(tmp);
                }
                g.retain(|q| q != tmp);
            }
        }
        for d in &self.dirs {
            if !self.committed || d.staging.exists() {
                let _ = std::fs::remove_dir_all(&d.staging);
            }
            g.retain(|q| q != &d.staging);
        }
    }
}

/// The FNV-1a 64-bit hash's starting value.
pub const FNV1A_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// FNV-1a 64 of `bytes` continued from `h` (start at [`FNV1A_OFFSET`]): a checksum that is
/// the same on every build and machine (a shard's rows in its sidecar, a kernel's source in
/// the pipeline cache's file name).
pub fn fnv1a(h: u64, bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(h, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmpdir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("bristle-out-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn an_uncommitted_set_leaves_nothing() {
        let d = tmpdir("drop");
        {
            let mut s = OutputSet::new(&[]);
            let f = s.file(&d.join("a.csv")).unwrap();
            s.write_bytes(&f, b"x").unwrap();
            let pd = s.plot_dir(&d.join("plots")).unwrap();
            s.write_plot(pd, "p.svg", b"<svg/>").unwrap();
        }
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn same_output_twice_is_refused() {
        let d = tmpdir("twice");
        let mut s = OutputSet::new(&[]);
        s.file(&d.join("a.csv")).unwrap();
        let e = s.file(&d.join("./a.csv")).unwrap_err().to_string();
        assert!(e.contains("same file"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }
}

//! Compiled pipelines kept on disk between runs (wgpu's pipeline cache: Vulkan only), and the
//! one-line notice before a software adapter compiles a kernel.
//!
//! Both are process settings the library leaves off: an embedding program opts in with
//! [`set_pipeline_cache`] and [`set_compile_notice`]; the command line and the Python module
//! turn both on (the cache in [`default_cache_dir`]).
//!
//! One file a kernel and adapter: `<dir>/<adapter key>_<kernel>_<source hash>.bin`, written
//! through a hidden temporary and renamed over (never half a file); a newer kernel source
//! replaces the file of the older one, so the directory holds at most one file per kernel
//! and adapter. A file that cannot be read or that the driver does not recognise is only a
//! miss (wgpu falls back to an empty cache); a cache that cannot be written is told once
//! through the notice and the run goes on.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Where compiled pipelines are kept, and who is told before a software adapter compiles.
struct Settings {
    dir: Option<PathBuf>,
    notice: Option<fn(&str)>,
    /// Whether a failed cache write was already told (once a process).
    write_failure_told: bool,
}

static SETTINGS: Mutex<Settings> = Mutex::new(Settings {
    dir: None,
    notice: None,
    write_failure_told: false,
});

fn settings() -> std::sync::MutexGuard<'static, Settings> {
    SETTINGS.lock().unwrap_or_else(|e| e.into_inner())
}

/// Keeps compiled pipelines in `dir` (created when first written), or nowhere (`None`, the
/// library's default). Takes effect for the pipelines built afterwards.
pub fn set_pipeline_cache(dir: Option<PathBuf>) {
    settings().dir = dir;
}

/// The directory [`set_pipeline_cache`] was given.
pub fn pipeline_cache_dir() -> Option<PathBuf> {
    settings().dir.clone()
}

/// Calls `notice` with a one-line message before a software adapter compiles a kernel that
/// takes seconds, and when the pipeline cache cannot be written (`None`: silent, the
/// library's default).
pub fn set_compile_notice(notice: Option<fn(&str)>) {
    settings().notice = notice;
}

/// The cache directory of the command line and the Python module: `BRISTLE_CACHE_DIR` (set
/// but empty: no cache), else `$XDG_CACHE_HOME/bristle/pipelines`, else
/// `$HOME/.cache/bristle/pipelines`; `None` when none of them is set.
pub fn default_cache_dir() -> Option<PathBuf> {
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty());
    if let Some(v) = std::env::var_os("BRISTLE_CACHE_DIR") {
        return (!v.is_empty()).then(|| PathBuf::from(v));
    }
    let base = var("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| var("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
    Some(base.join("bristle").join("pipelines"))
}

/// Seconds a kernel took to compile on llvmpipe (Mesa 22.3, LLVM 15, 2 cores of a Xeon at
/// 2.2 GHz; `bristle solve --engine gpu`, `bristle transient --model general --engine gpu`),
/// for the notice: (kernel label, f64) → seconds. Kernels under a second are not told.
const SOFTWARE_COMPILE_S: [(&str, bool, f64); 4] = [
    ("steady", false, 9.0),
    ("steady", true, 25.0),
    ("general", false, 2.5),
    ("general", true, 10.0),
];

/// Tells (through the notice) that `kernel` is about to be compiled on the software adapter
/// `adapter`, with how long it took on the development machine.
pub(crate) fn tell_software_compile(adapter: &str, kernel: &str, f64: bool) {
    let Some(notice) = settings().notice else {
        return;
    };
    let Some(&(_, _, s)) = SOFTWARE_COMPILE_S
        .iter()
        .find(|(k, p, _)| *k == kernel && *p == f64)
    else {
        return;
    };
    let prec = if f64 { "f64" } else { "f32" };
    notice(&format!(
        "compiling the {kernel} kernel ({prec}) for {adapter}, a software adapter: about {s:.0} s \
         on 2 cores, once a run (a hardware GPU takes well under a second)"
    ));
}

/// FNV-1a of the kernel source (stable across builds: the file name must not change with
/// the compiler).
fn source_hash(source: &str) -> u64 {
    crate::io::output::fnv1a(crate::io::output::FNV1A_OFFSET, source.as_bytes())
}

/// One kernel's pipeline cache: the driver's cache object, seeded from its file, and the
/// file it is saved to.
pub(crate) struct DiskCache {
    pub(crate) cache: wgpu::PipelineCache,
    path: PathBuf,
    loaded: Option<Vec<u8>>,
}

impl DiskCache {
    /// The cache of `kernel` (compiled from `source`) on `device`, seeded from its file;
    /// `None` without a cache directory, on a backend without pipeline caches, or where the
    /// device was opened without `PIPELINE_CACHE`.
    pub(crate) fn open(
        device: &wgpu::Device,
        info: &wgpu::AdapterInfo,
        kernel: &str,
        f64: bool,
        source: &str,
    ) -> Option<DiskCache> {
        let dir = pipeline_cache_dir()?;
        if !device.features().contains(wgpu::Features::PIPELINE_CACHE) {
            return None;
        }
        let key = wgpu::util::pipeline_cache_key(info)?;
        let prec = if f64 { "f64" } else { "f32" };
        let path = dir.join(format!(
            "{key}_{kernel}_{prec}_{:016x}.bin",
            source_hash(source)
        ));
        let loaded = std::fs::read(&path).ok();
        // SAFETY: the data is only ever what `PipelineCache::get_data` returned for this
        // adapter key (files bristle wrote under it); wgpu checks its header (driver,
        // device, version) and, with `fallback`, starts an empty cache on a mismatch.
        let cache = unsafe {
            device.create_pipeline_cache(&wgpu::PipelineCacheDescriptor {
                label: Some(kernel),
                data: loaded.as_deref(),
                fallback: true,
            })
        };
        Some(DiskCache {
            cache,
            path,
            loaded,
        })
    }

    /// Saves the cache when the driver's data changed since it was read: a hidden
    /// temporary renamed over the file; older sources' files of the same kernel removed.
    pub(crate) fn save(&self) {
        let Some(data) = self.cache.get_data() else {
            return;
        };
        if self.loaded.as_deref() == Some(&data[..]) {
            return;
        }
        if let Err(e) = write_atomically(&self.path, &data) {
            let mut s = settings();
            if let (Some(notice), false) = (s.notice, s.write_failure_told) {
                s.write_failure_told = true;
                drop(s);
                notice(&format!(
                    "pipeline cache not saved to {} ({e}); the next run compiles again (set \
                     BRISTLE_CACHE_DIR to a writable directory, or to nothing for no cache)",
                    self.path.display()
                ));
            }
            return;
        }
        remove_older_sources(&self.path);
    }
}

fn write_atomically(path: &Path, data: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let res = std::fs::write(&tmp, data).and_then(|()| std::fs::rename(&tmp, path));
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res
}

/// Removes the files of the same adapter, kernel and precision compiled from another source
/// (`<key>_<kernel>_<prec>_<hash>.bin` with another hash): a new version of bristle does not
/// leave its old caches behind.
fn remove_older_sources(path: &Path) {
    let (Some(dir), Some(name)) = (path.parent(), path.file_name().and_then(|n| n.to_str())) else {
        return;
    };
    let Some(stem) = name.strip_suffix(".bin").and_then(|n| n.rsplit_once('_')) else {
        return;
    };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let other = e.file_name();
        let Some(other) = other.to_str() else {
            continue;
        };
        let same_kernel = other
            .strip_suffix(".bin")
            .and_then(|n| n.rsplit_once('_'))
            .is_some_and(|(prefix, hash)| {
                prefix == stem.0 && hash.len() == 16 && hash.bytes().all(|b| b.is_ascii_hexdigit())
            });
        if same_kernel && other != name && e.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn older_sources_of_the_same_kernel_are_removed_and_nothing_else() {
        let d = std::env::temp_dir().join(format!("bristle-cache-unit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let names = [
            "k_steady_f64_0123456789abcdef.bin",
            "k_steady_f64_fedcba9876543210.bin",
            "k_steady_f32_0123456789abcdef.bin",
            "k_general_f64_0123456789abcdef.bin",
            "k_steady_f64_notahash.bin",
            "notes.txt",
        ];
        for n in names {
            std::fs::write(d.join(n), b"x").unwrap();
        }
        let new = d.join("k_steady_f64_1111111111111111.bin");
        write_atomically(&new, b"data").unwrap();
        remove_older_sources(&new);
        let mut left: Vec<String> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        left.sort();
        assert_eq!(
            left,
            [
                "k_general_f64_0123456789abcdef.bin",
                "k_steady_f32_0123456789abcdef.bin",
                "k_steady_f64_1111111111111111.bin",
                "k_steady_f64_notahash.bin",
                "notes.txt"
            ]
        );
        assert_eq!(std::fs::read(&new).unwrap(), b"data");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn the_hash_is_fnv1a() {
        // The published FNV-1a 64 test vectors.
        assert_eq!(source_hash(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(source_hash("a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(source_hash("foobar"), 0x8594_4171_f739_67e8);
    }
}

//! `bristle._bristle`: the native half of the Python package `bristle` (python/bristle/ holds
//! the other half: broadcasting, docstrings, Dask). Every number comes from the Rust library,
//! through the same calls as the command line; every error is the library's message, raised
//! as `ValueError` (`OSError` for a file that cannot be read). The solving calls release the
//! GIL.
//!
//! SI units everywhere: m, N, Pa, N/m³, N·m; slips dimensionless, φ in 1/m. Forces and moments
//! are those the road applies to the tire (F_x > 0 driving, σx > 0 braking).

use bristle::engine::{self, EngineChoice, Precision, Solver};
use bristle::model::{Shape, Tire as RsTire};
use bristle::options::SolveOptions;
use bristle::slip::Slip;
use bristle::steady::{Discretization, SteadyResult, STEADY_COLUMNS};
use bristle::surface::{row_values, Grid, Range, XAxis, YAxis, ZAxis};
use bristle::transient::{self as tr, Input, Model};
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::sync::atomic::AtomicBool;
use std::sync::Mutex;

/// The library's error as a Python exception: its message and the chain of its causes.
fn py_err(e: bristle::Error) -> PyErr {
    let mut msg = match e.option() {
        Some(o) => format!("`{}`: {e}", o.keyword()),
        None => e.to_string(),
    };
    let mut src = std::error::Error::source(&e);
    while let Some(s) = src {
        msg.push_str(": ");
        msg.push_str(&s.to_string());
        src = s.source();
    }
    match e {
        bristle::Error::Io { .. } => PyOSError::new_err(msg),
        bristle::Error::Interrupted => {
            pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted: no result")
        }
        _ => PyValueError::new_err(msg),
    }
}

/// Whether Ctrl-C (or another signal Python handles) arrived: checked between the chunks of
/// a long native call (the GIL taken back for the check), so that KeyboardInterrupt comes
/// within a chunk's time instead of when the call returns.
fn interrupted() -> bristle::Result<()> {
    Python::attach(|py| py.check_signals()).map_err(|_| bristle::Error::Interrupted)
}

/// Refuses a request whose results would not fit in memory with MemoryError (before any of
/// it is allocated) where the allocator says so (an address-space limit): `bytes` of output.
fn reserve(bytes: usize, what: &str) -> PyResult<()> {
    let mut probe: Vec<u8> = Vec::new();
    probe.try_reserve_exact(bytes).map_err(|_| {
        pyo3::exceptions::PyMemoryError::new_err(format!(
            "{what}: its results need about {:.1} GB, which cannot be allocated",
            bytes as f64 / 1e9
        ))
    })
}

fn value_err(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

// ---------------------------------------------------------------------------------------
// The tire.
// ---------------------------------------------------------------------------------------

/// Keyword arguments of `Tire(...)`: (keyword, section of the parameter file, key).
const TIRE_KEYS: [(&str, &str, &str); 20] = [
    ("shape", "patch", "shape"),
    ("a", "patch", "a"),
    ("b", "patch", "b"),
    ("n", "patch", "n"),
    ("p0", "pressure", "p0"),
    ("fz", "pressure", "fz"),
    ("mu0", "friction", "mu0"),
    ("chi", "friction", "chi"),
    ("k", "tread", "k"),
    ("kx", "tread", "kx"),
    ("ky", "tread", "ky"),
    ("wx", "carcass", "wx"),
    ("wy", "carcass", "wy"),
    ("rr", "wheel", "rr"),
    ("eps_r", "wheel", "eps_r"),
    ("c_r", "wheel", "c_r"),
    ("na", "load", "na"),
    ("nb", "load", "nb"),
    ("p_mu", "load", "p_mu"),
    ("cz", "load", "cz"),
];

/// Keys a keyword replaces in the file: `k` replaces `kx`/`ky` and back, `p0` replaces `fz`
/// and back, `shape` drops an `n` that only a superellipse takes.
fn replaced_by(key: &str) -> &'static [&'static str] {
    match key {
        "k" => &["kx", "ky"],
        "kx" | "ky" => &["k"],
        "p0" => &["fz"],
        "fz" => &["p0"],
        "shape" => &["n"],
        _ => &[],
    }
}

/// A scalar of the parameter file as TOML text (floats in their shortest round-trip form,
/// which TOML reads back to the same bits).
fn toml_scalar(v: &toml::Value) -> Option<String> {
    Some(match v {
        toml::Value::Float(f) => fmt_float(*f),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::String(s) if s.chars().all(|c| c.is_ascii_alphanumeric() || c == '-') => {
            format!("\"{s}\"")
        }
        _ => return None,
    })
}

fn fmt_float(f: f64) -> String {
    if f.is_finite() {
        // `{:?}` is the shortest representation that reads back to the same f64, and always
        // a TOML float (`1.0`, `3e-7`).
        format!("{f:?}")
    } else if f.is_nan() {
        "nan".into()
    } else if f > 0.0 {
        "inf".into()
    } else {
        "-inf".into()
    }
}

/// A brush-model tire (sect. 11.2), validated: the parameter file's keys as keyword
/// arguments (`Tire(mu0=0.8, shape="ellipse")`), or a parameter file (`Tire("tire.toml")`)
/// with keywords overriding its keys. The data set (11.52) where nothing is given.
#[pyclass(module = "bristle._bristle", name = "Tire", frozen, eq)]
#[derive(Clone, PartialEq)]
struct Tire {
    inner: RsTire,
}

#[pymethods]
impl Tire {
    #[new]
    #[pyo3(signature = (params = None, **kwargs))]
    fn new(
        params: Option<std::path::PathBuf>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Tire> {
        let (origin, mut table) = match &params {
            Some(path) => {
                // The file alone first: its errors read as the command line's.
                let text = std::fs::read_to_string(path).map_err(|source| {
                    py_err(bristle::Error::Io {
                        path: path.clone(),
                        source,
                    })
                })?;
                let origin = path.display().to_string();
                RsTire::from_toml_str(&text, &origin).map_err(py_err)?;
                let t: toml::Table = toml::from_str(&text)
                    .map_err(|e| value_err(format!("parameter file `{}`: {e}", path.display())))?;
                (origin, t)
            }
            None => ("<keyword arguments>".to_string(), toml::Table::new()),
        };
        if let Some(kw) = kwargs {
            for (k, v) in kw.iter() {
                let key: String = k.extract()?;
                let Some(&(_, section, name)) = TIRE_KEYS.iter().find(|(kw, _, _)| *kw == key)
                else {
                    let allowed: Vec<&str> = TIRE_KEYS.iter().map(|k| k.0).collect();
                    return Err(value_err(format!(
                        "unknown tire parameter `{key}`: allowed {}",
                        allowed.join(", ")
                    )));
                };
                let value = if name == "shape" {
                    toml::Value::String(v.extract::<String>().map_err(|_| {
                        value_err(format!(
                            "tire parameter `shape` must be a string: \"rectangle\", \"ellipse\" or \"superellipse\", not {}",
                            v.repr().map_or("?".into(), |r| r.to_string())
                        ))
                    })?)
                } else {
                    toml::Value::Float(v.extract::<f64>().map_err(|_| {
                        value_err(format!(
                            "tire parameter `{key}` must be a number, not {}",
                            v.repr().map_or("?".into(), |r| r.to_string())
                        ))
                    })?)
                };
                let sec = table
                    .entry(section)
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                if let toml::Value::Table(sec) = sec {
                    for r in replaced_by(name) {
                        if !kw.contains(*r)? {
                            sec.remove(*r);
                        }
                    }
                    sec.insert(name.to_string(), value);
                }
            }
        }
        let mut text = String::new();
        for (section, body) in &table {
            let toml::Value::Table(body) = body else {
                return Err(value_err(format!(
                    "parameter file `{origin}`: `{section}` is not a section"
                )));
            };
            text.push_str(&format!("[{section}]\n"));
            for (k, v) in body {
                let s = toml_scalar(v).ok_or_else(|| {
                    value_err(format!(
                        "parameter `{section}.{k}`: not a number or a shape name"
                    ))
                })?;
                text.push_str(&format!("{k} = {s}\n"));
            }
        }
        let inner = RsTire::from_toml_str(&text, &origin).map_err(py_err)?;
        Ok(Tire { inner })
    }

    /// The parameters as keyword arguments of `Tire(...)` (p0 and kx, ky always; the exact
    /// floats: `Tire(**t.params()) == t`).
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = &self.inner;
        let d = PyDict::new(py);
        let shape = match t.shape {
            Shape::Rectangle => "rectangle",
            Shape::Ellipse => "ellipse",
            Shape::Superellipse { n } => {
                d.set_item("n", n)?;
                "superellipse"
            }
        };
        d.set_item("shape", shape)?;
        for (k, v) in [
            ("a", t.a),
            ("b", t.b),
            ("p0", t.p0),
            ("mu0", t.mu0),
            ("chi", t.chi),
            ("kx", t.kx),
            ("ky", t.ky),
            ("wx", t.wx),
            ("wy", t.wy),
            ("rr", t.rr),
            ("eps_r", t.eps_r),
            ("c_r", t.c_r),
        ] {
            d.set_item(k, v)?;
        }
        if let Some(l) = &t.load {
            d.set_item("na", l.na)?;
            d.set_item("nb", l.nb)?;
            d.set_item("p_mu", l.p_mu)?;
            if let Some(cz) = l.cz {
                d.set_item("cz", cz)?;
            }
        }
        Ok(d)
    }

    /// The tire as a parameter file (TOML; `Tire(path)` reads it back to the same tire).
    fn to_toml(&self) -> String {
        let t = &self.inner;
        let (shape, n) = match t.shape {
            Shape::Rectangle => ("rectangle", None),
            Shape::Ellipse => ("ellipse", None),
            Shape::Superellipse { n } => ("superellipse", Some(n)),
        };
        let f = fmt_float;
        let mut s = format!(
            "[patch]\nshape = \"{shape}\"\na = {}\nb = {}\n",
            f(t.a),
            f(t.b)
        );
        if let Some(n) = n {
            s.push_str(&format!("n = {}\n", f(n)));
        }
        s.push_str(&format!(
            "\n[pressure]\np0 = {}\n\n[friction]\nmu0 = {}\nchi = {}\n\n[tread]\nkx = {}\nky = {}\n\n\
             [carcass]\nwx = {}\nwy = {}\n\n[wheel]\nrr = {}\neps_r = {}\nc_r = {}\n",
            f(t.p0),
            f(t.mu0),
            f(t.chi),
            f(t.kx),
            f(t.ky),
            f(t.wx),
            f(t.wy),
            f(t.rr),
            f(t.eps_r),
            f(t.c_r)
        ));
        if let Some(l) = &t.load {
            s.push_str(&format!(
                "\n[load]\nna = {}\nnb = {}\np_mu = {}\n",
                f(l.na),
                f(l.nb),
                f(l.p_mu)
            ));
            if let Some(cz) = l.cz {
                s.push_str(&format!("cz = {}\n", f(cz)));
            }
        }
        s
    }

    /// Vertical load F_z = (2/3) p0 · area, N ((11.4), (11.6), (11.9)).
    #[getter]
    fn fz(&self) -> f64 {
        self.inner.fz()
    }

    /// The tire at vertical load `fz` (N) by its load model (`[load]`, beyond the chapter):
    /// half-length and half-width by their power laws, p0 from the load (11.6)/(11.9), μ by
    /// the friction's load degression. At the tire's own load, the tire itself.
    fn at_load(&self, fz: f64) -> PyResult<Tire> {
        let inner = self.inner.at_load(fz).map_err(py_err)?;
        Ok(Tire { inner })
    }

    /// Kinetic friction coefficient μ1 = μ0 / (1 + χ) (11.19).
    #[getter]
    fn mu1(&self) -> f64 {
        self.inner.mu1()
    }

    fn __repr__(&self) -> String {
        let t = &self.inner;
        let load = t.load.map_or(String::new(), |l| {
            format!(
                ", na={:?}, nb={:?}, p_mu={:?}{}",
                l.na,
                l.nb,
                l.p_mu,
                l.cz.map_or(String::new(), |c| format!(", cz={c:?}"))
            )
        });
        format!(
            "Tire(shape={:?}, a={:?}, b={:?}, p0={:?}, mu0={:?}, chi={:?}, kx={:?}, ky={:?}, wx={:?}, wy={:?}, rr={:?}, eps_r={:?}, c_r={:?}{load})",
            t.shape.name(),
            t.a,
            t.b,
            t.p0,
            t.mu0,
            t.chi,
            t.kx,
            t.ky,
            t.wx,
            t.wy,
            t.rr,
            t.eps_r,
            t.c_r
        )
    }
}

// ---------------------------------------------------------------------------------------
// Options: the engine and the discretization (the command line's common options).
// ---------------------------------------------------------------------------------------

/// The options every solving call takes (the keywords of the Python functions): the
/// library's [`SolveOptions`] and the steady discretization they give.
struct Options {
    disc: Discretization,
    solve: SolveOptions,
}

fn opt<'py>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
    Ok(d.get_item(key)?.filter(|v| !v.is_none()))
}

fn opt_usize(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Option<usize>> {
    match opt(d, key)? {
        None => Ok(None),
        Some(v) => {
            let i: i64 = v
                .extract()
                .map_err(|_| value_err(format!("`{key}` must be an integer")))?;
            usize::try_from(i)
                .map(Some)
                .map_err(|_| value_err(format!("`{key}` = {i}: allowed a positive integer")))
        }
    }
}

fn opt_f64(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Option<f64>> {
    match opt(d, key)? {
        None => Ok(None),
        Some(v) => v
            .extract::<f64>()
            .map(Some)
            .map_err(|_| value_err(format!("`{key}` must be a number"))),
    }
}

fn opt_str(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Option<String>> {
    match opt(d, key)? {
        None => Ok(None),
        Some(v) => v
            .extract::<String>()
            .map(Some)
            .map_err(|_| value_err(format!("`{key}` must be a string"))),
    }
}

const OPTION_KEYS: [&str; 8] = [
    "engine",
    "gpu_precision",
    "panels",
    "nodes",
    "steps",
    "tol",
    "estimate",
    "sliding_model",
];

impl Options {
    fn parse(d: &Bound<'_, PyDict>) -> PyResult<Options> {
        for k in d.keys() {
            let k: String = k.extract()?;
            if !OPTION_KEYS.contains(&k.as_str()) {
                return Err(value_err(format!(
                    "unknown option `{k}`: allowed {}",
                    OPTION_KEYS.join(", ")
                )));
            }
        }
        let named = |key: &str, default: &str| -> PyResult<String> {
            Ok(opt_str(d, key)?.unwrap_or_else(|| default.into()))
        };
        let estimate = match opt(d, "estimate")? {
            None => true,
            Some(v) => v
                .extract::<bool>()
                .map_err(|_| value_err("`estimate` must be True or False"))?,
        };
        let solve = SolveOptions {
            engine: named("engine", "auto")?.parse().map_err(py_err)?,
            precision: named("gpu_precision", "f32")?.parse().map_err(py_err)?,
            panels: opt_usize(d, "panels")?,
            nodes: opt_usize(d, "nodes")?,
            steps: opt_usize(d, "steps")?,
            tol: opt_f64(d, "tol")?,
            estimate,
            sliding_model: named("sliding_model", "exact")?.parse().map_err(py_err)?,
        };
        Ok(Options {
            disc: solve.discretization().map_err(py_err)?,
            solve,
        })
    }
}

/// The steady engines opened so far, one per (choice, precision): opening a GPU adapter
/// costs up to a second, so every call after the first reuses it.
type Engines = Vec<(EngineChoice, Precision, Box<dyn Solver>, Option<String>)>;
static ENGINES: Mutex<Engines> = Mutex::new(Vec::new());

/// Runs `f` on the steady engine of `o` (opened on first use).
fn with_engine<T>(
    o: &Options,
    f: impl FnOnce(&mut dyn Solver) -> bristle::Result<T>,
) -> bristle::Result<T> {
    with_engine_noted(o, |s, _| f(s))
}

/// [`with_engine`], with the note the engine was opened with (`auto`'s choice).
fn with_engine_noted<T>(
    o: &Options,
    f: impl FnOnce(&mut dyn Solver, Option<&str>) -> bristle::Result<T>,
) -> bristle::Result<T> {
    let mut engines = ENGINES.lock().unwrap_or_else(|p| p.into_inner());
    let at = match engines
        .iter()
        .position(|(c, p, _, _)| *c == o.solve.engine && *p == o.solve.precision)
    {
        Some(i) => i,
        None => {
            let (s, note) = engine::open_with(o.solve.engine, o.solve.precision)?;
            engines.push((o.solve.engine, o.solve.precision, s, note));
            engines.len() - 1
        }
    };
    let (_, _, solver, note) = &mut engines[at];
    f(solver.as_mut(), note.as_deref())
}

/// `engine_info(options)`: the engine the options open, and on which device.
#[pyfunction]
fn engine_info<'py>(py: Python<'py>, options: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyDict>> {
    let o = Options::parse(options)?;
    let (name, device, note) = py
        .detach(|| {
            with_engine_noted(&o, |s, note| {
                Ok((s.name(), s.device(), note.map(str::to_string)))
            })
        })
        .map_err(py_err)?;
    let d = PyDict::new(py);
    d.set_item("engine", name)?;
    d.set_item("device", device)?;
    d.set_item("note", note)?;
    Ok(d)
}

// ---------------------------------------------------------------------------------------
// Steady state.
// ---------------------------------------------------------------------------------------

/// The names of the steady row's columns ([`STEADY_COLUMNS`]).
fn steady_names() -> Vec<&'static str> {
    STEADY_COLUMNS.iter().map(|c| c.name).collect()
}

/// The results as the steady row's columns (NaN where the CSV leaves a field empty: `trail`
/// where |F_y| < 1e-5 F_z, the estimates without `estimate`).
fn steady_columns(slips: &[Slip], res: &[SteadyResult]) -> Vec<Vec<f64>> {
    rows_to_columns(
        STEADY_COLUMNS.len(),
        slips.iter().zip(res).map(|(s, r)| r.row(s)),
    )
}

/// Rows of optional values as columns, NaN for an empty cell and no negative zero (the CSV
/// writes "0").
fn rows_to_columns<R: AsRef<[Option<f64>]>>(
    n: usize,
    rows: impl Iterator<Item = R>,
) -> Vec<Vec<f64>> {
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); n];
    for r in rows {
        for (c, v) in cols.iter_mut().zip(r.as_ref()) {
            c.push(v.unwrap_or(f64::NAN) + 0.0);
        }
    }
    cols
}

fn columns_dict<'py>(
    py: Python<'py>,
    names: &[&str],
    cols: Vec<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (n, c) in names.iter().zip(cols) {
        d.set_item(*n, c.into_pyarray(py))?;
    }
    Ok(d)
}

/// Most points one `solve` call hands to the engine at a time: the GPU's, and the CPU's
/// (Ctrl-C is looked at between them: about 0.4 s with spin on two cores).
const SOLVE_CHUNK: usize = 1 << 18;
const SOLVE_CHUNK_CPU: usize = 1 << 12;

/// `solve(tire, sx, sy, phi, fz, options)`: steady forces and moments at every point of three
/// (with the loads `fz`, N: four) equal-length float64 arrays (the Python side broadcasts);
/// `fz` None: the tire's own load, else each point at its load by the tire's load model.
/// GIL released while solving.
#[pyfunction]
#[pyo3(signature = (tire, sx, sy, phi, fz, options))]
fn solve<'py>(
    py: Python<'py>,
    tire: &Tire,
    sx: PyReadonlyArray1<'py, f64>,
    sy: PyReadonlyArray1<'py, f64>,
    phi: PyReadonlyArray1<'py, f64>,
    fz: Option<PyReadonlyArray1<'py, f64>>,
    options: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let o = Options::parse(options)?;
    let (sx, sy, phi) = (sx.as_array(), sy.as_array(), phi.as_array());
    let fz = fz.as_ref().map(|f| f.as_array());
    let n = sx.len();
    if sy.len() != n || phi.len() != n || fz.as_ref().is_some_and(|f| f.len() != n) {
        return Err(value_err(format!(
            "sx, sy, phi (and fz) must have one length: {}, {}, {}{}",
            n,
            sy.len(),
            phi.len(),
            fz.as_ref()
                .map_or(String::new(), |f| format!(", {}", f.len()))
        )));
    }
    // The points of each load, in the order the loads first appear (one tire per load).
    let base = tire.inner.clone();
    let mut groups: Vec<(RsTire, Vec<usize>)> = Vec::new();
    match &fz {
        None => groups.push((base, (0..n).collect())),
        Some(f) => {
            let mut at: std::collections::HashMap<u64, usize> = Default::default();
            for i in 0..n {
                let g = match at.get(&f[i].to_bits()) {
                    Some(&g) => g,
                    None => {
                        let t = base.at_load(f[i]).map_err(|e| at_point(e, i))?;
                        groups.push((t, Vec::new()));
                        at.insert(f[i].to_bits(), groups.len() - 1);
                        groups.len() - 1
                    }
                };
                groups[g].1.push(i);
            }
        }
    }
    // The slips, the results and their columns.
    reserve(n.saturating_mul(16 * 8 + 256), "solve")?;
    let mut slips = Vec::with_capacity(n);
    for i in 0..n {
        slips.push(Slip::checked(sx[i], sy[i], phi[i]).map_err(|e| at_point(e, i))?);
    }
    for (t, idx) in &groups {
        for &i in idx {
            slips[i].validate_for(t).map_err(|e| at_point(e, i))?;
        }
    }
    let cols = py
        .detach(|| {
            with_engine(&o, |solver| {
                let mut res = vec![None; n];
                for (t, idx) in &groups {
                    let chunk = if solver.name() == "cpu" {
                        SOLVE_CHUNK_CPU
                    } else {
                        SOLVE_CHUNK
                    };
                    for c in idx.chunks(chunk) {
                        let batch: Vec<Slip> = c.iter().map(|&i| slips[i]).collect();
                        let r = solver.solve_batch(t, &o.disc, &batch)?;
                        for ((r, s), &i) in r.into_iter().zip(&batch).zip(c) {
                            r.check_finite(s)?;
                            res[i] = Some(r);
                        }
                        interrupted()?;
                    }
                }
                let res: Vec<_> = res.into_iter().flatten().collect();
                Ok(steady_columns(&slips, &res))
            })
        })
        .map_err(py_err)?;
    columns_dict(py, &steady_names(), cols)
}

/// The error of point `i` of an array, with its index.
fn at_point(e: bristle::Error, i: usize) -> PyErr {
    value_err(format!("point {i}: {e}"))
}

// ---------------------------------------------------------------------------------------
// Surfaces.
// ---------------------------------------------------------------------------------------

/// An axis: "A:B:N", a number, or (A, B, N).
fn axis(name: &str, spec: &Bound<'_, PyAny>) -> PyResult<Range> {
    if let Ok(s) = spec.extract::<String>() {
        return Range::parse(name, &s).map_err(py_err);
    }
    if let Ok(v) = spec.extract::<f64>() {
        return Ok(Range::single(v));
    }
    if let Ok((from, to, n)) = spec.extract::<(f64, f64, i64)>() {
        let n = usize::try_from(n)
            .map_err(|_| value_err(format!("`{name}` = ({from}, {to}, {n}): N must be >= 1")))?;
        return Ok(Range { from, to, n });
    }
    Err(value_err(format!(
        "`{name}` must be \"A:B:N\", a number or a tuple (A, B, N)"
    )))
}

/// An axis as the Python side passes it: (name, spec).
type NamedAxis<'py> = (String, Bound<'py, PyAny>);

/// The grid of `surface(...)`: (x, y, z) as (name, spec) with names sx|kappa, sy|alpha_deg,
/// phi|gamma_deg, and optionally a fourth ("fz", spec): the loads.
fn grid_of(axes: &Bound<'_, PyTuple>) -> PyResult<Grid> {
    let (x, y, z, fz): (NamedAxis<'_>, NamedAxis<'_>, NamedAxis<'_>, Option<Range>) =
        if axes.len() == 4 {
            let (x, y, z, (_, f)): (NamedAxis<'_>, NamedAxis<'_>, NamedAxis<'_>, NamedAxis<'_>) =
                axes.extract()?;
            (x, y, z, Some(axis("fz", &f)?))
        } else {
            let (x, y, z) = axes.extract()?;
            (x, y, z, None)
        };
    // Each axis in its first variable (false) or its second (true).
    let pick = |(name, spec): &NamedAxis<'_>, which: &str, names: [&str; 2]| {
        let second = match name.as_str() {
            n if n == names[0] => false,
            n if n == names[1] => true,
            other => {
                return Err(value_err(format!(
                    "unknown {which} axis `{other}`: allowed {}, {}",
                    names[0], names[1]
                )))
            }
        };
        Ok((second, axis(name, spec)?))
    };
    let g = Grid {
        x: match pick(&x, "x", ["sx", "kappa"])? {
            (false, r) => XAxis::Sigma(r),
            (true, r) => XAxis::Kappa(r),
        },
        y: match pick(&y, "y", ["sy", "alpha_deg"])? {
            (false, r) => YAxis::Sigma(r),
            (true, r) => YAxis::AlphaDeg(r),
        },
        z: match pick(&z, "third", ["phi", "gamma_deg"])? {
            (false, r) => ZAxis::Phi(r),
            (true, r) => ZAxis::GammaDeg(r),
        },
        fz,
    };
    g.validate().map_err(py_err)?;
    Ok(g)
}

/// `surface_len(axes)`: the number of rows of the grid (validated).
#[pyfunction]
fn surface_len(axes: &Bound<'_, PyTuple>) -> PyResult<usize> {
    Ok(grid_of(axes)?.len())
}

/// `surface_header(axes)`: the CSV's column names for the grid.
#[pyfunction]
fn surface_header(axes: &Bound<'_, PyTuple>) -> PyResult<Vec<String>> {
    Ok(grid_of(axes)?
        .columns()
        .iter()
        .map(|c| c.name.to_string())
        .collect())
}

/// Points per chunk handed to the engine by the surface calls (the command line's default).
const SURFACE_CHUNK: usize = 1 << 16;

/// A surface's chunk: [`SURFACE_CHUNK`], or a sixteenth of it on the CPU engine (Ctrl-C is
/// looked at between chunks: about half a second with spin on two cores).
fn surface_chunk(o: &Options) -> usize {
    match o.solve.engine {
        EngineChoice::Cpu => SURFACE_CHUNK / 16,
        _ => SURFACE_CHUNK,
    }
}

fn rows_of(
    grid: &Grid,
    start: Option<usize>,
    end: Option<usize>,
) -> PyResult<std::ops::Range<usize>> {
    let n = grid.len();
    let (s, e) = (start.unwrap_or(0), end.unwrap_or(n));
    if s > e || e > n {
        return Err(value_err(format!(
            "rows {s}..{e}: allowed 0 <= start <= end <= {n} (the grid's rows)"
        )));
    }
    Ok(s..e)
}

/// The surface request of the rows start..end of the grid `axes` (None: its ends), with
/// the options.
fn request_of(
    axes: &Bound<'_, PyTuple>,
    start: Option<usize>,
    end: Option<usize>,
    options: &Bound<'_, PyDict>,
) -> PyResult<(Options, bristle::surface::Request)> {
    let o = Options::parse(options)?;
    let grid = grid_of(axes)?;
    let rows = rows_of(&grid, start, end)?;
    let req = bristle::surface::Request {
        rows,
        ..bristle::surface::Request::new(grid, o.disc, surface_chunk(&o))
    };
    Ok((o, req))
}

/// `surface(tire, axes, start, end, options)`: the rows start..end of the grid's row order
/// (φ outermost, then σx, then σy: row = (k·Nx + i)·Ny + j) as the CSV's columns. GIL
/// released while solving.
#[pyfunction]
#[pyo3(signature = (tire, axes, start, end, options))]
fn surface<'py>(
    py: Python<'py>,
    tire: &Tire,
    axes: &Bound<'py, PyTuple>,
    start: Option<usize>,
    end: Option<usize>,
    options: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let (o, req) = request_of(axes, start, end, options)?;
    let (tire, rows) = (tire.inner.clone(), req.rows.clone());
    let names: Vec<&str> = req.grid.columns().iter().map(|c| c.name).collect();
    reserve(rows.len().saturating_mul(names.len() * 8 + 256), "surface")?;
    let cols = py
        .detach(|| {
            with_engine(&o, |solver| {
                let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(rows.len()); names.len()];
                let cancel = AtomicBool::new(false);
                req.run(
                    &tire,
                    solver,
                    &cancel,
                    |c| {
                        let rows = c
                            .pts
                            .iter()
                            .zip(c.res)
                            .map(|(p, r)| row_values(&p.0, &p.1, r));
                        for (c, v) in cols.iter_mut().zip(rows_to_columns(names.len(), rows)) {
                            c.extend(v);
                        }
                        interrupted()
                    },
                    |_| {},
                )?;
                Ok(cols)
            })
        })
        .map_err(py_err)?;
    columns_dict(py, &names, cols)
}

/// `surface_parquet(tire, axes, start, end, path, options)`: the rows start..end written to
/// the Parquet file `path` (the command line's columns and writer, atomically: nothing at
/// `path` unless the whole partition was written; a file there is replaced only then). Returns the
/// number of rows.
#[pyfunction]
#[pyo3(signature = (tire, axes, start, end, path, options))]
fn surface_parquet(
    py: Python<'_>,
    tire: &Tire,
    axes: &Bound<'_, PyTuple>,
    start: Option<usize>,
    end: Option<usize>,
    path: std::path::PathBuf,
    options: &Bound<'_, PyDict>,
) -> PyResult<usize> {
    let (o, req) = request_of(axes, start, end, options)?;
    let (tire, grid, rows) = (tire.inner.clone(), &req.grid, req.rows.clone());
    py.detach(|| {
        let mut set = bristle::io::output::OutputSet::new(&[]);
        let file = set.file(&path)?;
        let columns = grid.columns();
        let n = rows.len();
        with_engine(&o, |solver| {
            let meta = serde_json::json!({
                "grid": grid.to_json(),
                "rows": {"first_row": rows.start, "end_row": rows.end, "grid_rows": grid.len()},
                "engine": solver.name(),
                "model": o.disc.model.name(),
                "discretization": {"panels": o.disc.panels, "nodes": o.disc.nodes, "steps": o.disc.steps, "tol": o.disc.tol},
            })
            .to_string();
            set.write_send(&file, |w| {
                let mut pq = bristle::io::columnar::SurfaceParquet::new(w, &columns)?;
                let cancel = AtomicBool::new(false);
                req.run(&tire, solver, &cancel, |c| pq.write_chunk(c.pts, c.res), |_| {})?;
                pq.finish(&[("bristle", meta)])
            })
        })?;
        set.commit(&[])?;
        Ok(n)
    })
    .map_err(py_err)
}

// ---------------------------------------------------------------------------------------
// The field.
// ---------------------------------------------------------------------------------------

/// Field samples as columns: x, y (m), sliding (1 where the bristle slides), ex, ey (m),
/// tx, ty (Pa) — the field CSV's, with the state as a number.
fn field_dict<'py>(
    py: Python<'py>,
    points: &[bristle::steady::field::FieldPoint],
) -> PyResult<Bound<'py, PyDict>> {
    let names = ["x", "y", "sliding", "ex", "ey", "tx", "ty"];
    let mut cols = vec![Vec::with_capacity(points.len()); names.len()];
    for p in points {
        let sliding = matches!(p.state, bristle::steady::field::ZoneState::Sliding);
        for (c, v) in cols.iter_mut().zip([
            p.x,
            p.y,
            f64::from(u8::from(sliding)),
            p.e[0],
            p.e[1],
            p.t[0],
            p.t[1],
        ]) {
            c.push(v + 0.0);
        }
    }
    columns_dict(py, &names, cols)
}

/// `field(tire, sx, sy, phi, nx, ny, options)`: the stress field on an nx × ny display grid
/// (the command line's `field`): columns x, y (m), sliding (1 where the bristle slides),
/// ex, ey (m), tx, ty (Pa), row by row (y ascending, x ascending within a row); the
/// separation line (separation_y, separation_x, m); the patch totals.
#[pyfunction]
#[allow(
    clippy::too_many_arguments,
    reason = "the point, the grid and the options"
)]
fn field<'py>(
    py: Python<'py>,
    tire: &Tire,
    sx: f64,
    sy: f64,
    phi: f64,
    nx: usize,
    ny: usize,
    options: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let o = Options::parse(options)?;
    let tire = tire.inner.clone();
    let slip = Slip::checked(sx, sy, phi).map_err(py_err)?;
    slip.validate_for(&tire).map_err(py_err)?;
    let f = py
        .detach(|| bristle::steady::field::field(&tire, &slip, &o.disc, nx, ny))
        .map_err(py_err)?;
    f.result.check_finite(&slip).map_err(py_err)?;
    let d = field_dict(py, &f.points)?;
    d.set_item("nx", f.nx)?;
    d.set_item("ny", f.ny)?;
    let (sy_, sx_): (Vec<f64>, Vec<f64>) = f.separation.iter().copied().unzip();
    d.set_item("separation_y", sy_.into_pyarray(py))?;
    d.set_item("separation_x", sx_.into_pyarray(py))?;
    let t = PyDict::new(py);
    for (k, v) in STEADY_COLUMNS
        .iter()
        .zip(steady_columns(&[slip], &[f.result]))
    {
        t.set_item(k.name, v[0])?;
    }
    d.set_item("totals", t)?;
    Ok(d)
}

// ---------------------------------------------------------------------------------------
// Transient models.
// ---------------------------------------------------------------------------------------

/// An input from the Python side: ("step", v), ("sine", amplitude, wavelength, offset) or
/// ("table", s, sigma).
fn input_of(name: &str, spec: &Bound<'_, PyAny>) -> PyResult<Input> {
    let kind: String = spec
        .get_item(0)
        .and_then(|k| k.extract())
        .map_err(|_| value_err(format!("`{name}`: not an input")))?;
    let input = match kind.as_str() {
        "step" => {
            let (_, sigma): (String, f64) = spec.extract()?;
            Input::Step { sigma }
        }
        "sine" => {
            let (_, amplitude, wavelength, offset): (String, f64, f64, f64) = spec.extract()?;
            if !(wavelength.is_finite() && wavelength > 0.0) {
                return Err(value_err(format!(
                    "`{name}`: wavelength {wavelength}: allowed > 0 m"
                )));
            }
            Input::Sine {
                amplitude,
                wavelength,
                offset,
            }
        }
        "table" => {
            let (_, s, sigma): (String, PyReadonlyArray1<'_, f64>, PyReadonlyArray1<'_, f64>) =
                spec.extract()?;
            let s = s.as_array().to_vec();
            let sigma = sigma.as_array().to_vec();
            if s.len() != sigma.len() || s.is_empty() {
                return Err(value_err(format!(
                    "`{name}`: a table needs s and sigma of one non-zero length ({} and {})",
                    s.len(),
                    sigma.len()
                )));
            }
            Input::Table { s, sigma }
        }
        other => {
            return Err(value_err(format!(
                "`{name}`: unknown input `{other}`: allowed step, sine, table"
            )))
        }
    };
    input
        .validate()
        .map_err(|e| value_err(format!("`{name}`: {}", e)))?;
    Ok(input)
}

/// `transient(tire, model, sx, sy, phi, distance, cells, from_steady, snapshots, options,
/// max_memory)`:
/// one transient model (sect. 11.8) over the rolling distance (m), sampled every 2a/cells;
/// sx, sy, phi are None or inputs (the command line's request: [`tr::Request`]). GIL
/// released while solving.
#[pyfunction]
#[pyo3(signature = (tire, model, sx, sy, phi, distance, cells, from_steady, snapshots, options, max_memory))]
#[allow(
    clippy::too_many_arguments,
    reason = "the model, its inputs and the grids"
)]
fn transient<'py>(
    py: Python<'py>,
    tire: &Tire,
    model: &str,
    sx: Option<&Bound<'py, PyAny>>,
    sy: Option<&Bound<'py, PyAny>>,
    phi: Option<&Bound<'py, PyAny>>,
    distance: f64,
    cells: usize,
    from_steady: bool,
    snapshots: Vec<f64>,
    options: &Bound<'py, PyDict>,
    max_memory: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let o = Options::parse(options)?;
    let m = Model::parse(model).ok_or_else(|| {
        value_err(format!(
            "unknown model `{model}`: allowed linear, semi-nonlinear, nonlinear, full-patch, general"
        ))
    })?;
    let tire = tire.inner.clone();
    let history = tr::general::History {
        sx: sx.map(|v| input_of("sx", v)).transpose()?,
        sy: sy.map(|v| input_of("sy", v)).transpose()?,
        phi: phi.map(|v| input_of("phi", v)).transpose()?,
    };
    let start = if from_steady {
        tr::general::Start::Steady
    } else {
        tr::general::Start::Undeformed
    };
    let req = tr::Request {
        models: tr::Models::One(m),
        drive: tr::Drive::History {
            history: history.clone(),
            start,
            snapshots,
        },
        distance,
        cells,
        options: o.solve,
        max_memory,
    };
    // The command line's request, run on the CPU engine.
    let out = py
        .detach(|| {
            let plan = req.plan(&tire)?;
            req.run(&tire, &plan, None, &mut |_| {})
        })
        .map_err(py_err)?;
    match out {
        tr::Outcome::General(g) => general_dict(py, &g),
        tr::Outcome::Compare { traces, .. } => {
            let t = &traces[0];
            // The command line's columns: the distance and the input, then the trace's row.
            let names: Vec<&str> = tr::INPUT_COLUMNS
                .iter()
                .chain(&tr::TRACE_COLUMNS)
                .map(|c| c.name)
                .collect();
            let rows = t.s.iter().enumerate().map(|(k, &s)| {
                let [x, y, _] = history.at(s);
                [s, x, y]
                    .into_iter()
                    .chain(t.row(k))
                    .map(Some)
                    .collect::<Vec<_>>()
            });
            columns_dict(py, &names, rows_to_columns(names.len(), rows))
        }
        _ => Err(value_err("internal error: one history gave no trace")),
    }
}

/// The general transient's trace as the command line's columns (`s`, then the general
/// row), its snapshots, its steps whose balance missed its tolerance and its largest
/// residual (N).
fn general_dict<'py>(
    py: Python<'py>,
    g: &tr::general::GeneralTrace,
) -> PyResult<Bound<'py, PyDict>> {
    let names: Vec<&str> = std::iter::once("s")
        .chain(tr::general::GENERAL_COLUMNS.iter().map(|c| c.name))
        .collect();
    let rows = (0..g.s.len()).map(|k| {
        std::iter::once(g.s[k])
            .chain(g.row(k))
            .map(Some)
            .collect::<Vec<_>>()
    });
    let d = columns_dict(py, &names, rows_to_columns(names.len(), rows))?;
    let snaps = pyo3::types::PyList::empty(py);
    for sn in &g.snapshots {
        let sd = field_dict(py, &sn.points)?;
        sd.set_item("s", sn.s)?;
        snaps.append(sd)?;
    }
    d.set_item("snapshots", snaps)?;
    d.set_item("unbalanced_steps", g.unbalanced_steps)?;
    d.set_item("worst_residual", g.worst_residual)?;
    Ok(d)
}

// ---------------------------------------------------------------------------------------
// Characteristic numbers.
// ---------------------------------------------------------------------------------------

/// `characteristics(tire, options)`: the characteristic numbers of sect. 11.5.1 (the
/// command line's `characterize`) and the four-condition Magic Formula fit.
#[pyfunction]
fn characteristics<'py>(
    py: Python<'py>,
    tire: &Tire,
    options: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let o = Options::parse(options)?;
    let disc = o
        .solve
        .discretization_with(bristle::characterize::DEFAULT_PANELS)
        .map_err(py_err)?;
    let tire = tire.inner.clone();
    let c = py
        .detach(|| bristle::characterize::characterize(&tire, &disc))
        .map_err(py_err)?;
    let d = PyDict::new(py);
    for (k, v) in [
        ("c_sigma", c.c_sigma),
        ("c_sigma_y", c.c_sigma_y),
        ("c_phi", c.c_phi),
        ("c_gamma", c.c_gamma),
        ("c_m_sigma", c.c_m_sigma),
        ("c_m_phi", c.c_m_phi),
        ("sigma_s", c.sigma_s),
        ("mu_p", c.mu_p),
        ("ft_max", c.ft_max),
        ("ft_sigma_s", c.ft_sigma_s),
        ("ft_asymptote", c.ft_asymptote),
        ("relaxation_length_x", c.relaxation_length_x),
        ("relaxation_length_y", c.relaxation_length_y),
    ] {
        d.set_item(k, v)?;
    }
    d.set_item("sigma_p", c.sigma_p)?;
    let mf = |m: &bristle::characterize::MagicFormula| -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in [("b", m.b), ("c", m.c), ("d", m.d), ("e", m.e)] {
            d.set_item(k, v)?;
        }
        Ok(d)
    };
    match &c.magic_formula {
        Ok(m) => {
            d.set_item("magic_formula", mf(m)?)?;
            d.set_item("magic_formula_note", py.None())?;
        }
        Err(why) => {
            d.set_item("magic_formula", py.None())?;
            d.set_item("magic_formula_note", why)?;
        }
    }
    match &c.magic_formula_lsq {
        Some((m, _)) => d.set_item("magic_formula_lsq", mf(m)?)?,
        None => d.set_item("magic_formula_lsq", py.None())?,
    }
    Ok(d)
}

// ---------------------------------------------------------------------------------------
// The general transient step by step.
// ---------------------------------------------------------------------------------------

/// `GeneralTire(tire, cells, from_steady, first, options)`: the general transient of one tire
/// advanced step by step ([`tr::general::GeneralState`]); `step(ds, sx, sy, phi)` rolls ds
/// (m) with the input held and returns the outputs at the last whole cell.
#[pyclass(module = "bristle._bristle", name = "GeneralTire")]
#[derive(Clone)]
struct GeneralTire {
    inner: tr::general::GeneralState,
}

/// The lines (`options`: panels, nodes; the general transient's default panels) and the
/// start of a stepped general transient.
fn general_grid(
    options: &Bound<'_, PyDict>,
    from_steady: bool,
) -> PyResult<(Discretization, tr::general::Start)> {
    let o = Options::parse(options)?;
    let disc = o
        .solve
        .discretization_with(tr::general::DEFAULT_PANELS)
        .map_err(py_err)?;
    let start = match from_steady {
        true => tr::general::Start::Steady,
        false => tr::general::Start::Undeformed,
    };
    Ok((disc, start))
}

/// A stepped output's values by name: `s`, `lag`, the columns of a general-transient row
/// ([`tr::general::GENERAL_COLUMNS`]), `residual`.
fn general_values(o: &tr::general::GeneralOutput) -> Vec<(&'static str, f64)> {
    let mut v = vec![("s", o.s), ("lag", o.lag)];
    v.extend(
        tr::general::GENERAL_COLUMNS
            .iter()
            .map(|c| c.name)
            .zip(o.row()),
    );
    v.push(("residual", o.residual));
    v
}

fn general_output<'py>(
    py: Python<'py>,
    o: &tr::general::GeneralOutput,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in general_values(o) {
        d.set_item(k, v)?;
    }
    // A count, as Python has it.
    d.set_item("newton_iterations", o.iterations)?;
    Ok(d)
}

#[pymethods]
impl GeneralTire {
    #[new]
    #[pyo3(signature = (tire, cells, from_steady, first, options))]
    fn new(
        tire: &Tire,
        cells: usize,
        from_steady: bool,
        first: [f64; 3],
        options: &Bound<'_, PyDict>,
    ) -> PyResult<GeneralTire> {
        let (disc, start) = general_grid(options, from_steady)?;
        let inner = tr::general::GeneralState::new(&tire.inner, &disc, cells, start, first)
            .map_err(py_err)?;
        Ok(GeneralTire { inner })
    }

    /// Rolls `ds` (m) with (σx, σy, φ) held; the GIL is released while it solves.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        ds: f64,
        sx: f64,
        sy: f64,
        phi: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let state = &mut self.inner;
        let o = py
            .detach(|| state.step(ds, [sx, sy, phi]))
            .map_err(py_err)?;
        general_output(py, &o)
    }

    /// The outputs at the current grid point.
    fn output<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        general_output(py, &self.inner.output())
    }

    /// An independent copy of the state (a saved state).
    fn copy(&self) -> GeneralTire {
        self.clone()
    }

    /// The state's changing part as bytes ([`tr::general::GeneralState::state_bytes`]).
    fn state_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, pyo3::types::PyBytes> {
        pyo3::types::PyBytes::new(py, &self.inner.state_bytes())
    }

    /// The state saved as `bytes` of `tire` on the grid of `cells` and `options`.
    #[staticmethod]
    fn restore(
        tire: &Tire,
        cells: usize,
        options: &Bound<'_, PyDict>,
        bytes: &[u8],
    ) -> PyResult<GeneralTire> {
        let (disc, _) = general_grid(options, false)?;
        let inner =
            tr::general::GeneralState::restore(&tire.inner, &disc, cells, bytes).map_err(py_err)?;
        Ok(GeneralTire { inner })
    }

    /// The cell length h = 2a/cells, m.
    #[getter]
    fn cell(&self) -> f64 {
        self.inner.cell()
    }

    /// The bristle field now: arrays x, y (m), sliding (1/0), ex, ey (m), tx, ty (Pa).
    fn field<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let pts = self.inner.field();
        let d = PyDict::new(py);
        let col = |f: &dyn Fn(&bristle::steady::field::FieldPoint) -> f64| -> Vec<f64> {
            pts.iter().map(f).collect()
        };
        d.set_item("x", col(&|p| p.x).into_pyarray(py))?;
        d.set_item("y", col(&|p| p.y).into_pyarray(py))?;
        d.set_item(
            "sliding",
            col(&|p| {
                f64::from(u8::from(
                    p.state == bristle::steady::field::ZoneState::Sliding,
                ))
            })
            .into_pyarray(py),
        )?;
        d.set_item("ex", col(&|p| p.e[0]).into_pyarray(py))?;
        d.set_item("ey", col(&|p| p.e[1]).into_pyarray(py))?;
        d.set_item("tx", col(&|p| p.t[0]).into_pyarray(py))?;
        d.set_item("ty", col(&|p| p.t[1]).into_pyarray(py))?;
        Ok(d)
    }
}

/// `GeneralTires(tire, cells, from_steady, sx, sy, phi, options)`: N tires' general
/// transients stepped together on the CPU threads ([`tr::general::GeneralBatch`]); N is the
/// length of the first inputs.
#[pyclass(module = "bristle._bristle", name = "GeneralTires")]
#[derive(Clone)]
struct GeneralTires {
    inner: tr::general::GeneralBatch,
}

fn slips_of(
    sx: &PyReadonlyArray1<'_, f64>,
    sy: &PyReadonlyArray1<'_, f64>,
    phi: &PyReadonlyArray1<'_, f64>,
) -> PyResult<Vec<[f64; 3]>> {
    let (sx, sy, phi) = (sx.as_slice()?, sy.as_slice()?, phi.as_slice()?);
    if sx.len() != sy.len() || sx.len() != phi.len() {
        return Err(value_err(format!(
            "`sx`, `sy`, `phi` must have one length (got {}, {}, {})",
            sx.len(),
            sy.len(),
            phi.len()
        )));
    }
    Ok((0..sx.len()).map(|i| [sx[i], sy[i], phi[i]]).collect())
}

/// A batch step's distances and slips, checked for one length of sx, sy, phi.
fn step_inputs(
    ds: &PyReadonlyArray1<'_, f64>,
    sx: &PyReadonlyArray1<'_, f64>,
    sy: &PyReadonlyArray1<'_, f64>,
    phi: &PyReadonlyArray1<'_, f64>,
) -> PyResult<(Vec<f64>, Vec<[f64; 3]>)> {
    let slips = slips_of(sx, sy, phi)?;
    Ok((ds.as_slice()?.to_vec(), slips))
}

#[pymethods]
impl GeneralTires {
    #[new]
    #[pyo3(signature = (tire, cells, from_steady, sx, sy, phi, options))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the tire, its grid, its start and the first inputs"
    )]
    fn new(
        py: Python<'_>,
        tire: &Tire,
        cells: usize,
        from_steady: bool,
        sx: PyReadonlyArray1<'_, f64>,
        sy: PyReadonlyArray1<'_, f64>,
        phi: PyReadonlyArray1<'_, f64>,
        options: &Bound<'_, PyDict>,
    ) -> PyResult<GeneralTires> {
        let first = slips_of(&sx, &sy, &phi)?;
        let (disc, start) = general_grid(options, from_steady)?;
        let t = &tire.inner;
        let inner = py
            .detach(|| tr::general::GeneralBatch::uniform(t, &disc, cells, start, &first))
            .map_err(py_err)?;
        Ok(GeneralTires { inner })
    }

    /// Steps tire i by ds[i] (m) with (sx[i], sy[i], phi[i]) held; the GIL released.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        ds: PyReadonlyArray1<'_, f64>,
        sx: PyReadonlyArray1<'_, f64>,
        sy: PyReadonlyArray1<'_, f64>,
        phi: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (ds, slips) = step_inputs(&ds, &sx, &sy, &phi)?;
        let batch = &mut self.inner;
        let outs = py.detach(|| batch.step(&ds, &slips)).map_err(py_err)?;
        general_columns(py, &outs)
    }

    /// The number of tires.
    fn __len__(&self) -> usize {
        self.inner.states().len()
    }

    /// An independent copy of the batch's states.
    fn copy(&self) -> GeneralTires {
        self.clone()
    }

    /// Tire i alone, a copy of its state.
    fn tire(&self, i: usize) -> PyResult<GeneralTire> {
        let s = self.inner.states().get(i).ok_or_else(|| {
            value_err(format!(
                "tire {i}: the batch has {} tires",
                self.inner.states().len()
            ))
        })?;
        Ok(GeneralTire { inner: s.clone() })
    }
}

/// `GpuGeneralTires(tire, cells, from_steady, sx, sy, phi, options, precision)`: N tires'
/// general transients stepped together on the GPU
/// ([`bristle::gpu::general_batch::GpuGeneralBatch`]), their states on the device.
#[pyclass(module = "bristle._bristle", name = "GpuGeneralTires", unsendable)]
struct GpuGeneralTires {
    inner: bristle::gpu::general_batch::GpuGeneralBatch,
}

#[pymethods]
impl GpuGeneralTires {
    #[new]
    #[pyo3(signature = (tire, cells, from_steady, sx, sy, phi, options, precision))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the tire, its grid, its start, the first inputs and the precision"
    )]
    fn new(
        py: Python<'_>,
        tire: &Tire,
        cells: usize,
        from_steady: bool,
        sx: PyReadonlyArray1<'_, f64>,
        sy: PyReadonlyArray1<'_, f64>,
        phi: PyReadonlyArray1<'_, f64>,
        options: &Bound<'_, PyDict>,
        precision: &str,
    ) -> PyResult<GpuGeneralTires> {
        use bristle::gpu::steady::Precision;
        let first = slips_of(&sx, &sy, &phi)?;
        let (disc, start) = general_grid(options, from_steady)?;
        let p: Precision = precision.parse().map_err(py_err)?;
        let t = &tire.inner;
        let inner = py
            .detach(|| {
                let ctx = bristle::gpu::GpuContext::open(true, p == Precision::F64)?;
                let k = bristle::gpu::general::GeneralKernel::new(ctx, p)?;
                bristle::gpu::general_batch::GpuGeneralBatch::new(k, t, &disc, cells, start, &first)
            })
            .map_err(py_err)?;
        Ok(GpuGeneralTires { inner })
    }

    /// Steps tire i by ds[i] (m) with (sx[i], sy[i], phi[i]) held; the GIL released.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        ds: PyReadonlyArray1<'_, f64>,
        sx: PyReadonlyArray1<'_, f64>,
        sy: PyReadonlyArray1<'_, f64>,
        phi: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (ds, slips) = step_inputs(&ds, &sx, &sy, &phi)?;
        let outs = self.inner.step(&ds, &slips).map_err(py_err)?;
        general_columns(py, &outs)
    }

    /// The number of tires.
    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// The adapter and precision, in words.
    #[getter]
    fn device(&self) -> String {
        self.inner.device()
    }
}

/// Stepped outputs as a dict of arrays (the keys of [`general_values`]).
fn general_columns<'py>(
    py: Python<'py>,
    outs: &[tr::general::GeneralOutput],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let rows: Vec<Vec<(&str, f64)>> = outs.iter().map(general_values).collect();
    let names = rows
        .first()
        .map_or_else(Vec::new, |r| r.iter().map(|(k, _)| *k).collect());
    for (c, k) in names.into_iter().enumerate() {
        let col: Vec<f64> = rows.iter().map(|r| r[c].1).collect();
        d.set_item(k, col.into_pyarray(py))?;
    }
    Ok(d)
}

/// The native module.
#[pymodule]
fn _bristle(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // As the command line: compiled GPU pipelines kept between sessions (BRISTLE_CACHE_DIR,
    // else the user's cache directory), a one-line notice on stderr before a software
    // adapter compiles a kernel.
    bristle::gpu::set_pipeline_cache(bristle::gpu::default_cache_dir());
    bristle::gpu::set_compile_notice(Some(|m| eprintln!("bristle: {m}")));
    m.add_class::<Tire>()?;
    m.add_class::<GeneralTire>()?;
    m.add_class::<GeneralTires>()?;
    m.add_class::<GpuGeneralTires>()?;
    m.add_function(wrap_pyfunction!(engine_info, m)?)?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(surface, m)?)?;
    m.add_function(wrap_pyfunction!(surface_len, m)?)?;
    m.add_function(wrap_pyfunction!(surface_header, m)?)?;
    m.add_function(wrap_pyfunction!(surface_parquet, m)?)?;
    m.add_function(wrap_pyfunction!(field, m)?)?;
    m.add_function(wrap_pyfunction!(transient, m)?)?;
    m.add_function(wrap_pyfunction!(characteristics, m)?)?;
    Ok(())
}

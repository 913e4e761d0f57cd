//! The library's one error type.

use crate::number::num;
use std::path::PathBuf;

/// Everything that can go wrong in bristle, with enough detail to name the
/// offending input (key, value and allowed range).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("cannot access `{path}`")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// The parameter file is not valid TOML, has an unknown key or a value of the wrong type.
    #[error("parameter file `{path}`: {}", clip_message(.message))]
    ParamSyntax {
        /// The file (or `<string>`).
        path: String,
        /// What the TOML parser said, including the key.
        message: String,
    },
    /// A parameter is out of its allowed range.
    #[error("parameter `{key}` = {} is out of range: allowed {allowed}", num(*.value))]
    InvalidParameter {
        /// The key, e.g. `tread.k`.
        key: String,
        /// The value that was given.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// Two keys were given where exactly one (or neither) is allowed.
    #[error("parameters `{first}` and `{second}` are mutually exclusive: give one of them")]
    Conflict {
        /// The first key.
        first: &'static str,
        /// The second key.
        second: &'static str,
    },
    /// A key that must accompany another one is missing.
    #[error("parameter `{key}` is missing: {why}")]
    Missing {
        /// The key that is needed.
        key: &'static str,
        /// Why it is needed.
        why: &'static str,
    },
    /// An unknown patch shape name.
    #[error("unknown patch shape `{}`: allowed \"rectangle\", \"ellipse\", \"superellipse\"", clip(.0))]
    UnknownShape(String),
    /// A slip or other numeric input is not finite or out of range.
    #[error("input `{name}` = {} is invalid: allowed {allowed}", num(*.value))]
    InvalidInput {
        /// The input name, e.g. `sx`.
        name: String,
        /// The value that was given.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// A tolerance was asked for without the error estimate.
    #[error("a tolerance needs the error estimate: turn the estimate on")]
    TolWithoutEstimate,
    /// The tolerance is out of range.
    #[error("tolerance {} is out of range: allowed 1e-9 to 0.1 (relative to Fz)", num(*value))]
    InvalidTolerance {
        /// The value that was given.
        value: f64,
    },
    /// A name that is none of an option's choices (an engine, a precision, a sliding
    /// model).
    #[error("unknown {} `{}`: allowed {allowed}", option.noun(), clip(.value))]
    UnknownName {
        /// The option.
        option: SolveOption,
        /// What was given.
        value: String,
        /// The names allowed, comma separated.
        allowed: String,
    },
    /// A discretization option is out of range.
    #[error("discretization `{name}` = {value} is out of range: allowed {allowed}")]
    InvalidDiscretization {
        /// The option name, e.g. `steps`.
        name: &'static str,
        /// The value that was given.
        value: usize,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// An output is refused (it is an input, another output, a directory) or cannot be
    /// placed.
    #[error("{0}")]
    Output(String),
    /// A request that names no known choice or contradicts a model's assumptions (an
    /// unknown model, the full patch driven in two directions).
    #[error("{0}")]
    Request(String),
    /// No GPU adapter qualifies for the GPU engine.
    #[error("no GPU adapter available: {detail}")]
    NoAdapter {
        /// What was (not) found.
        detail: String,
    },
    /// wgpu reported an error (device creation, validation, buffer mapping).
    #[error("GPU error: {0}")]
    Gpu(String),
    /// A slip grid `A:B:N` is malformed or out of range.
    #[error("grid `--{name}` = `{}`: {reason}", clip(.value))]
    InvalidGrid {
        /// The option, e.g. `sx`.
        name: String,
        /// What was given.
        value: String,
        /// Why it is refused, with the allowed range.
        reason: String,
    },
    /// The Magic Formula cannot be fitted as asked (the reason in words).
    #[error("Magic Formula fit: {0}")]
    MagicFormula(String),
    /// A `.tir` property file that cannot be read (line 0: the file as a whole).
    #[error("property file `{origin}`{}: {}", line_of(*.line), clip_message(.message))]
    Tir {
        /// The file.
        origin: String,
        /// The line (1-based), 0 for the file as a whole.
        line: usize,
        /// What is wrong, naming the key.
        message: String,
    },
    /// A TYDEX file that cannot be read (line 0: the file as a whole).
    #[error("TYDEX file `{origin}`{}: {}", line_of(*.line), clip_message(.message))]
    Tydex {
        /// The file.
        origin: String,
        /// The line (1-based), 0 for the file as a whole.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A solver returned a non-finite number (a bug: please report the input).
    #[error("internal error: non-finite result at {0}; please report this input")]
    NonFinite(String),
    /// The run was cancelled (its cancel flag was set); no output was written.
    #[error("interrupted: no output written")]
    Interrupted,
    /// The requested discretization exceeds what the GPU engine supports.
    #[error("the GPU engine does not support {name} = {value}: allowed {allowed}")]
    GpuUnsupported {
        /// The option.
        name: &'static str,
        /// The value asked for.
        value: usize,
        /// What the GPU engine supports.
        allowed: &'static str,
    },
}

/// One option of a solve, as the library names it (the front doors spell it their way:
/// [`SolveOption::flag`], [`SolveOption::keyword`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolveOption {
    /// The engine ([`EngineChoice`]).
    Engine,
    /// The GPU engine's arithmetic ([`Precision`]).
    Precision,
    /// Uniform panels across the patch width.
    Panels,
    /// Gauss–Legendre lines per panel.
    Nodes,
    /// Sliding steps per line length.
    Steps,
    /// The error tolerance relative to F_z.
    Tol,
    /// Whether the error estimate is made.
    Estimate,
    /// The sliding model of the steady state.
    SlidingModel,
}

impl SolveOption {
    /// The command line's flag (`--tol`; the estimate's is `--no-estimate`).
    pub fn flag(self) -> &'static str {
        match self {
            SolveOption::Engine => "--engine",
            SolveOption::Precision => "--gpu-precision",
            SolveOption::Panels => "--panels",
            SolveOption::Nodes => "--nodes",
            SolveOption::Steps => "--steps",
            SolveOption::Tol => "--tol",
            SolveOption::Estimate => "--no-estimate",
            SolveOption::SlidingModel => "--sliding-model",
        }
    }

    /// The option in words, as the library's messages name it.
    pub fn noun(self) -> &'static str {
        match self {
            SolveOption::Engine => "engine",
            SolveOption::Precision => "precision",
            SolveOption::Panels => "panels",
            SolveOption::Nodes => "nodes",
            SolveOption::Steps => "steps",
            SolveOption::Tol => "tolerance",
            SolveOption::Estimate => "error estimate",
            SolveOption::SlidingModel => "sliding model",
        }
    }

    /// The Python keyword (`tol`, `estimate`, `sliding_model`).
    pub fn keyword(self) -> &'static str {
        match self {
            SolveOption::Engine => "engine",
            SolveOption::Precision => "gpu_precision",
            SolveOption::Panels => "panels",
            SolveOption::Nodes => "nodes",
            SolveOption::Steps => "steps",
            SolveOption::Tol => "tol",
            SolveOption::Estimate => "estimate",
            SolveOption::SlidingModel => "sliding_model",
        }
    }
}

impl Error {
    /// The solve option this error concerns, if it concerns one: the front doors add their
    /// spelling of it (the command line's flag, Python's keyword).
    pub fn option(&self) -> Option<SolveOption> {
        use SolveOption as O;
        match self {
            Error::InvalidTolerance { .. } => Some(O::Tol),
            Error::TolWithoutEstimate => Some(O::Estimate),
            Error::UnknownName { option, .. } => Some(*option),
            Error::InvalidDiscretization { name, .. } => match *name {
                "panels" => Some(O::Panels),
                "nodes" => Some(O::Nodes),
                "steps" => Some(O::Steps),
                _ => None,
            },
            _ => None,
        }
    }
}

/// Most characters of a user's value a message quotes ([`clip`]).
pub const QUOTE_CHARS: usize = 80;

/// A user's value as a message quotes it: whole up to [`QUOTE_CHARS`] characters, else its
/// start and how long it is (a 50 MB string in a file must not become 50 MB of stderr).
pub fn clip(value: &str) -> String {
    let n = value.chars().count();
    if n <= QUOTE_CHARS {
        return value.to_string();
    }
    let head: String = value.chars().take(QUOTE_CHARS - 20).collect();
    format!("{head}… ({n} characters)")
}

/// A message that quotes a user's text (a parser's, with the offending line and names in
/// backticks): every backticked name and every ` | `-separated part clipped ([`clip`]).
pub fn clip_message(message: &str) -> String {
    let quoted: Vec<String> = message
        .split('`')
        .enumerate()
        .map(|(i, part)| {
            if i % 2 == 1 {
                clip(part)
            } else {
                part.to_string()
            }
        })
        .collect();
    quoted
        .join("`")
        .split(" | ")
        .map(|part| {
            if part.chars().count() > 2 * QUOTE_CHARS {
                clip(part)
            } else {
                part.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join(" | ")
}

fn line_of(line: usize) -> String {
    if line > 0 {
        format!(", line {line}")
    } else {
        String::new()
    }
}

/// Shorthand for results carrying [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

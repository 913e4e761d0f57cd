//! `bristle fmu`: the tire as an FMI 2.0 Co-Simulation FMU ([`bristle::fmi`]), packed from
//! the shared library that `cargo build --release` leaves beside the `bristle` executable.

use anyhow::{Context, Result};
use bristle::fmi::{self, FmuConfig, FmuInputs, FmuModel, Instance};
use bristle::model::{Tire, DEFAULT_PARAMS_TOML};
use clap::{Args, ValueEnum};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The model of the FMU's steps.
#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum ModelArg {
    /// The general transient (11.49)–(11.51), the whole patch in time.
    General,
    /// The steady state (sect. 11.3) at each step's inputs.
    Steady,
}

/// The FMU's inputs.
#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum InputsArg {
    /// sigma_x, sigma_y, phi (1/m) and the rolling speed V_r (m/s).
    Slips,
    /// V_cx, V_cy (m/s), omega, omega_z (rad/s), gamma (rad): slips formed by bristle.
    Kinematics,
}

/// Arguments of `bristle fmu`.
#[derive(Args)]
pub(crate) struct FmuArgs {
    /// The FMU to write.
    #[arg(long, default_value = "tire.fmu")]
    pub(crate) out: PathBuf,
    /// Parameter file of the tire [default: the data set (11.52)]; packed into the FMU's
    /// resources, its values the start values of the FMU's parameters.
    #[arg(long)]
    pub(crate) params: Option<PathBuf>,
    /// What `fmi2DoStep` advances.
    #[arg(long, value_enum, default_value = "general")]
    pub(crate) model: ModelArg,
    /// The inputs the FMU takes.
    #[arg(long, value_enum, default_value = "slips")]
    pub(crate) inputs: InputsArg,
    /// Uniform panels across the width [default: 8 general, 4 steady] (the parameter
    /// grid.panels' start value).
    #[arg(long)]
    pub(crate) panels: Option<usize>,
    /// Gauss–Legendre lines per panel [default: 6].
    #[arg(long)]
    pub(crate) nodes: Option<usize>,
    /// General transient: cells along 2a [default: 200]; steady: sliding steps per line
    /// [default: 24].
    #[arg(long)]
    pub(crate) cells: Option<usize>,
    /// General transient: start from the steady state at the first input.
    #[arg(long)]
    pub(crate) from_steady: bool,
    /// Below this rolling speed (m/s) the model rolls at it: the low-speed rule.
    #[arg(long, default_value_t = fmi::DEFAULT_V_LOW, allow_hyphen_values = true)]
    pub(crate) v_low: f64,
    /// The FMU's shared library [default: bristle_tire's beside this executable; or
    /// $BRISTLE_FMU_LIBRARY].
    #[arg(long)]
    pub(crate) library: Option<PathBuf>,
}

/// The FMI 2.0 platform folder of this build (`binaries/<platform>/`).
fn platform() -> &'static str {
    match (std::env::consts::OS, cfg!(target_pointer_width = "64")) {
        ("windows", true) => "win64",
        ("windows", false) => "win32",
        ("macos", _) => "darwin64",
        (_, true) => "linux64",
        (_, false) => "linux32",
    }
}

/// The library's file name on this platform (`libbristle_tire.so`).
fn library_name() -> String {
    format!(
        "{}{}{}",
        std::env::consts::DLL_PREFIX,
        fmi::MODEL_IDENTIFIER,
        std::env::consts::DLL_SUFFIX
    )
}

/// The shared library to pack: `--library`, `$BRISTLE_FMU_LIBRARY`, or beside the
/// executable.
fn find_library(given: Option<&Path>) -> Result<PathBuf> {
    if let Some(p) = given {
        return Ok(p.to_path_buf());
    }
    if let Some(p) = std::env::var_os("BRISTLE_FMU_LIBRARY").filter(|p| !p.is_empty()) {
        return Ok(PathBuf::from(p));
    }
    let exe = std::env::current_exe().context("cannot find the bristle executable")?;
    let dir = exe.parent().map(Path::to_path_buf).unwrap_or_default();
    let lib = dir.join(library_name());
    if lib.is_file() {
        return Ok(lib);
    }
    anyhow::bail!(
        "the FMU's shared library `{}` is not beside the bristle executable in `{}`: build it \
         with `cargo build --release` (it is the workspace's `bristle-fmu` crate), or give --library",
        library_name(),
        dir.display()
    )
}

/// The settings of the arguments.
fn config(a: &FmuArgs) -> Result<FmuConfig> {
    let mut c = FmuConfig::new(
        match a.model {
            ModelArg::General => FmuModel::General,
            ModelArg::Steady => FmuModel::Steady,
        },
        match a.inputs {
            InputsArg::Slips => FmuInputs::Slips,
            InputsArg::Kinematics => FmuInputs::Kinematics,
        },
    );
    c.panels = a.panels.unwrap_or(c.panels);
    c.nodes = a.nodes.unwrap_or(c.nodes);
    c.cells = a.cells.unwrap_or(c.cells);
    if a.from_steady && c.model == FmuModel::Steady {
        anyhow::bail!("--from-steady: only for --model general");
    }
    c.from_steady = a.from_steady;
    c.v_low = a.v_low;
    Ok(c)
}

/// The option that sets the grid parameter or setting a message names.
fn option_of(message: &str) -> Option<&'static str> {
    [
        ("grid.panels", "--panels"),
        ("grid.nodes", "--nodes"),
        ("grid.cells", "--cells"),
        ("grid.steps", "--cells"),
        ("v_low", "--v-low"),
        ("`cells`", "--cells"),
    ]
    .into_iter()
    .find(|(k, _)| message.contains(k))
    .map(|(_, o)| o)
}

pub(crate) fn run(a: &FmuArgs) -> Result<()> {
    let params_text = match &a.params {
        Some(p) => std::fs::read_to_string(p)
            .with_context(|| format!("cannot read the parameter file `{}`", p.display()))?,
        None => DEFAULT_PARAMS_TOML.to_string(),
    };
    let origin = a
        .params
        .as_ref()
        .map_or("<default>".into(), |p| p.display().to_string());
    let tire = Tire::from_toml_str(&params_text, &origin)?;
    let mut config = config(a)?;
    let (xml, guid) = fmi::model_description(&config, &tire, env!("CARGO_PKG_VERSION"));
    config.guid = guid;
    // The FMU's own check, before anything is written: the instance made, initialized at
    // its start values and stepped once, as a master would.
    let mut inst = Instance::new(config.clone(), &params_text).map_err(anyhow::Error::msg)?;
    let checked = inst
        .enter_initialization()
        .and_then(|()| inst.exit_initialization());
    if let Err(m) = checked {
        return Err(match option_of(&m) {
            Some(o) => anyhow::Error::msg(m).context(o),
            None => anyhow::Error::msg(m),
        });
    }
    let lib_path = find_library(a.library.as_deref())?;
    let library = std::fs::read(&lib_path).with_context(|| {
        format!(
            "cannot read the FMU's shared library `{}`",
            lib_path.display()
        )
    })?;
    let archive = pack(&xml, &config.to_toml(), &params_text, &library)?;
    let mut inputs: Vec<&Path> = vec![lib_path.as_path()];
    if let Some(p) = &a.params {
        inputs.push(p);
    }
    let mut set = bristle::io::output::OutputSet::new(&inputs);
    let out = set.file(&a.out)?;
    set.write_bytes(&out, &archive)?;
    set.commit(&[])?;
    let mut err = std::io::stderr();
    let _ = writeln!(
        err,
        "bristle: wrote {} ({} KiB): FMI 2.0 Co-Simulation, {}, {} inputs, binary for {}",
        a.out.display(),
        archive.len().div_ceil(1024),
        match config.model {
            FmuModel::General => "the general transient",
            FmuModel::Steady => "the steady model",
        },
        match config.inputs {
            FmuInputs::Slips => "slip",
            FmuInputs::Kinematics => "kinematic",
        },
        platform()
    );
    if config.model == FmuModel::General {
        let disc = bristle::steady::Discretization {
            panels: config.panels,
            nodes: config.nodes,
            ..Default::default()
        };
        let per_m =
            bristle::transient::general::estimated_cpu_seconds(&tire, &disc, config.cells, 1.0);
        let _ = writeln!(
            err,
            "bristle: its general transient costs about {per_m:.2} s of one core a metre rolled \
             ({:.1}x real time at 20 m/s); fewer --cells or --panels trade accuracy for speed",
            20.0 * per_m,
        );
    }
    Ok(())
}

/// The FMU archive: the description, the binary, the settings and the parameter file, and
/// a page of documentation; entries dated 1980-01-01 so the same inputs give the same bytes.
fn pack(xml: &str, config: &str, params: &str, library: &[u8]) -> Result<Vec<u8>> {
    use zip::write::SimpleFileOptions;
    let opts = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default())
        .unix_permissions(0o644);
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let doc = documentation();
    let entries: [(String, &[u8], u32); 5] = [
        ("modelDescription.xml".into(), xml.as_bytes(), 0o644),
        (
            format!(
                "binaries/{}/{}{}",
                platform(),
                fmi::MODEL_IDENTIFIER,
                std::env::consts::DLL_SUFFIX
            ),
            library,
            0o755,
        ),
        (
            format!("resources/{}", fmi::CONFIG_FILE),
            config.as_bytes(),
            0o644,
        ),
        (
            format!("resources/{}", fmi::PARAMS_FILE),
            params.as_bytes(),
            0o644,
        ),
        ("documentation/index.html".into(), doc.as_bytes(), 0o644),
    ];
    for (name, data, mode) in entries {
        z.start_file(name.as_str(), opts.unix_permissions(mode))
            .with_context(|| format!("cannot pack {name}"))?;
        z.write_all(data)
            .with_context(|| format!("cannot pack {name}"))?;
    }
    Ok(z.finish()
        .context("cannot finish the FMU archive")?
        .into_inner())
}

/// `documentation/index.html`: what the FMU is and where its variables are described.
fn documentation() -> String {
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>bristle_tire</title></head><body>\n\
         <h1>bristle_tire</h1>\n<p>The brush tire model (Guiggiani, <i>The Science of Vehicle Dynamics</i>, ch. 11) \
         on a discretized contact patch, written by bristle {}. Every variable's unit and meaning is in \
         modelDescription.xml; the tire's parameter file is resources/{}, the FMU's settings resources/{}.</p>\n\
         <p>Inputs are held over each communication step. The general transient rolls V_eff&middot;dt per step, \
         V_eff = max(V_r, v_low), in whole cells of 2a/cells with the remainder carried; its outputs are those at \
         the last whole cell. Below v_low the slips divide by v_low (no division by zero).</p>\n</body></html>\n",
        env!("CARGO_PKG_VERSION"),
        fmi::PARAMS_FILE,
        fmi::CONFIG_FILE
    )
}

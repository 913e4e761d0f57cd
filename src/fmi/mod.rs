//! The tire as a Functional Mock-up Unit (FMI 2.0 for Co-Simulation): the variables a
//! simulator sees, the `modelDescription.xml` that lists them, and [`Instance`], the
//! model behind the FMI calls — the general transient (11.49)–(11.51) advanced by the
//! rolling distance of each communication step ([`crate::transient::general::GeneralState`]),
//! or the steady model (sect. 11.3) evaluated at each.
//!
//! The C functions themselves (`fmi2DoStep` and the rest) live in the workspace's `fmu/`
//! crate, a shared library that forwards each call here; `bristle fmu` packs that library,
//! the parameter file and the description into the `.fmu` archive. Everything an FMU
//! does is decided here, in safe Rust, and tested without a C boundary.
//!
//! **Inputs.** Either the slips — σx, σy (11.25), φ (11.29, 1/m) and the rolling speed
//! V_r (m/s) — or the kinematics a vehicle model has: the travel velocity (V_cx, V_cy) of
//! the contact point C (m/s, the wheel's axes), the wheel's spin rate ω_c and yaw rate ω_z
//! (rad/s) and the camber angle γ (rad), from which V_r = ω_c r_r (2.68), σ = (V_c − V_r)/V_r
//! (11.25) and φ = −(ω_z + ω_c sin γ (1 − ε_r))/V_r (11.29 with 2.65').
//!
//! **Low speed.** The brush model rolls: its slips divide by V_r and its state advances
//! with the rolling distance s (11.23). Below `v_low` (m/s, a parameter, default
//! [`DEFAULT_V_LOW`]) bristle takes the rolling speed as `v_low`: V_eff = max(V_r, v_low)
//! divides the slip velocity (so a locked wheel, ω_c = 0, has the large slip its sliding
//! velocity gives and the full sliding force) and the patch advances ds = V_eff·dt. At a
//! standstill (V_c = 0, ω_c = 0) the slips are 0 and the forces relax over a patch length
//! rolled at `v_low`. No division by zero, whatever the inputs.

mod instance;

pub use instance::{slips_from_kinematics, Instance, Phase, Saved};

use crate::error::{Error, Result};
use crate::model::{Shape, Tire};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// The FMU's model identifier: the shared library's name (`bristle_tire.so`, `.dll`,
/// `.dylib`) and the C functions' prefix-free names (FMI 2.0 sect. 2.1.1).
pub const MODEL_IDENTIFIER: &str = "bristle_tire";

/// Default `v_low`, m/s: below it the rolling speed is taken as this ([`self`]).
pub const DEFAULT_V_LOW: f64 = 0.5;

/// The resources file of the FMU's settings ([`FmuConfig`]), beside `params.toml`.
pub const CONFIG_FILE: &str = "fmu.toml";
/// The resources file of the tire's parameters (the parameter file, as given).
pub const PARAMS_FILE: &str = "params.toml";

/// Which model `fmi2DoStep` advances.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FmuModel {
    /// The general transient (11.49)–(11.51): the whole patch in time.
    General,
    /// The steady model (sect. 11.3) at each step's inputs.
    Steady,
}

/// Which inputs the FMU takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FmuInputs {
    /// σx, σy, φ and V_r.
    Slips,
    /// V_cx, V_cy, ω_c, ω_z, γ (slips formed by bristle).
    Kinematics,
}

/// The FMU's settings, fixed when it is written (`resources/fmu.toml`); the grid's values
/// are the start values of its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuConfig {
    /// The model of `fmi2DoStep`.
    pub model: FmuModel,
    /// The inputs.
    pub inputs: FmuInputs,
    /// Uniform panels across the width.
    pub panels: usize,
    /// Gauss–Legendre lines per panel.
    pub nodes: usize,
    /// General transient: cells along 2a; steady: sliding steps per line.
    pub cells: usize,
    /// General transient: start from the steady state at the first input.
    pub from_steady: bool,
    /// `v_low`, m/s.
    pub v_low: f64,
    /// The description's GUID, checked against `fmi2Instantiate`'s.
    pub guid: String,
}

impl FmuConfig {
    /// The defaults for `model`: the general transient's grid (8 panels × 6 lines, 200
    /// cells) or the steady solver's (4 × 6, 24 steps); the GUID is filled in by
    /// [`model_description`].
    pub fn new(model: FmuModel, inputs: FmuInputs) -> FmuConfig {
        let (panels, cells) = match model {
            FmuModel::General => (
                crate::transient::general::DEFAULT_PANELS,
                crate::transient::general::DEFAULT_CELLS,
            ),
            FmuModel::Steady => {
                let d = crate::steady::Discretization::default();
                (d.panels, d.steps)
            }
        };
        FmuConfig {
            model,
            inputs,
            panels,
            nodes: crate::steady::Discretization::default().nodes,
            cells,
            from_steady: false,
            v_low: DEFAULT_V_LOW,
            guid: String::new(),
        }
    }

    /// The settings of a `fmu.toml`.
    pub fn from_toml_str(text: &str) -> Result<FmuConfig> {
        toml::from_str(text).map_err(|e| Error::ParamSyntax {
            path: CONFIG_FILE.into(),
            message: e.to_string(),
        })
    }

    /// The settings as `fmu.toml`.
    pub fn to_toml(&self) -> String {
        let mut s = String::from("# bristle's FMU settings (written by `bristle fmu`)\n");
        let q = |m: &str| format!("\"{m}\"");
        let model = match self.model {
            FmuModel::General => "general",
            FmuModel::Steady => "steady",
        };
        let inputs = match self.inputs {
            FmuInputs::Slips => "slips",
            FmuInputs::Kinematics => "kinematics",
        };
        let _ = writeln!(s, "model = {}", q(model));
        let _ = writeln!(s, "inputs = {}", q(inputs));
        let _ = writeln!(s, "panels = {}", self.panels);
        let _ = writeln!(s, "nodes = {}", self.nodes);
        let _ = writeln!(s, "cells = {}", self.cells);
        let _ = writeln!(s, "from_steady = {}", self.from_steady);
        let _ = writeln!(s, "v_low = {:?}", self.v_low);
        let _ = writeln!(s, "guid = {}", q(&self.guid));
        s
    }
}

/// A variable's causality (FMI 2.0 sect. 2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set by the master before each step.
    Input,
    /// Computed by the FMU.
    Output,
    /// Set before initialization (variability "fixed").
    Parameter,
    /// Computed from the parameters at initialization.
    CalculatedParameter,
}

/// A variable's type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
}

/// What a variable means to [`Instance`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Input slip: 0 σx, 1 σy, 2 φ (1/m).
    Slip(usize),
    /// Input rolling speed V_r, m/s.
    RollingSpeed,
    /// Input kinematics: 0 V_cx, 1 V_cy (m/s), 2 ω_c, 3 ω_z (rad/s), 4 γ (rad).
    Kinematic(usize),
    /// An output.
    Out(Out),
    /// A tire parameter by its key in the parameter file.
    Tire(&'static str),
    /// Grid: 0 panels, 1 nodes, 2 cells (general) or steps (steady).
    Grid(usize),
    /// Start from the steady state (general transient).
    FromSteady,
    /// `v_low`, m/s.
    VLow,
    /// The load F_z of the pressure (11.6), N.
    Fz,
}

/// The outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Out {
    /// F_x (11.72), N.
    Fx,
    /// F_y (11.72), N.
    Fy,
    /// M_z (11.75), N·m.
    Mz,
    /// M_z^D (11.74), N·m.
    MzD,
    /// ρx (11.33).
    RhoX,
    /// ρy (11.33).
    RhoY,
    /// Adhesion fraction.
    Adhesion,
    /// Rolling distance s (11.23), m.
    Distance,
    /// Slip formed from the kinematics: 0 σx, 1 σy, 2 φ.
    Slip(usize),
    /// Rolling speed V_r = ω_c r_r, m/s.
    RollingSpeed,
}

/// One model variable of the description.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// The name (structured naming: `patch.a`).
    pub name: &'static str,
    /// The value reference.
    pub vr: u32,
    /// Type.
    pub kind: Kind,
    /// Causality.
    pub causality: Causality,
    /// The unit (a name of the description's unit definitions), `None` if dimensionless.
    pub unit: Option<&'static str>,
    /// What it is.
    pub description: &'static str,
    /// The start value (inputs and parameters; outputs are calculated).
    pub start: Option<f64>,
    /// Its meaning to [`Instance`].
    pub role: Role,
}

/// The units the variables use: name and SI base-unit exponents (kg, m, s, rad).
const UNITS: [(&str, [i32; 4]); 10] = [
    ("m", [0, 1, 0, 0]),
    ("1/m", [0, -1, 0, 0]),
    ("m/s", [0, 1, -1, 0]),
    ("rad", [0, 0, 0, 1]),
    ("rad/s", [0, 0, -1, 1]),
    ("N", [1, 1, -2, 0]),
    ("N.m", [1, 2, -2, 0]),
    ("Pa", [1, -1, -2, 0]),
    ("N/m", [1, 0, -2, 0]),
    ("N/m3", [1, -2, -2, 0]),
];

/// A variable of the tables below: name, value reference, unit, description, role.
type Spec = (&'static str, u32, Option<&'static str>, &'static str, Role);

/// The inputs of `--inputs slips`.
const SLIP_INPUTS: [Spec; 4] = [
    (
        "sigma_x",
        1,
        None,
        "Longitudinal theoretical slip (11.25): > 0 braking",
        Role::Slip(0),
    ),
    (
        "sigma_y",
        2,
        None,
        "Lateral theoretical slip (11.25): < 0 gives Fy > 0",
        Role::Slip(1),
    ),
    ("phi", 3, Some("1/m"), "Spin slip (11.29)", Role::Slip(2)),
    (
        "V_r",
        4,
        Some("m/s"),
        "Rolling speed (11.23); below v_low taken as v_low",
        Role::RollingSpeed,
    ),
];

/// The inputs of `--inputs kinematics`.
const KINEMATIC_INPUTS: [Spec; 5] = [
    (
        "V_cx",
        11,
        Some("m/s"),
        "Travel velocity of the contact point C along the wheel's x (forward)",
        Role::Kinematic(0),
    ),
    (
        "V_cy",
        12,
        Some("m/s"),
        "Travel velocity of the contact point C along the wheel's y (left)",
        Role::Kinematic(1),
    ),
    (
        "omega",
        13,
        Some("rad/s"),
        "Spin rate of the wheel omega_c; V_r = omega r_r (2.68)",
        Role::Kinematic(2),
    ),
    (
        "omega_z",
        14,
        Some("rad/s"),
        "Yaw rate of the wheel (2.65')",
        Role::Kinematic(3),
    ),
    (
        "gamma",
        15,
        Some("rad"),
        "Camber angle (2.65')",
        Role::Kinematic(4),
    ),
];

/// The outputs of every FMU.
const OUTPUTS: [Spec; 8] = [
    (
        "Fx",
        101,
        Some("N"),
        "Longitudinal force on the tire (11.72)",
        Role::Out(Out::Fx),
    ),
    (
        "Fy",
        102,
        Some("N"),
        "Lateral force on the tire (11.72)",
        Role::Out(Out::Fy),
    ),
    (
        "Mz",
        103,
        Some("N.m"),
        "Vertical moment about O (11.75)",
        Role::Out(Out::Mz),
    ),
    (
        "MzD",
        104,
        Some("N.m"),
        "Vertical moment about the patch centre D (11.74)",
        Role::Out(Out::MzD),
    ),
    (
        "rho_x",
        105,
        None,
        "Transient slip rho_x (11.33); steady model: sigma_x",
        Role::Out(Out::RhoX),
    ),
    (
        "rho_y",
        106,
        None,
        "Transient slip rho_y (11.33); steady model: sigma_y",
        Role::Out(Out::RhoY),
    ),
    (
        "adhesion_fraction",
        107,
        None,
        "Fraction of the patch area in adhesion",
        Role::Out(Out::Adhesion),
    ),
    (
        "s",
        108,
        Some("m"),
        "Rolling distance (11.23) of the outputs (general transient: the last whole cell)",
        Role::Out(Out::Distance),
    ),
];

/// The outputs of `--inputs kinematics` besides [`OUTPUTS`]: what bristle formed.
const KINEMATIC_OUTPUTS: [Spec; 4] = [
    (
        "sigma_x",
        111,
        None,
        "Longitudinal theoretical slip formed from the inputs (11.25)",
        Role::Out(Out::Slip(0)),
    ),
    (
        "sigma_y",
        112,
        None,
        "Lateral theoretical slip formed from the inputs (11.25)",
        Role::Out(Out::Slip(1)),
    ),
    (
        "phi",
        113,
        Some("1/m"),
        "Spin slip formed from the inputs (11.29)",
        Role::Out(Out::Slip(2)),
    ),
    (
        "V_r",
        114,
        Some("m/s"),
        "Rolling speed omega r_r (2.68)",
        Role::Out(Out::RollingSpeed),
    ),
];

/// The tire's parameters (`patch.n` only for a superellipse), named by their keys in the
/// parameter file, then `v_low` and the calculated `Fz`.
const TIRE_PARAMETERS: [Spec; 16] = [
    (
        "patch.a",
        201,
        Some("m"),
        "Half-length of the contact patch a",
        Role::Tire("patch.a"),
    ),
    (
        "patch.b",
        202,
        Some("m"),
        "Half-width of the contact patch b",
        Role::Tire("patch.b"),
    ),
    (
        "patch.n",
        203,
        None,
        "Superellipse exponent n (> 2)",
        Role::Tire("patch.n"),
    ),
    (
        "pressure.p0",
        204,
        Some("Pa"),
        "Peak of the parabolic pressure (11.3)",
        Role::Tire("pressure.p0"),
    ),
    (
        "friction.mu0",
        205,
        None,
        "Static friction coefficient (11.19)",
        Role::Tire("friction.mu0"),
    ),
    (
        "friction.chi",
        206,
        None,
        "mu0 = (1 + chi) mu1 (11.19)",
        Role::Tire("friction.chi"),
    ),
    (
        "tread.kx",
        207,
        Some("N/m3"),
        "Longitudinal bristle stiffness (11.21)",
        Role::Tire("tread.kx"),
    ),
    (
        "tread.ky",
        208,
        Some("N/m3"),
        "Lateral bristle stiffness (11.21)",
        Role::Tire("tread.ky"),
    ),
    (
        "carcass.wx",
        209,
        Some("N/m"),
        "Longitudinal carcass stiffness (11.14)",
        Role::Tire("carcass.wx"),
    ),
    (
        "carcass.wy",
        210,
        Some("N/m"),
        "Lateral carcass stiffness (11.14)",
        Role::Tire("carcass.wy"),
    ),
    (
        "wheel.rr",
        211,
        Some("m"),
        "Rolling radius (2.68)",
        Role::Tire("wheel.rr"),
    ),
    (
        "wheel.eps_r",
        212,
        None,
        "Camber reduction factor (2.68), in [0, 1)",
        Role::Tire("wheel.eps_r"),
    ),
    (
        "wheel.c_r",
        213,
        Some("m"),
        "Lateral offset of D from O in Mz (11.75)",
        Role::Tire("wheel.c_r"),
    ),
    (
        "v_low",
        220,
        Some("m/s"),
        "Below this rolling speed the model rolls at v_low (the low-speed rule)",
        Role::VLow,
    ),
    (
        "Fz",
        250,
        Some("N"),
        "Vertical load of the pressure (11.6)",
        Role::Fz,
    ),
    (
        "from_steady",
        401,
        None,
        "Start from the steady state at the first input (else the undeformed tire)",
        Role::FromSteady,
    ),
];

/// The grid's integer parameters: panels, nodes, and cells (general) or steps (steady).
const GRID: [Spec; 4] = [
    (
        "grid.panels",
        301,
        None,
        "Uniform panels across the patch width",
        Role::Grid(0),
    ),
    (
        "grid.nodes",
        302,
        None,
        "Gauss-Legendre lines per panel",
        Role::Grid(1),
    ),
    (
        "grid.cells",
        303,
        None,
        "Cells along the patch length 2a (the step of s)",
        Role::Grid(2),
    ),
    (
        "grid.steps",
        303,
        None,
        "Sliding steps per line length",
        Role::Grid(2),
    ),
];

/// The tire's value under its parameter-file key `key` (mutable: [`Instance`] sets it).
pub(crate) fn tire_value<'a>(t: &'a mut Tire, key: &str) -> &'a mut f64 {
    match key {
        "patch.a" => &mut t.a,
        "patch.b" => &mut t.b,
        "pressure.p0" => &mut t.p0,
        "friction.mu0" => &mut t.mu0,
        "friction.chi" => &mut t.chi,
        "tread.kx" => &mut t.kx,
        "tread.ky" => &mut t.ky,
        "carcass.wx" => &mut t.wx,
        "carcass.wy" => &mut t.wy,
        "wheel.rr" => &mut t.rr,
        "wheel.eps_r" => &mut t.eps_r,
        "wheel.c_r" => &mut t.c_r,
        "patch.n" => match &mut t.shape {
            Shape::Superellipse { n } => n,
            _ => unreachable!("patch.n is a variable of superellipse patches only"),
        },
        _ => unreachable!("every key of TIRE_PARAMETERS is a tire's"),
    }
}

/// The variable of `spec` with its type, causality and start value for `config` and
/// `tire` (inputs: rolling at 10 m/s without slip; parameters: the tire's and the grid's;
/// outputs and `Fz`: calculated).
fn variable(spec: &Spec, config: &FmuConfig, tire: &Tire) -> Variable {
    let &(name, vr, unit, description, role) = spec;
    let (kind, causality, start) = match role {
        Role::Slip(_) | Role::Kinematic(1 | 3 | 4) => (Kind::Real, Causality::Input, Some(0.0)),
        Role::RollingSpeed | Role::Kinematic(0) => (Kind::Real, Causality::Input, Some(10.0)),
        Role::Kinematic(_) => (Kind::Real, Causality::Input, Some(10.0 / tire.rr)),
        Role::Out(_) => (Kind::Real, Causality::Output, None),
        Role::Tire(key) => {
            let v = *tire_value(&mut tire.clone(), key);
            (Kind::Real, Causality::Parameter, Some(v))
        }
        Role::VLow => (Kind::Real, Causality::Parameter, Some(config.v_low)),
        Role::Fz => (Kind::Real, Causality::CalculatedParameter, None),
        Role::FromSteady => {
            let on = f64::from(u8::from(config.from_steady));
            (Kind::Boolean, Causality::Parameter, Some(on))
        }
        Role::Grid(i) => {
            let v = [config.panels, config.nodes, config.cells][i];
            (Kind::Integer, Causality::Parameter, Some(v as f64))
        }
    };
    Variable {
        name,
        vr,
        kind,
        causality,
        unit,
        description,
        start,
        role,
    }
}

/// Every variable of an FMU of `tire` with `config`, in the description's order (inputs,
/// outputs, parameters).
pub fn variables(config: &FmuConfig, tire: &Tire) -> Vec<Variable> {
    let kinematic = config.inputs == FmuInputs::Kinematics;
    let general = config.model == FmuModel::General;
    let superellipse = matches!(tire.shape, Shape::Superellipse { .. });
    let inputs: &[Spec] = match kinematic {
        true => &KINEMATIC_INPUTS,
        false => &SLIP_INPUTS,
    };
    let extra: &[Spec] = if kinematic { &KINEMATIC_OUTPUTS } else { &[] };
    let params = TIRE_PARAMETERS.iter().filter(|s| match s.4 {
        Role::Tire("patch.n") => superellipse,
        Role::FromSteady => false,
        _ => true,
    });
    // The grid, and the general transient's start last.
    let grid = GRID.iter().filter(|s| match s.0 {
        "grid.cells" => general,
        "grid.steps" => !general,
        _ => true,
    });
    let start = TIRE_PARAMETERS
        .iter()
        .filter(|s| s.4 == Role::FromSteady && general);
    inputs
        .iter()
        .chain(&OUTPUTS)
        .chain(extra)
        .chain(params)
        .chain(grid)
        .chain(start)
        .map(|s| variable(s, config, tire))
        .collect()
}

/// `s` with the five XML specials escaped.
fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// A start value as the description writes it: the shortest decimal that reads back as the
/// same f64 (Rust's `{:?}`), integers and booleans as such.
fn start_text(kind: Kind, v: f64) -> String {
    match kind {
        Kind::Real => format!("{v:?}"),
        Kind::Integer => format!("{}", v as i64),
        Kind::Boolean => (if v != 0.0 { "true" } else { "false" }).to_string(),
    }
}

fn variable_xml(out: &mut String, v: &Variable) {
    let (causality, variability, initial) = match v.causality {
        Causality::Input => ("input", "continuous", None),
        Causality::Output => ("output", "continuous", Some("calculated")),
        Causality::Parameter => ("parameter", "fixed", Some("exact")),
        Causality::CalculatedParameter => ("calculatedParameter", "fixed", Some("calculated")),
    };
    let _ = write!(
        out,
        "    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{causality}\" variability=\"{variability}\"",
        xml_escape(v.name),
        v.vr,
        xml_escape(v.description)
    );
    if let Some(i) = initial {
        let _ = write!(out, " initial=\"{i}\"");
    }
    out.push_str(">\n      <");
    out.push_str(match v.kind {
        Kind::Real => "Real",
        Kind::Integer => "Integer",
        Kind::Boolean => "Boolean",
    });
    if let Some(u) = v.unit {
        let _ = write!(out, " unit=\"{}\"", xml_escape(u));
    }
    if let Some(s) = v.start {
        let _ = write!(out, " start=\"{}\"", start_text(v.kind, s));
    }
    out.push_str("/>\n    </ScalarVariable>\n");
}

/// A GUID made of the hash of `text`: the same description gives the same GUID.
fn guid_of(text: &str) -> String {
    use crate::io::output::{fnv1a, FNV1A_OFFSET};
    let a = fnv1a(FNV1A_OFFSET, text.as_bytes());
    let b = fnv1a(a ^ 0x9e37_79b9_7f4a_7c15, text.as_bytes());
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// The `modelDescription.xml` of an FMU of `tire` with `config` (its `guid` ignored), and
/// the GUID it carries: a hash of everything else in it, so the same tire and settings give
/// the same bytes. `version` is bristle's, written as the generation tool's.
pub fn model_description(config: &FmuConfig, tire: &Tire, version: &str) -> (String, String) {
    let vars = variables(config, tire);
    let mut body = String::new();
    body.push_str("  <CoSimulation modelIdentifier=\"");
    body.push_str(MODEL_IDENTIFIER);
    body.push_str(
        "\" canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" \
         canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" \
         canNotUseMemoryManagementFunctions=\"true\" canBeInstantiatedOnlyOncePerProcess=\"false\"/>\n",
    );
    body.push_str("  <UnitDefinitions>\n");
    for (name, [kg, m, s, rad]) in UNITS {
        let _ = write!(body, "    <Unit name=\"{name}\"><BaseUnit");
        for (exp, base) in [(kg, "kg"), (m, "m"), (s, "s"), (rad, "rad")] {
            if exp != 0 {
                let _ = write!(body, " {base}=\"{exp}\"");
            }
        }
        body.push_str("/></Unit>\n");
    }
    body.push_str("  </UnitDefinitions>\n");
    body.push_str("  <LogCategories>\n");
    body.push_str("    <Category name=\"logStatusError\" description=\"Why a call failed\"/>\n");
    body.push_str("    <Category name=\"logStatusWarning\" description=\"Warnings\"/>\n");
    body.push_str("  </LogCategories>\n");
    body.push_str("  <DefaultExperiment startTime=\"0\" stopTime=\"1\" stepSize=\"0.001\"/>\n");
    body.push_str("  <ModelVariables>\n");
    for (i, v) in vars.iter().enumerate() {
        let _ = writeln!(body, "    <!-- {} -->", i + 1);
        variable_xml(&mut body, v);
    }
    body.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    let index_of = |pred: &dyn Fn(&Variable) -> bool| -> Vec<usize> {
        vars.iter()
            .enumerate()
            .filter(|(_, v)| pred(v))
            .map(|(i, _)| i + 1)
            .collect()
    };
    for i in index_of(&|v| v.causality == Causality::Output) {
        let _ = writeln!(body, "      <Unknown index=\"{i}\"/>");
    }
    body.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for i in index_of(&|v| {
        matches!(
            v.causality,
            Causality::Output | Causality::CalculatedParameter
        )
    }) {
        let _ = writeln!(body, "      <Unknown index=\"{i}\"/>");
    }
    body.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    let model = match config.model {
        FmuModel::General => "the general transient (11.49)-(11.51)",
        FmuModel::Steady => "the steady state (sect. 11.3)",
    };
    let head = |guid: &str| {
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"2.0\" \
             modelName=\"bristle_tire\" guid=\"{guid}\" description=\"The brush tire model (Guiggiani, ch. 11) \
             on a discretized contact patch: {model}\" generationTool=\"bristle {}\" \
             variableNamingConvention=\"structured\" numberOfEventIndicators=\"0\">\n",
            xml_escape(version)
        )
    };
    let guid = guid_of(&(head("") + &body));
    (head(&guid) + &body, guid)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_are_unique_and_names_too() {
        for model in [FmuModel::General, FmuModel::Steady] {
            for inputs in [FmuInputs::Slips, FmuInputs::Kinematics] {
                let vars = variables(&FmuConfig::new(model, inputs), &Tire::default());
                for (i, a) in vars.iter().enumerate() {
                    for b in &vars[i + 1..] {
                        assert_ne!(a.vr, b.vr, "{} and {}", a.name, b.name);
                        assert_ne!(a.name, b.name);
                    }
                }
            }
        }
    }

    #[test]
    fn the_description_is_deterministic_and_its_guid_follows_its_content() {
        let c = FmuConfig::new(FmuModel::General, FmuInputs::Slips);
        let (a, ga) = model_description(&c, &Tire::default(), "0.1.0");
        let (b, gb) = model_description(&c, &Tire::default(), "0.1.0");
        assert_eq!((a.as_str(), ga.as_str()), (b.as_str(), gb.as_str()));
        let soft = Tire {
            kx: 2e7,
            ky: 2e7,
            ..Tire::default()
        };
        let (_, gc) = model_description(&c, &soft, "0.1.0");
        assert_ne!(ga, gc);
        assert!(a.contains(&format!("guid=\"{ga}\"")));
        assert!(
            a.contains("<Real unit=\"N/m3\" start=\"30000000.0\"/>"),
            "{a}"
        );
    }

    #[test]
    fn the_settings_read_back() {
        let mut c = FmuConfig::new(FmuModel::Steady, FmuInputs::Kinematics);
        c.guid = "{x}".into();
        c.v_low = 0.25;
        assert_eq!(FmuConfig::from_toml_str(&c.to_toml()).unwrap(), c);
        assert!(FmuConfig::from_toml_str("model = \"general\"\nfoo = 1").is_err());
    }
}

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

fn var(
    name: &'static str,
    vr: u32,
    causality: Causality,
    unit: Option<&'static str>,
    description: &'static str,
    start: Option<f64>,
    role: Role,
) -> Variable {
    Variable {
        name,
        vr,
        kind: Kind::Real,
        causality,
        unit,
        description,
        start,
        role,
    }
}

/// The inputs of `config` (start values: rolling at 10 m/s, no slip).
fn inputs(config: &FmuConfig, tire: &Tire) -> Vec<Variable> {
    use Causality::Input as I;
    match config.inputs {
        FmuInputs::Slips => vec![
            var(
                "sigma_x",
                1,
                I,
                None,
                "Longitudinal theoretical slip (11.25): > 0 braking",
                Some(0.0),
                Role::Slip(0),
            ),
            var(
                "sigma_y",
                2,
                I,
                None,
                "Lateral theoretical slip (11.25): < 0 gives Fy > 0",
                Some(0.0),
                Role::Slip(1),
            ),
            var(
                "phi",
                3,
                I,
                Some("1/m"),
                "Spin slip (11.29)",
                Some(0.0),
                Role::Slip(2),
            ),
            var(
                "V_r",
                4,
                I,
                Some("m/s"),
                "Rolling speed (11.23); below v_low taken as v_low",
                Some(10.0),
                Role::RollingSpeed,
            ),
        ],
        FmuInputs::Kinematics => vec![
            var(
                "V_cx",
                11,
                I,
                Some("m/s"),
                "Travel velocity of the contact point C along the wheel's x (forward)",
                Some(10.0),
                Role::Kinematic(0),
            ),
            var(
                "V_cy",
                12,
                I,
                Some("m/s"),
                "Travel velocity of the contact point C along the wheel's y (left)",
                Some(0.0),
                Role::Kinematic(1),
            ),
            var(
                "omega",
                13,
                I,
                Some("rad/s"),
                "Spin rate of the wheel omega_c; V_r = omega r_r (2.68)",
                Some(10.0 / tire.rr),
                Role::Kinematic(2),
            ),
            var(
                "omega_z",
                14,
                I,
                Some("rad/s"),
                "Yaw rate of the wheel (2.65')",
                Some(0.0),
                Role::Kinematic(3),
            ),
            var(
                "gamma",
                15,
                I,
                Some("rad"),
                "Camber angle (2.65')",
                Some(0.0),
                Role::Kinematic(4),
            ),
        ],
    }
}

/// The outputs of `config`.
fn outputs(config: &FmuConfig) -> Vec<Variable> {
    use Causality::Output as O;
    let mut v = vec![
        var(
            "Fx",
            101,
            O,
            Some("N"),
            "Longitudinal force on the tire (11.72)",
            None,
            Role::Out(Out::Fx),
        ),
        var(
            "Fy",
            102,
            O,
            Some("N"),
            "Lateral force on the tire (11.72)",
            None,
            Role::Out(Out::Fy),
        ),
        var(
            "Mz",
            103,
            O,
            Some("N.m"),
            "Vertical moment about O (11.75)",
            None,
            Role::Out(Out::Mz),
        ),
        var(
            "MzD",
            104,
            O,
            Some("N.m"),
            "Vertical moment about the patch centre D (11.74)",
            None,
            Role::Out(Out::MzD),
        ),
        var(
            "rho_x",
            105,
            O,
            None,
            "Transient slip rho_x (11.33); steady model: sigma_x",
            None,
            Role::Out(Out::RhoX),
        ),
        var(
            "rho_y",
            106,
            O,
            None,
            "Transient slip rho_y (11.33); steady model: sigma_y",
            None,
            Role::Out(Out::RhoY),
        ),
        var(
            "adhesion_fraction",
            107,
            O,
            None,
            "Fraction of the patch area in adhesion",
            None,
            Role::Out(Out::Adhesion),
        ),
        var(
            "s",
            108,
            O,
            Some("m"),
            "Rolling distance (11.23) of the outputs (general transient: the last whole cell)",
            None,
            Role::Out(Out::Distance),
        ),
    ];
    if config.inputs == FmuInputs::Kinematics {
        v.extend([
            var(
                "sigma_x",
                111,
                O,
                None,
                "Longitudinal theoretical slip formed from the inputs (11.25)",
                None,
                Role::Out(Out::Slip(0)),
            ),
            var(
                "sigma_y",
                112,
                O,
                None,
                "Lateral theoretical slip formed from the inputs (11.25)",
                None,
                Role::Out(Out::Slip(1)),
            ),
            var(
                "phi",
                113,
                O,
                Some("1/m"),
                "Spin slip formed from the inputs (11.29)",
                None,
                Role::Out(Out::Slip(2)),
            ),
            var(
                "V_r",
                114,
                O,
                Some("m/s"),
                "Rolling speed omega r_r (2.68)",
                None,
                Role::Out(Out::RollingSpeed),
            ),
        ]);
    }
    v
}

/// The parameters of `config` for `tire` (start values: the tire's and the grid's).
fn parameters(config: &FmuConfig, tire: &Tire) -> Vec<Variable> {
    use Causality::Parameter as P;
    let t = |name, vr, unit, description, start| {
        var(
            name,
            vr,
            P,
            unit,
            description,
            Some(start),
            Role::Tire(name),
        )
    };
    let mut v = vec![
        t(
            "patch.a",
            201,
            Some("m"),
            "Half-length of the contact patch a",
            tire.a,
        ),
        t(
            "patch.b",
            202,
            Some("m"),
            "Half-width of the contact patch b",
            tire.b,
        ),
    ];
    if let Shape::Superellipse { n } = tire.shape {
        v.push(t("patch.n", 203, None, "Superellipse exponent n (> 2)", n));
    }
    v.extend([
        t(
            "pressure.p0",
            204,
            Some("Pa"),
            "Peak of the parabolic pressure (11.3)",
            tire.p0,
        ),
        t(
            "friction.mu0",
            205,
            None,
            "Static friction coefficient (11.19)",
            tire.mu0,
        ),
        t(
            "friction.chi",
            206,
            None,
            "mu0 = (1 + chi) mu1 (11.19)",
            tire.chi,
        ),
        t(
            "tread.kx",
            207,
            Some("N/m3"),
            "Longitudinal bristle stiffness (11.21)",
            tire.kx,
        ),
        t(
            "tread.ky",
            208,
            Some("N/m3"),
            "Lateral bristle stiffness (11.21)",
            tire.ky,
        ),
        t(
            "carcass.wx",
            209,
            Some("N/m"),
            "Longitudinal carcass stiffness (11.14)",
            tire.wx,
        ),
        t(
            "carcass.wy",
            210,
            Some("N/m"),
            "Lateral carcass stiffness (11.14)",
            tire.wy,
        ),
        t("wheel.rr", 211, Some("m"), "Rolling radius (2.68)", tire.rr),
        t(
            "wheel.eps_r",
            212,
            None,
            "Camber reduction factor (2.68), in [0, 1)",
            tire.eps_r,
        ),
        t(
            "wheel.c_r",
            213,
            Some("m"),
            "Lateral offset of D from O in Mz (11.75)",
            tire.c_r,
        ),
        var(
            "v_low",
            220,
            P,
            Some("m/s"),
            "Below this rolling speed the model rolls at v_low (the low-speed rule)",
            Some(config.v_low),
            Role::VLow,
        ),
        var(
            "Fz",
            250,
            Causality::CalculatedParameter,
            Some("N"),
            "Vertical load of the pressure (11.6)",
            None,
            Role::Fz,
        ),
    ]);
    let int = |name, vr, description, start: usize, i| Variable {
        kind: Kind::Integer,
        ..var(
            name,
            vr,
            P,
            None,
            description,
            Some(start as f64),
            Role::Grid(i),
        )
    };
    v.push(int(
        "grid.panels",
        301,
        "Uniform panels across the patch width",
        config.panels,
        0,
    ));
    v.push(int(
        "grid.nodes",
        302,
        "Gauss-Legendre lines per panel",
        config.nodes,
        1,
    ));
    match config.model {
        FmuModel::General => {
            v.push(int(
                "grid.cells",
                303,
                "Cells along the patch length 2a (the step of s)",
                config.cells,
                2,
            ));
            v.push(Variable {
                kind: Kind::Boolean,
                ..var(
                    "from_steady",
                    401,
                    P,
                    None,
                    "Start from the steady state at the first input (else the undeformed tire)",
                    Some(f64::from(u8::from(config.from_steady))),
                    Role::FromSteady,
                )
            });
        }
        FmuModel::Steady => {
            v.push(int(
                "grid.steps",
                303,
                "Sliding steps per line length",
                config.cells,
                2,
            ));
        }
    }
    v
}

/// Every variable of an FMU of `tire` with `config`, in the description's order (inputs,
/// outputs, parameters).
pub fn variables(config: &FmuConfig, tire: &Tire) -> Vec<Variable> {
    let mut v = inputs(config, tire);
    v.extend(outputs(config));
    v.extend(parameters(config, tire));
    v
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

/// 64-bit FNV-1a of `bytes`.
fn fnv1a(bytes: &[u8], seed: u64) -> u64 {
    bytes.iter().fold(seed, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    })
}

/// A GUID made of the hash of `text`: the same description gives the same GUID.
fn guid_of(text: &str) -> String {
    let a = fnv1a(text.as_bytes(), 0xcbf2_9ce4_8422_2325);
    let b = fnv1a(text.as_bytes(), a ^ 0x9e37_79b9_7f4a_7c15);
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

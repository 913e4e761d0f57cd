//! [`Instance`]: one FMU instance's variables, phase and model, behind the FMI 2.0 calls.

use super::{variables, Causality, FmuConfig, FmuInputs, FmuModel, Kind, Out, Role, Variable};
use crate::model::Tire;
use crate::slip::Slip;
use crate::steady::Discretization;
use crate::transient::general::{GeneralOutput, GeneralState, Start};

/// Where an instance is in the FMI 2.0 Co-Simulation state machine (sect. 4.2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Phase {
    /// After `fmi2Instantiate` (or `fmi2Reset`): parameters and inputs may be set.
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    Initialization,
    /// Initialized: `fmi2DoStep` advances it.
    StepComplete,
    /// After `fmi2Terminate`.
    Terminated,
}

/// The model an initialized instance advances.
#[derive(Debug, Clone)]
enum Sim {
    /// The general transient's state.
    General(Box<GeneralState>),
    /// The steady model: the tire, its grid and the distance rolled (m).
    Steady {
        tire: Box<Tire>,
        disc: Discretization,
        s: f64,
    },
}

/// A saved state of an [`Instance`] (`fmi2GetFMUstate`): set it back with
/// [`Instance::restore`] and the instance goes on with the same bits.
#[derive(Debug, Clone)]
pub struct Saved {
    values: Vec<f64>,
    time: f64,
    phase: Phase,
    sim: Option<Sim>,
}

/// One FMU instance: the values of its variables, its phase, and the model (built from the
/// parameters at `fmi2ExitInitializationMode`). Every method returns its refusal as a
/// message for the master's logger, and leaves the instance as it was.
#[derive(Debug, Clone)]
pub struct Instance {
    config: FmuConfig,
    base: Tire,
    vars: Vec<Variable>,
    /// (value reference, kind) → index into `vars`, sorted.
    index: Vec<(u32, u8, usize)>,
    values: Vec<f64>,
    phase: Phase,
    time: f64,
    sim: Option<Sim>,
}

/// The first bytes of [`Instance::serialize`].
const MAGIC: &[u8; 16] = b"bristle-fmu-st1\0";

fn kind_tag(k: Kind) -> u8 {
    match k {
        Kind::Real => 0,
        Kind::Integer => 1,
        Kind::Boolean => 2,
    }
}

fn kind_name(k: Kind) -> &'static str {
    match k {
        Kind::Real => "Real",
        Kind::Integer => "Integer",
        Kind::Boolean => "Boolean",
    }
}

/// The slips (σx, σy, φ in 1/m), the rolling speed V_r and the speed the model rolls at,
/// V_eff = max(V_r, v_low) (m/s), of the kinematic inputs `k` = (V_cx, V_cy in m/s, ω_c, ω_z
/// in rad/s, γ in rad) on `tire`: V_r = ω_c r_r (2.68), σ = (V_c − V_r)/V_eff (11.25),
/// φ = −(ω_z + ω_c sin γ (1 − ε_r))/V_eff (11.29, 2.65').
pub fn slips_from_kinematics(tire: &Tire, v_low: f64, k: [f64; 5]) -> ([f64; 3], f64, f64) {
    let [vcx, vcy, omega, omega_z, gamma] = k;
    let v_r = omega * tire.rr;
    let v_eff = v_r.max(v_low);
    let slip = [
        (vcx - v_r) / v_eff,
        vcy / v_eff,
        -(omega_z + omega * gamma.sin() * (1.0 - tire.eps_r)) / v_eff,
    ];
    (slip, v_r, v_eff)
}

/// A model's refusal as the FMU's message: a slip input named by its FMU variable
/// (`sigma_x`, `sigma_y`, `phi`) instead of the library's `sx`, `sy`, `phi (1/m)`.
fn slip_message(e: crate::Error) -> String {
    match e {
        crate::Error::InvalidInput {
            name,
            value,
            allowed,
        } => {
            let name = match name.as_str() {
                "sx" => "sigma_x".to_string(),
                "sy" => "sigma_y".to_string(),
                n if n.starts_with("phi") => "phi".to_string(),
                _ => name,
            };
            crate::Error::InvalidInput {
                name,
                value,
                allowed,
            }
            .to_string()
        }
        e => e.to_string(),
    }
}

impl Instance {
    /// An instance of the FMU written with `config` for the tire of the parameter file
    /// `params` (its text, as in the FMU's resources); refused for a file that does not
    /// give a valid tire.
    pub fn new(config: FmuConfig, params: &str) -> Result<Instance, String> {
        let base = Tire::from_toml_str(params, super::PARAMS_FILE).map_err(|e| e.to_string())?;
        let vars = variables(&config, &base);
        let mut index: Vec<(u32, u8, usize)> = vars
            .iter()
            .enumerate()
            .map(|(i, v)| (v.vr, kind_tag(v.kind), i))
            .collect();
        index.sort_unstable();
        let values = vars.iter().map(|v| v.start.unwrap_or(0.0)).collect();
        let mut inst = Instance {
            config,
            base,
            vars,
            index,
            values,
            phase: Phase::Instantiated,
            time: 0.0,
            sim: None,
        };
        let fz = inst.base.fz();
        inst.set_role(Role::Fz, fz);
        Ok(inst)
    }

    /// The phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The communication time reached, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The variables, in the description's order.
    pub fn variables(&self) -> &[Variable] {
        &self.vars
    }

    fn find(&self, vr: u32, kind: Kind) -> Result<usize, String> {
        let tag = kind_tag(kind);
        self.index
            .binary_search_by(|&(r, k, _)| (r, k).cmp(&(vr, tag)))
            .map(|p| self.index[p].2)
            .map_err(|_| format!("no {} variable has value reference {vr}", kind_name(kind)))
    }

    fn role(&self, role: Role) -> f64 {
        self.vars
            .iter()
            .position(|v| v.role == role)
            .map_or(0.0, |i| self.values[i])
    }

    fn set_role(&mut self, role: Role, value: f64) {
        if let Some(i) = self.vars.iter().position(|v| v.role == role) {
            self.values[i] = value;
        }
    }

    /// The value of the variable `vr` of type `kind` (integers and booleans as f64).
    pub fn get(&self, vr: u32, kind: Kind) -> Result<f64, String> {
        Ok(self.values[self.find(vr, kind)?])
    }

    /// Sets the variable `vr` of type `kind`: inputs at any time before `fmi2Terminate`
    /// (finite), parameters before initialization ends (checked when it ends); outputs and
    /// calculated parameters are refused.
    pub fn set(&mut self, vr: u32, kind: Kind, value: f64) -> Result<(), String> {
        let i = self.find(vr, kind)?;
        let v = &self.vars[i];
        match v.causality {
            Causality::Output | Causality::CalculatedParameter => {
                return Err(format!(
                    "`{}` is computed by the FMU and cannot be set",
                    v.name
                ))
            }
            Causality::Parameter if self.phase > Phase::Initialization => {
                return Err(format!(
                    "`{}` is a fixed parameter: set it before fmi2ExitInitializationMode",
                    v.name
                ))
            }
            _ if self.phase == Phase::Terminated => {
                return Err(format!("`{}` set after fmi2Terminate", v.name))
            }
            _ => {}
        }
        if !value.is_finite() {
            return Err(format!("`{}` = {value}: allowed a finite number", v.name));
        }
        self.values[i] = value;
        Ok(())
    }

    /// `fmi2SetupExperiment`: the communication time starts at `t` (s); the rolling
    /// distance starts at 0 there.
    pub fn set_start_time(&mut self, t: f64) -> Result<(), String> {
        if self.phase != Phase::Instantiated {
            return Err(format!("fmi2SetupExperiment in phase {:?}", self.phase));
        }
        self.time = t;
        Ok(())
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization(&mut self) -> Result<(), String> {
        if self.phase != Phase::Instantiated {
            return Err(format!(
                "fmi2EnterInitializationMode in phase {:?}",
                self.phase
            ));
        }
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: the tire and the grid from the parameters, checked
    /// (the message names the parameter and its range), the model at time 0 with the
    /// inputs set so far, its outputs.
    pub fn exit_initialization(&mut self) -> Result<(), String> {
        if self.phase != Phase::Initialization {
            return Err(format!(
                "fmi2ExitInitializationMode in phase {:?}",
                self.phase
            ));
        }
        let sim = self.build()?;
        self.sim = Some(sim);
        self.phase = Phase::StepComplete;
        self.publish_initial();
        Ok(())
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), String> {
        if self.phase != Phase::StepComplete {
            return Err(format!("fmi2Terminate in phase {:?}", self.phase));
        }
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// `fmi2Reset`: back to the state after `fmi2Instantiate`, every variable at its start.
    pub fn reset(&mut self) {
        let vars = std::mem::take(&mut self.vars);
        self.values = vars.iter().map(|v| v.start.unwrap_or(0.0)).collect();
        self.vars = vars;
        let fz = self.base.fz();
        self.set_role(Role::Fz, fz);
        self.phase = Phase::Instantiated;
        self.time = 0.0;
        self.sim = None;
    }

    /// The tire of the parameters' values, checked.
    fn tire(&self) -> Result<Tire, String> {
        let mut t = self.base.clone();
        for (v, &x) in self.vars.iter().zip(&self.values) {
            if let Role::Tire(key) = v.role {
                *super::tire_value(&mut t, key) = x;
            }
        }
        // The load model scales the file's tire with the load; the FMU's load is fixed by
        // its p0 (its output Fz).
        t.load = None;
        t.validate().map_err(|e| e.to_string())?;
        Ok(t)
    }

    /// The grid parameter `i` (0 panels, 1 nodes, 2 cells or steps).
    fn grid(&self, i: usize) -> Result<usize, String> {
        let (name, v) = self
            .vars
            .iter()
            .zip(&self.values)
            .find(|(v, _)| v.role == Role::Grid(i))
            .map(|(v, &x)| (v.name, x))
            .expect("the three grid parameters are in every table");
        let (lo, hi) = match i {
            0 => (1.0, 4096.0),
            1 => (1.0, 64.0),
            _ => (2.0, 1e6),
        };
        if v >= lo && v <= hi {
            Ok(v as usize)
        } else {
            Err(format!(
                "`{name}` = {v}: allowed an integer in [{lo}, {hi}]"
            ))
        }
    }

    fn v_low(&self) -> Result<f64, String> {
        let v = self.role(Role::VLow);
        if v > 0.0 && v <= 100.0 {
            Ok(v)
        } else {
            Err(format!("`v_low` = {v}: allowed a speed in (0, 100] m/s"))
        }
    }

    /// The lines (and, for the steady model, its steps) and the cells of the grid
    /// parameters, checked.
    fn disc(&self) -> Result<(Discretization, usize), String> {
        let (panels, nodes, cells) = (self.grid(0)?, self.grid(1)?, self.grid(2)?);
        let mut disc = Discretization {
            panels,
            nodes,
            ..Discretization::default()
        };
        if self.config.model == FmuModel::Steady {
            disc.steps = cells;
            disc.estimate = false;
        }
        disc.validate().map_err(|e| e.to_string())?;
        Ok((disc, cells))
    }

    /// The model from the parameters and the current inputs.
    fn build(&self) -> Result<Sim, String> {
        let tire = self.tire()?;
        let (disc, cells) = self.disc()?;
        let (slip, _, _) = self.inputs_now(&tire)?;
        match self.config.model {
            FmuModel::General => {
                let start = match self.role(Role::FromSteady) != 0.0 {
                    true => Start::Steady,
                    false => Start::Undeformed,
                };
                let state = GeneralState::new(&tire, &disc, cells, start, slip)
                    .map_err(|e| e.to_string())?;
                Ok(Sim::General(Box::new(state)))
            }
            FmuModel::Steady => Ok(Sim::Steady {
                tire: Box::new(tire),
                disc,
                s: 0.0,
            }),
        }
    }

    /// The slips (σx, σy, φ), the rolling speed V_r and V_eff = max(V_r, v_low) of the
    /// current inputs.
    fn inputs_now(&self, tire: &Tire) -> Result<([f64; 3], f64, f64), String> {
        let v_low = self.v_low()?;
        Ok(match self.config.inputs {
            FmuInputs::Slips => {
                let slip = [0, 1, 2].map(|i| self.role(Role::Slip(i)));
                let v_r = self.role(Role::RollingSpeed);
                (slip, v_r, v_r.max(v_low))
            }
            FmuInputs::Kinematics => {
                let k = [0, 1, 2, 3, 4].map(|i| self.role(Role::Kinematic(i)));
                slips_from_kinematics(tire, v_low, k)
            }
        })
    }

    fn sim_tire(&self) -> &Tire {
        match &self.sim {
            Some(Sim::General(s)) => s.tire(),
            Some(Sim::Steady { tire, .. }) => tire,
            None => &self.base,
        }
    }

    /// The outputs after initialization: the general state's at s = 0, the steady solve at
    /// the first inputs.
    fn publish_initial(&mut self) {
        let tire = self.sim_tire().clone();
        let Ok((slip, v_r, _)) = self.inputs_now(&tire) else {
            return;
        };
        self.set_role(Role::Fz, tire.fz());
        match &self.sim {
            Some(Sim::General(s)) => {
                let o = s.output();
                self.publish_general(&o, slip, v_r);
            }
            Some(Sim::Steady { disc, .. }) => {
                let disc = *disc;
                // Checked by the step; at initialization an out-of-range slip leaves 0.
                if let Ok(r) = Slip::checked(slip[0], slip[1], slip[2])
                    .and_then(|sl| crate::steady::solve(&tire, &sl, &disc))
                {
                    self.publish_steady(&r, slip, v_r, 0.0);
                }
            }
            None => {}
        }
    }

    fn publish_general(&mut self, o: &GeneralOutput, slip: [f64; 3], v_r: f64) {
        let outs = [
            (Out::Fx, o.f[0]),
            (Out::Fy, o.f[1]),
            (Out::Mz, o.mz),
            (Out::MzD, o.mz_d),
            (Out::RhoX, o.rho[0]),
            (Out::RhoY, o.rho[1]),
            (Out::Adhesion, o.adhesion_fraction),
            (Out::Distance, o.s),
        ];
        self.publish(&outs, slip, v_r);
    }

    fn publish_steady(
        &mut self,
        r: &crate::steady::SteadyResult,
        slip: [f64; 3],
        v_r: f64,
        s: f64,
    ) {
        let outs = [
            (Out::Fx, r.fx),
            (Out::Fy, r.fy),
            (Out::Mz, r.mz),
            (Out::MzD, r.mz_d),
            (Out::RhoX, slip[0]),
            (Out::RhoY, slip[1]),
            (Out::Adhesion, r.adhesion_fraction),
            (Out::Distance, s),
        ];
        self.publish(&outs, slip, v_r);
    }

    fn publish(&mut self, outs: &[(Out, f64)], slip: [f64; 3], v_r: f64) {
        for &(o, x) in outs {
            self.set_role(Role::Out(o), x);
        }
        for (i, &x) in slip.iter().enumerate() {
            self.set_role(Role::Out(Out::Slip(i)), x);
        }
        self.set_role(Role::Out(Out::RollingSpeed), v_r);
    }

    /// `fmi2DoStep(t, dt)`: the inputs held over [t, t + dt] (a zero-order hold); the general
    /// transient rolls ds = V_eff·dt ([`GeneralState::step`]: whole cells advanced, the
    /// remainder carried; the outputs at the last whole cell), the steady model is solved at
    /// the inputs. A refused input (named, with its range) leaves the state as it was.
    pub fn do_step(&mut self, t: f64, dt: f64) -> Result<(), String> {
        if self.phase != Phase::StepComplete {
            return Err(format!("fmi2DoStep in phase {:?}", self.phase));
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(format!(
                "communicationStepSize = {dt}: allowed a finite step > 0 s"
            ));
        }
        if !t.is_finite() {
            return Err(format!(
                "currentCommunicationPoint = {t}: allowed a finite time"
            ));
        }
        let (slip, v_r, v_eff) = self.inputs_now(self.sim_tire())?;
        let ds = v_eff * dt;
        match self.sim.as_mut() {
            Some(Sim::General(state)) => {
                let o = state.step(ds, slip).map_err(slip_message)?;
                self.publish_general(&o, slip, v_r);
            }
            Some(Sim::Steady { tire, disc, s }) => {
                let sl = Slip::checked(slip[0], slip[1], slip[2]).map_err(slip_message)?;
                let r = crate::steady::solve(tire, &sl, disc).map_err(slip_message)?;
                *s += ds;
                let s = *s;
                self.publish_steady(&r, slip, v_r, s);
            }
            None => return Err("fmi2DoStep before initialization".into()),
        }
        self.time = t + dt;
        Ok(())
    }

    /// The state now (`fmi2GetFMUstate`).
    pub fn save(&self) -> Saved {
        Saved {
            values: self.values.clone(),
            time: self.time,
            phase: self.phase,
            sim: self.sim.clone(),
        }
    }

    /// Sets a saved state back (`fmi2SetFMUstate`); refused for one of another FMU.
    pub fn restore(&mut self, saved: &Saved) -> Result<(), String> {
        if saved.values.len() != self.values.len() {
            return Err("the FMU state is of another FMU (its variables differ)".into());
        }
        self.values.clone_from(&saved.values);
        self.time = saved.time;
        self.phase = saved.phase;
        self.sim.clone_from(&saved.sim);
        Ok(())
    }

    /// A saved state as bytes (`fmi2SerializeFMUstate`): little-endian, a header naming the
    /// format, the variables' values, the time, the phase and the model's state
    /// ([`GeneralState::state_bytes`]).
    pub fn serialize(&self, saved: &Saved) -> Vec<u8> {
        let mut b = MAGIC.to_vec();
        b.push(match saved.phase {
            Phase::Instantiated => 0,
            Phase::Initialization => 1,
            Phase::StepComplete => 2,
            Phase::Terminated => 3,
        });
        b.extend_from_slice(&saved.time.to_le_bytes());
        b.extend_from_slice(&(saved.values.len() as u64).to_le_bytes());
        for v in &saved.values {
            b.extend_from_slice(&v.to_le_bytes());
        }
        match &saved.sim {
            None => b.push(0),
            Some(Sim::General(s)) => {
                b.push(1);
                b.extend_from_slice(&s.state_bytes());
            }
            Some(Sim::Steady { s, .. }) => {
                b.push(2);
                b.extend_from_slice(&s.to_le_bytes());
            }
        }
        b
    }

    /// The saved state of [`Instance::serialize`]'s bytes (`fmi2DeSerializeFMUstate`),
    /// its model rebuilt from the saved parameters; refused for bytes of another format or
    /// FMU, or a damaged copy.
    pub fn deserialize(&self, bytes: &[u8]) -> Result<Saved, String> {
        let bad = |what: &str| format!("the serialized FMU state is not bristle's: {what}");
        let mut r = Reader { b: bytes, at: 0 };
        if r.take(16).ok_or_else(|| bad("too short"))? != MAGIC {
            return Err(bad("another format or version"));
        }
        let phase = match r.take(1).ok_or_else(|| bad("cut"))?[0] {
            0 => Phase::Instantiated,
            1 => Phase::Initialization,
            2 => Phase::StepComplete,
            3 => Phase::Terminated,
            _ => return Err(bad("an unknown phase")),
        };
        let time = r.f64().ok_or_else(|| bad("cut"))?;
        let n = r.u64().ok_or_else(|| bad("cut"))?;
        if n != self.values.len() as u64 {
            return Err(bad("its variables are another FMU's"));
        }
        let values = (0..n)
            .map(|_| r.f64())
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(|| bad("cut"))?;
        let tag = r.take(1).ok_or_else(|| bad("cut"))?[0];
        let rest = &bytes[r.at..];
        let mut probe = self.clone();
        probe.values.clone_from(&values);
        let sim = match (tag, self.config.model) {
            (0, _) => None,
            (1, FmuModel::General) => {
                let tire = probe.tire()?;
                let (disc, cells) = probe.disc()?;
                let state =
                    GeneralState::restore(&tire, &disc, cells, rest).map_err(|e| e.to_string())?;
                Some(Sim::General(Box::new(state)))
            }
            (2, FmuModel::Steady) => {
                let tire = Box::new(probe.tire()?);
                let (disc, _) = probe.disc()?;
                let s = rest
                    .get(..8)
                    .and_then(|b| b.try_into().ok())
                    .map(f64::from_le_bytes)
                    .ok_or_else(|| bad("cut"))?;
                Some(Sim::Steady { tire, disc, s })
            }
            _ => return Err(bad("another model's state")),
        };
        Ok(Saved {
            values,
            time,
            phase,
            sim,
        })
    }
}

/// Little-endian reads from a byte slice.
struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Option<&[u8]> {
        let s = self.b.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }
    fn f64(&mut self) -> Option<f64> {
        Some(f64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::DEFAULT_PARAMS_TOML;

    const V: f64 = 20.0;

    fn vr_of(inst: &Instance, name: &str) -> u32 {
        inst.variables().iter().find(|v| v.name == name).unwrap().vr
    }

    fn set(inst: &mut Instance, name: &str, v: f64) -> Result<(), String> {
        let var = inst
            .variables()
            .iter()
            .find(|x| x.name == name)
            .unwrap()
            .clone();
        inst.set(var.vr, var.kind, v)
    }

    fn get(inst: &Instance, name: &str) -> f64 {
        inst.get(vr_of(inst, name), Kind::Real).unwrap()
    }

    /// A general-transient instance on a coarse grid (4 panels, 40 cells), initialized at
    /// σy = −0.1, φ = 2 /m, rolling at V.
    fn general(inputs: FmuInputs) -> Instance {
        let mut c = FmuConfig::new(FmuModel::General, inputs);
        (c.panels, c.cells) = (4, 40);
        let mut inst = Instance::new(c, DEFAULT_PARAMS_TOML).unwrap();
        if inputs == FmuInputs::Slips {
            set(&mut inst, "sigma_y", -0.1).unwrap();
            set(&mut inst, "phi", 2.0).unwrap();
            set(&mut inst, "V_r", V).unwrap();
        }
        inst.enter_initialization().unwrap();
        inst.exit_initialization().unwrap();
        inst
    }

    fn outputs(inst: &Instance) -> Vec<f64> {
        [
            "Fx",
            "Fy",
            "Mz",
            "MzD",
            "rho_x",
            "rho_y",
            "adhesion_fraction",
            "s",
        ]
        .map(|n| get(inst, n))
        .to_vec()
    }

    #[test]
    fn a_step_of_whole_cells_is_the_stepping_api_s() {
        let mut inst = general(FmuInputs::Slips);
        let disc = Discretization {
            panels: 4,
            ..Discretization::default()
        };
        let tire = Tire::default();
        let mut st =
            GeneralState::new(&tire, &disc, 40, Start::Undeformed, [0.0, -0.1, 2.0]).unwrap();
        let h = st.cell();
        for k in 0..30 {
            let sx = if k < 10 { 0.0 } else { 0.05 };
            set(&mut inst, "sigma_x", sx).unwrap();
            inst.do_step(k as f64 * 2.0 * h / V, 2.0 * h / V).unwrap();
            let o = st.step(2.0 * h, [sx, -0.1, 2.0]).unwrap();
            let want = [
                o.f[0],
                o.f[1],
                o.mz,
                o.mz_d,
                o.rho[0],
                o.rho[1],
                o.adhesion_fraction,
                o.s,
            ];
            assert_eq!(outputs(&inst), want.to_vec(), "step {k}");
        }
        assert!(get(&inst, "Fx") < 0.0 && get(&inst, "Fy") > 0.0);
    }

    #[test]
    fn a_saved_state_continues_like_the_uninterrupted_run_in_memory_and_as_bytes() {
        let mut inst = general(FmuInputs::Slips);
        let step = |inst: &mut Instance, k: usize| {
            set(inst, "sigma_x", 0.02 * (k as f64 * 0.3).sin()).unwrap();
            inst.do_step(k as f64 * 1e-4, 1e-4).unwrap();
            outputs(inst)
        };
        for k in 0..7 {
            step(&mut inst, k);
        }
        let saved = inst.save();
        let bytes = inst.serialize(&saved);
        let straight: Vec<Vec<f64>> = (7..20).map(|k| step(&mut inst, k)).collect();
        inst.restore(&saved).unwrap();
        let again: Vec<Vec<f64>> = (7..20).map(|k| step(&mut inst, k)).collect();
        assert_eq!(straight, again);
        let mut fresh = general(FmuInputs::Slips);
        let back = fresh.deserialize(&bytes).unwrap();
        fresh.restore(&back).unwrap();
        assert_eq!(fresh.time(), saved.time);
        let thawed: Vec<Vec<f64>> = (7..20).map(|k| step(&mut fresh, k)).collect();
        assert_eq!(straight, thawed);
        // A damaged copy, a cut one and another format are refused.
        let mut bad = bytes.clone();
        bad[3] ^= 1;
        assert!(fresh
            .deserialize(&bad)
            .unwrap_err()
            .contains("another format"));
        assert!(fresh.deserialize(&bytes[..bytes.len() / 2]).is_err());
    }

    #[test]
    fn bad_parameters_and_inputs_are_refused_naming_them() {
        let c = FmuConfig::new(FmuModel::General, FmuInputs::Slips);
        let mut inst = Instance::new(c.clone(), DEFAULT_PARAMS_TOML).unwrap();
        set(&mut inst, "tread.kx", -3e7).unwrap();
        inst.enter_initialization().unwrap();
        let e = inst.exit_initialization().unwrap_err();
        assert!(e.contains("tread.kx") && e.contains("[1e3, 1e13]"), "{e}");
        let mut inst = Instance::new(c, DEFAULT_PARAMS_TOML).unwrap();
        let e = set(&mut inst, "sigma_x", f64::NAN).unwrap_err();
        assert!(e.contains("sigma_x") && e.contains("finite"), "{e}");
        let panels = inst
            .variables()
            .iter()
            .find(|v| v.name == "grid.panels")
            .unwrap()
            .vr;
        inst.set(panels, Kind::Integer, 0.0).unwrap();
        inst.enter_initialization().unwrap();
        let e = inst.exit_initialization().unwrap_err();
        assert!(e.contains("grid.panels"), "{e}");
        let mut inst = general(FmuInputs::Slips);
        assert!(set(&mut inst, "Fx", 1.0).unwrap_err().contains("computed"));
        assert!(set(&mut inst, "patch.a", 0.1)
            .unwrap_err()
            .contains("fixed parameter"));
        set(&mut inst, "sigma_x", 1e7).unwrap();
        let before = outputs(&inst);
        let e = inst.do_step(0.0, 1e-3).unwrap_err();
        assert!(
            e.contains("σx") || e.contains("sx") || e.contains("sigma"),
            "{e}"
        );
        assert_eq!(outputs(&inst), before);
        assert!(inst
            .do_step(0.0, 0.0)
            .unwrap_err()
            .contains("communicationStepSize"));
        assert!(inst.get(9999, Kind::Real).unwrap_err().contains("9999"));
    }

    #[test]
    fn the_kinematic_slips_are_the_chapter_s_and_stay_finite_at_low_speed() {
        let tire = Tire {
            eps_r: 0.2,
            ..Tire::default()
        };
        // Braking at 20 m/s with a wheel 5 % slow, a yaw rate and camber.
        let omega = 0.95 * 20.0 / tire.rr;
        let (s, v_r, v_eff) = slips_from_kinematics(&tire, 0.5, [20.0, -1.0, omega, 0.3, 0.05]);
        let vr = omega * tire.rr;
        assert_eq!((v_r, v_eff), (vr, vr));
        assert_eq!(s[0], (20.0 - vr) / vr);
        assert_eq!(s[1], -1.0 / vr);
        assert_eq!(s[2], -(0.3 + omega * 0.05f64.sin() * 0.8) / vr);
        assert!(s[0] > 0.0);
        // A locked wheel: the slip of its sliding velocity over v_low; a standstill: none.
        let (s, _, v_eff) = slips_from_kinematics(&tire, 0.5, [10.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!((s[0], v_eff), (20.0, 0.5));
        let (s, _, _) = slips_from_kinematics(&tire, 0.5, [0.0; 5]);
        assert_eq!(s, [0.0; 3]);
    }

    #[test]
    fn a_locked_wheel_slides_with_the_kinetic_friction_force() {
        let mut inst = general(FmuInputs::Kinematics);
        set(&mut inst, "V_cx", 10.0).unwrap();
        set(&mut inst, "omega", 0.0).unwrap();
        // 0.4 s at v_low = 0.5 m/s: 0.2 m, more than the patch length 0.15 m.
        for k in 0..400 {
            inst.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        }
        let tire = Tire::default();
        let fz = get(&inst, "Fz");
        assert_eq!(fz, tire.fz());
        assert!(get(&inst, "adhesion_fraction") < 1e-9);
        let fx = get(&inst, "Fx");
        assert!(
            (fx + tire.mu1() * fz).abs() < 0.01 * fz,
            "Fx {fx}, μ1 Fz {}",
            tire.mu1() * fz
        );
        assert_eq!(get(&inst, "sigma_x"), 20.0);
        // Brought to a standstill, the forces relax (over the relaxation length, rolled at
        // v_low: 1 s is 0.5 m) and stay finite.
        set(&mut inst, "V_cx", 0.0).unwrap();
        for k in 0..1000 {
            inst.do_step(0.4 + k as f64 * 1e-3, 1e-3).unwrap();
        }
        assert!(outputs(&inst).iter().all(|x| x.is_finite()));
        // Measured: 484 N after 0.2 m, 38 N after 0.5 m (a relaxation length ~0.12 m).
        assert!(get(&inst, "Fx").abs() < 0.02 * fz, "{}", get(&inst, "Fx"));
    }

    #[test]
    fn the_steady_model_is_the_steady_solve_at_each_step() {
        let c = FmuConfig::new(FmuModel::Steady, FmuInputs::Slips);
        let mut inst = Instance::new(c, DEFAULT_PARAMS_TOML).unwrap();
        inst.enter_initialization().unwrap();
        inst.exit_initialization().unwrap();
        set(&mut inst, "sigma_x", 0.05).unwrap();
        set(&mut inst, "sigma_y", -0.05).unwrap();
        inst.do_step(0.0, 1e-3).unwrap();
        let disc = Discretization {
            estimate: false,
            ..Discretization::default()
        };
        let r =
            crate::steady::solve(&Tire::default(), &Slip::new(0.05, -0.05, 0.0), &disc).unwrap();
        assert_eq!(
            outputs(&inst),
            vec![
                r.fx,
                r.fy,
                r.mz,
                r.mz_d,
                0.05,
                -0.05,
                r.adhesion_fraction,
                10.0 * 1e-3
            ]
        );
        let bytes = inst.serialize(&inst.save());
        let back = inst.deserialize(&bytes).unwrap();
        inst.restore(&back).unwrap();
        assert_eq!(get(&inst, "s"), 0.01);
    }
}

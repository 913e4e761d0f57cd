//! A transient run as one typed value ([`Request`]: which models, what drives them, the
//! rolling distance, the grid, the solve options), checked once ([`Request::plan`]) before
//! any output is claimed, and run by one function ([`Request::run`]) for every front door:
//! the command line (`bristle transient`) and Python (`bristle.transient`) build a request
//! and call the same code.

use super::engine::{plan_models, Engine, Models, Plan};
use super::general::{self, GeneralTrace, History, Span, Start};
use super::sweep::{self, Harmonic};
use super::{full_patch, single, Direction, Input, Model, Trace};
use crate::error::{Error, Result};
use crate::limits;
use crate::model::Tire;
use crate::options::SolveOptions;
use crate::steady::Discretization;

/// Most cells along the patch (Δs = 2a/cells).
pub const MAX_CELLS: usize = 100_000;
/// Fewest cells along the patch.
pub const MIN_CELLS: usize = 8;

/// What drives a transient run.
#[derive(Debug, Clone, PartialEq)]
pub enum Drive {
    /// One slip history: σx(s), σy(s) (both: combined slip, the single-point models and the
    /// general transient) and, for the general transient only, φ(s), its start and the
    /// distances of its field snapshots (m).
    History {
        /// The inputs.
        history: History,
        /// The general transient's initial state.
        start: Start,
        /// Distances (m) at which the general transient writes its field.
        snapshots: Vec<f64>,
    },
    /// A batch of step heights in one direction (one trace per height and model); the spin
    /// `phi` (1/m) held for the general transient.
    Steps {
        /// The direction.
        dir: Direction,
        /// The step heights.
        heights: Vec<f64>,
        /// The spin of the general transient, 1/m.
        phi: Option<f64>,
    },
    /// Sine inputs σ = offset + σ0 sin(2π s/L) in one direction for every amplitude σ0 and
    /// wavelength L (m): the first harmonic of the force per pair; the spin `phi` (1/m) held
    /// for the general transient.
    Sweep(SineSweep),
}

/// The sines of a sweep: σ = offset + σ0 sin(2π s/L) in one direction for every amplitude σ0
/// and wavelength L (m); the spin `phi` (1/m) held for the general transient.
#[derive(Debug, Clone, PartialEq)]
pub struct SineSweep {
    /// The direction.
    pub dir: Direction,
    /// The amplitudes σ0 (non-zero).
    pub amplitudes: Vec<f64>,
    /// The wavelengths L, m.
    pub wavelengths: Vec<f64>,
    /// The mean value of the input.
    pub offset: f64,
    /// The spin of the general transient, 1/m.
    pub phi: Option<f64>,
}

impl SineSweep {
    /// The sine of the amplitude `amplitude` (its wavelength given case by case:
    /// [`sweep::Sine::at`]).
    pub fn sine(&self, amplitude: f64) -> sweep::Sine {
        sweep::Sine {
            dir: self.dir,
            amplitude,
            offset: self.offset,
            phi: self.phi,
        }
    }
}

/// A transient run: the models, their drive, the rolling distance (m), the cells along the
/// patch (Δs = 2a/cells) and the solve options (the single-point models' steady solves, the
/// general transient's lines, the engine of the batches).
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// Which models run.
    pub models: Models,
    /// What drives them.
    pub drive: Drive,
    /// Rolling distance, m (a sweep runs each wavelength over its own distance).
    pub distance: f64,
    /// Cells along the patch length 2a.
    pub cells: usize,
    /// The options of the solves.
    pub options: SolveOptions,
    /// The memory the run may keep (its traces, snapshots), bytes: estimated by
    /// [`Request::plan`] before anything runs ([`crate::limits`]).
    pub max_memory: f64,
}

/// The full patch's stress pattern: e(x) of the patch at a rolling distance (s, x, e), m.
pub type PatternSnapshot = (f64, Vec<f64>, Vec<f64>);

/// What a run gives.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// The general transient alone on one history: its whole trace (moments, adhesion,
    /// iterations, snapshots).
    General(GeneralTrace),
    /// One history through every planned model, in the plan's order, and the full patch's
    /// stress pattern (9 distances over 1.2 patch lengths) where it ran.
    Compare {
        /// One trace per model.
        traces: Vec<Trace>,
        /// The full patch's e(x) snapshots.
        pattern: Vec<PatternSnapshot>,
    },
    /// A step batch: (height, trace) for every model in the plan's order, heights inner.
    Steps(Vec<(f64, Trace)>),
    /// A sweep: (amplitude, model, the harmonics over the wavelengths), models inner.
    Sweep(Vec<(f64, Model, Vec<Harmonic>)>),
}

/// `s` seconds in words: "3 min", "2.5 h", "12 days".
fn duration_words(s: f64) -> String {
    match s {
        s if s < 3600.0 => format!("{:.0} min", s / 60.0),
        s if s < 86_400.0 => format!("{:.1} h", s / 3600.0),
        s => format!("{:.0} days", s / 86_400.0),
    }
}

/// Bytes a trace of `m` keeps a sample ([`crate::limits`]).
fn sample_bytes(m: Model) -> f64 {
    match m {
        Model::General => limits::GENERAL_SAMPLE_BYTES,
        _ => limits::TRACE_SAMPLE_BYTES,
    }
}

fn request_err(msg: &str) -> Error {
    Error::Request(msg.into())
}

impl Request {
    /// Whether this is the general transient alone on one history (its own output: moments,
    /// adhesion, snapshots; its own default lines, [`general::DEFAULT_PANELS`] panels).
    pub fn general_history(&self) -> bool {
        self.models == Models::One(Model::General) && matches!(self.drive, Drive::History { .. })
    }

    /// The discretization the run solves with: the general transient's lines for
    /// [`Request::general_history`], else the steady one (the general transient beside the
    /// other models takes at least [`general::DEFAULT_PANELS`] panels, [`general::lines_for`]).
    pub fn discretization(&self) -> Result<Discretization> {
        if self.general_history() {
            self.options.discretization_with(general::DEFAULT_PANELS)
        } else {
            self.options.discretization()
        }
    }

    /// The output step Δs = 2a/cells, m.
    pub fn step(&self, tire: &Tire) -> f64 {
        2.0 * tire.a / self.cells as f64
    }

    /// The request's distance and cells with the output step `h` (m).
    fn grid(&self, h: f64) -> super::Grid {
        super::Grid {
            distance: self.distance,
            h,
            cells: self.cells,
        }
    }

    /// Checks the whole request for `tire` (options, grid, inputs and their resolution by the
    /// grid, each model's assumptions) and plans its models; nothing is solved.
    pub fn plan(&self, tire: &Tire) -> Result<Plan> {
        tire.validate()?;
        let disc = self.discretization()?;
        if !(MIN_CELLS..=MAX_CELLS).contains(&self.cells) {
            return Err(Error::InvalidDiscretization {
                name: "cells",
                value: self.cells,
                allowed: "8 to 100000",
            });
        }
        match &self.drive {
            Drive::History {
                history,
                start,
                snapshots,
            } => self.plan_history(tire, &disc, history, *start, snapshots),
            Drive::Steps { dir, heights, phi } => {
                self.plan_steps(tire, &disc, (*dir, heights, *phi))
            }
            Drive::Sweep(sw) => self.plan_sweep(tire, &disc, sw),
        }
    }

    /// [`Request::plan`] of one history.
    fn plan_history(
        &self,
        tire: &Tire,
        disc: &Discretization,
        history: &History,
        start: Start,
        snapshots: &[f64],
    ) -> Result<Plan> {
        let h = self.step(tire);
        let general_only = self.models == Models::One(Model::General);
        let given = [&history.sx, &history.sy, &history.phi];
        if given.iter().all(|i| i.is_none()) {
            return Err(request_err(if general_only {
                "give the input: any of σx, σy, φ, or a whole history"
            } else {
                "give the input direction and value: σx or σy"
            }));
        }
        if !general_only
            && (history.phi.is_some() || start != Start::Undeformed || !snapshots.is_empty())
        {
            return Err(request_err(
                "the spin φ, a history, snapshots and the steady start belong to the \
                 general model (the whole patch with spin); the other models take σx and σy",
            ));
        }
        if !general_only && history.sx.is_none() && history.sy.is_none() {
            return Err(request_err("give the input direction and value: σx or σy"));
        }
        let samples = single::grid_steps(self.distance, h) as f64 + 1.0;
        if self.general_history() {
            // The general transient's own checks (the inputs and their resolution
            // by the grid among them, its snapshots' memory).
            let span = Span::new(self.distance, self.cells)
                .with_snapshots(snapshots)
                .with_max_memory(self.max_memory);
            general::prepare(tire, disc, history, span)?;
            limits::within(
                samples * limits::GENERAL_SAMPLE_BYTES,
                self.max_memory,
                &format!("the general transient's trace of {samples:.0} samples"),
                "a shorter distance or fewer cells",
            )?;
        } else {
            history.validate()?;
            for i in [&history.sx, &history.sy, &history.phi]
                .into_iter()
                .flatten()
            {
                single::check(i, self.distance, h)?;
            }
        }
        let combined = history.sx.is_some() && history.sy.is_some();
        let plan = plan_models(self.models, tire, combined)?;
        if !self.general_history() {
            let per_sample: f64 = plan.models.iter().map(|&m| sample_bytes(m)).sum();
            limits::within(
                per_sample * samples,
                self.max_memory,
                &format!("{} models x {samples:.0} samples", plan.models.len()),
                "fewer models, a shorter distance or fewer cells",
            )?;
        }
        Ok(plan)
    }

    /// [`Request::plan`] of a step batch.
    fn plan_steps(
        &self,
        tire: &Tire,
        disc: &Discretization,
        (dir, heights, phi): (Direction, &[f64], Option<f64>),
    ) -> Result<Plan> {
        let h = self.step(tire);
        if heights.is_empty() {
            return Err(request_err("a step batch needs at least one step height"));
        }
        self.check_phi()?;
        let plan = plan_models(self.models, tire, false)?;
        // The traces a batch keeps, estimated before anything runs.
        let samples = single::grid_steps(self.distance, h) + 1;
        let rows = heights.len() as f64 * plan.models.len() as f64 * samples as f64;
        limits::within(
            rows * limits::BATCH_ROW_BYTES,
            self.max_memory,
            &format!(
                "{} step heights x {} models x {samples} samples: {rows:.0} rows ({} of \
                 CSV)",
                heights.len(),
                plan.models.len(),
                limits::gb(rows * 70.0)
            ),
            "fewer heights, a shorter distance or fewer cells",
        )?;
        let lines = batch_lines(&plan, disc);
        for &v in heights {
            let step = Input::Step { sigma: v };
            single::check(&step, self.distance, h)?;
            let hist = History::along(dir, step, phi);
            self.prepare_case(tire, lines.as_ref(), &hist, self.distance)?;
        }
        Ok(plan)
    }

    /// [`Request::plan`] of a sine sweep.
    fn plan_sweep(&self, tire: &Tire, disc: &Discretization, sw: &SineSweep) -> Result<Plan> {
        let h = self.step(tire);
        if sw.amplitudes.contains(&0.0) {
            return Err(request_err("a sine sweep needs non-zero amplitudes"));
        }
        self.check_phi()?;
        let plan = plan_models(self.models, tire, false)?;
        self.check_sweep_memory(tire, &plan, sw)?;
        let lines = batch_lines(&plan, disc);
        for &amplitude in &sw.amplitudes {
            for &wavelength in &sw.wavelengths {
                let i = sw.sine(amplitude).at(wavelength);
                i.validate()?;
                let (distance, _) = sweep::sweep_distance(tire, wavelength, 4);
                single::check(&i, distance, h)?;
                let hist = History::along(sw.dir, i, sw.phi);
                self.prepare_case(tire, lines.as_ref(), &hist, distance)?;
            }
        }
        Ok(plan)
    }

    /// Says (through `say`) that a general-transient run on the CPU engine is estimated at
    /// more than a minute, with its estimate ([`general::estimated_cpu_seconds`]).
    /// A batch of `cases` over `distance` (m) each is estimated on the threads that share it.
    fn say_long_run(
        &self,
        tire: &Tire,
        disc: &Discretization,
        (engine, cases, distance): (&str, usize, f64),
        say: &mut dyn FnMut(String),
    ) {
        if engine != "cpu" {
            return;
        }
        let one = general::estimated_cpu_seconds(tire, disc, self.cells, distance);
        let threads = rayon::current_num_threads().clamp(1, cases.max(1));
        let est = one * cases as f64 / threads as f64;
        if est > 60.0 {
            let on = match cases {
                1 => "one core".to_string(),
                n if threads == 1 => format!("one thread for its {n} cases"),
                n => format!("{threads} threads for its {n} cases"),
            };
            say(format!(
                "the general transient's run is estimated at about {} on {on} ({} m in steps of \
                 2a/cells = {} m; the time grows as cells squared; Ctrl-C stops it with nothing \
                 written)",
                duration_words(est),
                crate::number::num(distance),
                crate::number::num(self.step(tire))
            ));
        }
    }

    /// [`Request::say_long_run`] for the general transient's sweep: every amplitude's batch
    /// runs its wavelengths to the longest one's distance.
    fn say_long_sweep(
        &self,
        tire: &Tire,
        disc: &Discretization,
        sw: &SineSweep,
        engine: &str,
        say: &mut dyn FnMut(String),
    ) {
        let longest = sweep::longest_distance(tire, &sw.wavelengths);
        let cases = sw.amplitudes.len() * sw.wavelengths.len();
        let lines = general::lines_for(disc);
        self.say_long_run(tire, &lines, (engine, cases, longest), say);
    }

    /// A sweep's memory: the traces of one batch at a time (an amplitude through one
    /// model): every wavelength's over the longest distance where the model runs as a batch
    /// (full patch, general), one a thread where the single-point models run in parallel.
    fn check_sweep_memory(&self, tire: &Tire, plan: &Plan, sw: &SineSweep) -> Result<()> {
        let h = self.step(tire);
        let longest = sweep::longest_distance(tire, &sw.wavelengths);
        let samples = single::grid_steps(longest, h) as f64 + 1.0;
        let waves = sw.wavelengths.len();
        for &m in &plan.models {
            let traces = match m {
                Model::FullPatch | Model::General => waves,
                _ => waves.min(rayon::current_num_threads()),
            };
            limits::within(
                traces as f64 * samples * sample_bytes(m),
                self.max_memory,
                &format!(
                    "the {} sweep: {traces} traces at once of up to {samples:.0} samples (the \
                     longest wavelength's {} m)",
                    m.name(),
                    crate::number::num(longest)
                ),
                "fewer or shorter wavelengths, or fewer cells",
            )?;
        }
        Ok(())
    }

    /// The general transient's own checks of one case of a batch over `distance` (a
    /// sweep's case runs its own), on its `lines` where it runs ([`batch_lines`]).
    fn prepare_case(
        &self,
        tire: &Tire,
        lines: Option<&Discretization>,
        hist: &History,
        distance: f64,
    ) -> Result<()> {
        match lines {
            Some(d) => general::prepare(tire, d, hist, Span::new(distance, self.cells)),
            None => Ok(()),
        }
    }

    /// A held spin belongs to the general transient.
    fn check_phi(&self) -> Result<()> {
        let phi = match &self.drive {
            Drive::Steps { phi, .. } => *phi,
            Drive::Sweep(sw) => sw.phi,
            Drive::History { .. } => None,
        };
        match phi {
            Some(v) if !v.is_finite() => Err(Error::InvalidInput {
                name: "phi".into(),
                value: v,
                allowed: "a finite number",
            }),
            Some(_) if self.models != Models::One(Model::General) => Err(request_err(
                "the spin φ belongs to the general model (the whole patch with spin); the other \
                 models take σx and σy",
            )),
            _ => Ok(()),
        }
    }

    /// Whether the run needs a transient batch [`Engine`]: the general transient alone on a
    /// history, and every batch or sweep of the full patch or the general transient (the
    /// other models run case by case on the CPU).
    pub fn needs_engine(&self, plan: &Plan) -> bool {
        self.general_history()
            || (!matches!(self.drive, Drive::History { .. })
                && plan
                    .models
                    .iter()
                    .any(|m| matches!(m, Model::FullPatch | Model::General)))
    }

    /// Runs the planned request ([`Request::plan`]) for `tire`. `engine`: the batch engine
    /// where [`Request::needs_engine`] (the CPU reference where `None`); `say` receives
    /// what the run tells on the way (which engine runs a batch, the cases it handed to the
    /// CPU).
    pub fn run(
        &self,
        tire: &Tire,
        plan: &Plan,
        mut engine: Option<&mut dyn Engine>,
        say: &mut dyn FnMut(String),
    ) -> Result<Outcome> {
        let disc = self.discretization()?;
        let mut cpu = super::CpuEngine;
        let engine: &mut dyn Engine = match engine.take() {
            Some(e) => e,
            None => &mut cpu,
        };
        match &self.drive {
            Drive::History {
                history,
                start,
                snapshots,
            } if self.general_history() => {
                let span = Span::new(self.distance, self.cells)
                    .from(*start)
                    .with_snapshots(snapshots);
                self.say_long_run(tire, &disc, (engine.name(), 1, self.distance), say);
                let mut v =
                    engine.general_batch(tire, &disc, std::slice::from_ref(history), span)?;
                say_fallbacks(engine, say);
                Ok(Outcome::General(v.remove(0)))
            }
            Drive::History { history, .. } => self.compare(tire, &disc, plan, history),
            Drive::Steps { dir, heights, phi } => {
                self.steps(tire, &disc, plan, engine, say, (*dir, heights, *phi))
            }
            Drive::Sweep(sw) => {
                if plan.models.contains(&Model::General) {
                    self.say_long_sweep(tire, &disc, sw, engine.name(), say);
                }
                let mut rows = Vec::new();
                for &amplitude in &sw.amplitudes {
                    for &m in &plan.models {
                        let batch = matches!(m, Model::FullPatch | Model::General);
                        let sine = sweep::Sine {
                            phi: if batch { sw.phi } else { None },
                            ..sw.sine(amplitude)
                        };
                        let cases = sweep::Sweep {
                            sine,
                            wavelengths: &sw.wavelengths,
                            cells: self.cells,
                        };
                        let h = if batch {
                            say(format!(
                                "{} sweep on the {} engine",
                                m.name(),
                                engine.name()
                            ));
                            let h = sweep::sweep_batch(engine, tire, &disc, m, cases)?;
                            say_fallbacks(engine, say);
                            h
                        } else {
                            sweep::sweep_cpu(tire, &disc, m, cases)?
                        };
                        rows.push((amplitude, m, h));
                    }
                }
                Ok(Outcome::Sweep(rows))
            }
        }
    }

    /// One history through every planned model.
    fn compare(
        &self,
        tire: &Tire,
        disc: &Discretization,
        plan: &Plan,
        history: &History,
    ) -> Result<Outcome> {
        let h = self.step(tire);
        let mut pattern = Vec::new();
        let mut traces = Vec::new();
        let combined = history.sx.is_some() && history.sy.is_some();
        let (dir, input) = match (&history.sx, &history.sy) {
            (Some(i), _) => (Direction::X, i),
            (None, Some(i)) => (Direction::Y, i),
            (None, None) => {
                return Err(request_err("give the input direction and value: σx or σy"))
            }
        };
        for &m in &plan.models {
            let t = if m == Model::FullPatch {
                // Snapshots of e(x) for the stress pattern: 9 distances over 1.2 patch lengths.
                let every = ((1.2 * 2.0 * tire.a / h) / 8.0).round().max(1.0) as usize;
                let mut step = 0usize;
                full_patch::full_patch_observed(
                    tire,
                    dir,
                    input,
                    self.distance,
                    self.cells,
                    &mut |s, x, e| {
                        if step.is_multiple_of(every) && pattern.len() < 9 {
                            pattern.push((s, x.to_vec(), e.to_vec()));
                        }
                        step += 1;
                    },
                )?
            } else if combined {
                let sig = single::Slips {
                    x: history.sx.as_ref(),
                    y: history.sy.as_ref(),
                };
                match m {
                    Model::Linear => single::linear(tire, sig, self.distance, h),
                    Model::SemiNonlinear => {
                        single::semi_nonlinear(tire, disc, sig, self.distance, h)
                    }
                    Model::General => {
                        general::trace(tire, disc, history, self.distance, self.cells)?
                    }
                    _ => single::nonlinear(tire, disc, sig, self.distance, h),
                }
            } else {
                super::run(m, tire, disc, dir, input, self.grid(h))?
            };
            traces.push(t);
        }
        Ok(Outcome::Compare { traces, pattern })
    }

    /// A batch of step heights through every planned model: the full patch and the general
    /// transient as one batch of `engine`, the other models case by case on the CPU.
    fn steps(
        &self,
        tire: &Tire,
        disc: &Discretization,
        plan: &Plan,
        engine: &mut dyn Engine,
        say: &mut dyn FnMut(String),
        (dir, heights, phi): (Direction, &[f64], Option<f64>),
    ) -> Result<Outcome> {
        let h = self.step(tire);
        let inputs: Vec<Input> = heights.iter().map(|&v| Input::Step { sigma: v }).collect();
        let mut traces: Vec<(f64, Trace)> = Vec::new();
        for &m in &plan.models {
            match m {
                Model::FullPatch => {
                    say(format!("full-patch batch on the {} engine", engine.name()));
                    let ts =
                        engine.full_patch_batch(tire, dir, &inputs, self.distance, self.cells)?;
                    say_fallbacks(engine, say);
                    traces.extend(heights.iter().copied().zip(ts));
                }
                Model::General => {
                    say(format!(
                        "general transient batch on the {} engine",
                        engine.name()
                    ));
                    let lines = general::lines_for(disc);
                    let batch = (engine.name(), inputs.len(), self.distance);
                    self.say_long_run(tire, &lines, batch, say);
                    let hists: Vec<History> = inputs
                        .iter()
                        .map(|i| History::along(dir, i.clone(), phi))
                        .collect();
                    let span = Span::new(self.distance, self.cells);
                    let ts = engine.general_batch(tire, &lines, &hists, span)?;
                    say_fallbacks(engine, say);
                    traces.extend(
                        heights
                            .iter()
                            .copied()
                            .zip(ts.into_iter().map(|g| general::to_trace(tire, g))),
                    );
                }
                _ => {
                    for (v, inp) in heights.iter().zip(&inputs) {
                        let t = super::run(m, tire, disc, dir, inp, self.grid(h))?;
                        traces.push((*v, t));
                    }
                }
            }
        }
        Ok(Outcome::Steps(traces))
    }
}

/// The lines the general transient of a batch runs on, where the plan has it.
fn batch_lines(plan: &Plan, disc: &Discretization) -> Option<Discretization> {
    plan.models
        .contains(&Model::General)
        .then(|| general::lines_for(disc))
}

/// Tells the cases of the last batch that the engine handed to the CPU reference.
fn say_fallbacks(e: &dyn Engine, say: &mut dyn FnMut(String)) {
    let n = e.fallbacks();
    if n > 0 {
        let cases = if n == 1 {
            "1 case".to_string()
        } else {
            format!("{n} cases")
        };
        say(format!(
            "{cases} the GPU could not finish ran on the CPU engine"
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(models: Models, history: History) -> Request {
        Request {
            models,
            drive: Drive::History {
                history,
                start: Start::Undeformed,
                snapshots: vec![],
            },
            distance: 0.05,
            cells: 40,
            options: SolveOptions::default(),
            max_memory: crate::limits::DEFAULT_MAX_MEMORY,
        }
    }

    fn step(v: f64) -> Option<Input> {
        Some(Input::Step { sigma: v })
    }

    #[test]
    fn the_plan_refuses_what_a_model_cannot_take() {
        let tire = Tire::default();
        let spin = History {
            sx: step(0.05),
            sy: None,
            phi: step(1.0),
        };
        let e = request(Models::One(Model::Linear), spin.clone())
            .plan(&tire)
            .unwrap_err();
        assert!(e.to_string().contains("belong to the general model"), "{e}");
        assert!(request(Models::One(Model::General), spin)
            .plan(&tire)
            .is_ok());
        let none = request(Models::One(Model::Nonlinear), History::default());
        assert!(none
            .plan(&tire)
            .unwrap_err()
            .to_string()
            .contains("σx or σy"));
        let chi0 = Tire {
            chi: 0.0,
            ..Tire::default()
        };
        let both = History {
            sx: step(0.05),
            sy: step(-0.05),
            phi: None,
        };
        let e = request(Models::One(Model::FullPatch), both.clone())
            .plan(&chi0)
            .unwrap_err();
        assert!(e.to_string().contains("one direction at a time"), "{e}");
        // `all` leaves the full patch out with a note instead.
        let plan = request(Models::All, both).plan(&chi0).unwrap();
        assert!(!plan.models.contains(&Model::FullPatch) && plan.notes.len() == 1);
    }

    #[test]
    fn the_grid_and_the_options_are_checked_before_anything_runs() {
        let tire = Tire::default();
        let mut r = request(
            Models::One(Model::Linear),
            History {
                sx: step(0.05),
                ..History::default()
            },
        );
        r.cells = 3;
        let e = r.plan(&tire).unwrap_err();
        assert!(matches!(
            e,
            Error::InvalidDiscretization { name: "cells", .. }
        ));
        r.cells = 40;
        r.options.tol = Some(2.0);
        assert_eq!(
            r.plan(&tire).unwrap_err().option(),
            Some(crate::options::SolveOption::Tol)
        );
        let sweep = Request {
            drive: Drive::Sweep(SineSweep {
                dir: Direction::Y,
                amplitudes: vec![0.0],
                wavelengths: vec![0.5],
                offset: 0.0,
                phi: None,
            }),
            ..request(Models::One(Model::Nonlinear), History::default())
        };
        assert!(sweep
            .plan(&tire)
            .unwrap_err()
            .to_string()
            .contains("non-zero"));
    }

    #[test]
    fn the_general_transient_alone_takes_its_own_lines() {
        let r = request(
            Models::One(Model::General),
            History {
                sy: step(-0.1),
                ..History::default()
            },
        );
        assert!(r.general_history());
        assert_eq!(r.discretization().unwrap().panels, general::DEFAULT_PANELS);
        let all = request(
            Models::All,
            History {
                sy: step(-0.1),
                ..History::default()
            },
        );
        assert!(!all.general_history());
        assert_eq!(all.discretization().unwrap(), Discretization::default());
        let plan = all.plan(&Tire::default()).unwrap();
        assert!(
            !all.needs_engine(&plan),
            "one history of the models runs on the CPU"
        );
    }
}

//! The `bristle` command line (a contract: `bristle --help`, README.md): parse, call the
//! library, print. One module per command in `cli/`.

mod cli;

use bristle::model::{DEFAULT_PARAMS_LOAD_TOML, DEFAULT_PARAMS_TOML};
use clap::{Parser, Subcommand};
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set when a signal asks the run to stop (checked by the library between chunks).
pub(crate) static CANCEL: AtomicBool = AtomicBool::new(false);

/// The brush tire model (Guiggiani, ch. 11) on a discretized contact patch.
#[derive(Parser)]
#[command(name = "bristle", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Steady-state forces and moments at one slip point.
    Solve(cli::solve::SolveArgs),
    /// The stress field inside the patch on a display grid (CSV, optional SVG).
    Field(cli::field::FieldArgs),
    /// The tire action surface over a slip grid: CSV (+ JSON sidecar) and plots.
    Surface(cli::surface::SurfaceArgs),
    /// Joins the shards of one action surface (`surface --shard K/N`) into the whole CSV.
    Merge(cli::merge::MergeArgs),
    /// Transient models (sect. 11.8) for step, sine or tabulated slip inputs.
    Transient(cli::transient::TransientArgs),
    /// The tire's characteristic numbers, Magic Formula fits (sect. 11.5.1) and `.tir` export.
    Characterize(cli::characterize::CharacterizeArgs),
    /// The Magic Formula of a .tir property file (MF 5.2 or 6.1) on a slip grid (CSV).
    MfEval(cli::mf_eval::MfEvalArgs),
    /// The tire as an FMU (FMI 2.0 Co-Simulation) for vehicle simulators: the general
    /// transient or the steady model, stepped by the master.
    Fmu(cli::fmu::FmuArgs),
    /// Print the built-in default parameter file (the data set (11.52)).
    Params(ParamsArgs),
    /// List the GPU adapters wgpu can see and the engine `auto` would pick.
    Info,
}

/// Arguments of `bristle params`.
#[derive(clap::Args)]
struct ParamsArgs {
    /// Print it with a `[load]` table filled in: the load model (beyond the chapter) that
    /// `--fz` needs, with values plausible for the chapter's tire.
    #[arg(long)]
    load: bool,
}

/// SIGINT, SIGTERM and SIGHUP (Ctrl-C, `kill`, `timeout`, a job scheduler, a closed
/// terminal): remove every temporary output and exit with 130. No output is left behind;
/// an output committed before the signal stays whole.
fn install_signal_handler() {
    let _ = ctrlc::set_handler(|| {
        CANCEL.store(true, Ordering::SeqCst);
        bristle::io::output::abort_staged();
        match bristle::io::output::stdout_lines() {
            0 => eprintln!("\nbristle: interrupted: no output written"),
            n => eprintln!(
                "\nbristle: interrupted: {n} lines already written to standard output (cut \
                 short); no file written"
            ),
        }
        std::process::exit(130);
    });
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    install_signal_handler();
    // Compiled GPU pipelines kept between runs; a software adapter says before it compiles.
    #[cfg(feature = "gpu")]
    {
        bristle::gpu::set_pipeline_cache(bristle::gpu::default_cache_dir());
        bristle::gpu::set_compile_notice(Some(|m| eprintln!("bristle: {m}")));
    }
    let res = match &cli.command {
        Command::Solve(a) => cli::solve::run(a),
        Command::Field(a) => cli::field::run(a),
        Command::Surface(a) => cli::surface::run(a),
        Command::Merge(a) => cli::merge::run(a),
        Command::Transient(a) => {
            cli::transient::prepare(a).and_then(|p| match p.parsed.request.general_history() {
                true => cli::general::run(a, p),
                false => cli::transient::run(a, p),
            })
        }
        Command::Characterize(a) => cli::characterize::run(a),
        Command::MfEval(a) => cli::mf_eval::run(a),
        Command::Fmu(a) => cli::fmu::run(a),
        Command::Params(a) => bristle::io::output::stdout()
            .map_err(anyhow::Error::from)
            .and_then(|mut out| {
                let text = match a.load {
                    true => DEFAULT_PARAMS_LOAD_TOML,
                    false => DEFAULT_PARAMS_TOML,
                };
                out.write_all(text.as_bytes())?;
                out.flush()?;
                Ok(())
            }),
        Command::Info => cli::info::run(),
    };
    match res {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if CANCEL.load(Ordering::Relaxed) {
                return std::process::ExitCode::from(130);
            }
            std::process::ExitCode::FAILURE
        }
    }
}

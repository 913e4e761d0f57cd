//! `bristle info`: the GPU adapters and the engine `auto` picks.

use anyhow::Result;
use bristle::engine::{self, EngineChoice};
use std::io::Write;

pub(crate) fn run() -> Result<()> {
    let mut out = bristle::io::output::stdout()?;
    super::quiet_driver_probe();
    let adapters = engine::list_adapters();
    if adapters.is_empty() {
        writeln!(
            out,
            "no GPU adapters (the GPU engine needs a Vulkan, Metal or DX12 driver;"
        )?;
        writeln!(
            out,
            "for a software one on Debian/Ubuntu: apt-get install mesa-vulkan-drivers)"
        )?;
    }
    for a in &adapters {
        writeln!(
            out,
            "{} [{} {}{}] {}; f64 {}, timestamps {}, workgroup memory {} KiB",
            a.name,
            a.backend,
            a.device_type,
            if a.software { ", software" } else { "" },
            a.driver,
            if a.f64 { "yes" } else { "no" },
            if a.timestamps {
                "yes (kernel time in the sidecars)"
            } else {
                "no"
            },
            a.workgroup_memory / 1024
        )?;
    }
    let (solver, _) = engine::open(EngineChoice::Auto)?;
    writeln!(
        out,
        "engine auto -> {} ({})",
        solver.name(),
        solver.device()
    )?;
    out.flush()?;
    Ok(())
}

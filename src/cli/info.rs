//! `bristle info`: the GPU adapters and the engine `auto` picks.

use anyhow::Result;
use bristle::engine::{self, EngineChoice};

pub(crate) fn run() -> Result<()> {
    super::quiet_driver_probe();
    let adapters = engine::list_adapters();
    if adapters.is_empty() {
        println!("no GPU adapters (the GPU engine needs a Vulkan, Metal or DX12 driver;");
        println!("for a software one on Debian/Ubuntu: apt-get install mesa-vulkan-drivers)");
    }
    for a in &adapters {
        println!(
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
        );
    }
    let (solver, _) = engine::open(EngineChoice::Auto)?;
    println!("engine auto -> {} ({})", solver.name(), solver.device());
    Ok(())
}

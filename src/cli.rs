//! The command line of `vnm`: its subcommands and [`main`], which the binary runs.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::app;
use crate::commands::{bake, bench, inspect, render};

/// Real-time rendering of heterogeneous translucent objects (Voxel Number Map).
#[derive(Parser)]
#[command(name = "vnm", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Bake a scene (glTF, OBJ or scene TOML) into a .vnm file.
    Bake(bake::BakeArgs),
    /// Print the header and statistics of a .vnm file, or what a scene file will bake (its
    /// media) and what it draws opaque.
    Inspect(inspect::InspectArgs),
    /// Render a scene or bake headless to PNG (and EXR).
    Render(Box<render::RenderArgs>),
    /// Measure speed (and, for rendering, error).
    Bench(bench::BenchArgs),
    /// Open the interactive viewer (the default when no subcommand is given).
    View(app::ViewArgs),
}

/// Runs `vnm` on the process's arguments: sets up logging (`VNM_LOG`, default `warn`), parses
/// the command line (clap prints help and usage errors itself), runs the subcommand and prints
/// its error, if any, as `error: ...` with its causes.
pub fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_env("VNM_LOG")
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .with_writer(std::io::stderr)
        .without_time()
        .init();
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Bake(args)) => bake::run(&args),
        Some(Command::Inspect(args)) => inspect::run(&args),
        Some(Command::Render(args)) => render::run(&args),
        Some(Command::Bench(args)) => bench::run(&args),
        Some(Command::View(args)) => app::run(&args),
        None => app::run_default(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if let Some(advice) = advice(&e) {
                eprintln!("hint: {advice}");
            }
            ExitCode::FAILURE
        }
    }
}

/// What to change on the command line when the baker or the renderer says something does not
/// fit: the resolution that fits, or each of the renderer's remedies as the flag that applies it.
fn advice(e: &anyhow::Error) -> Option<String> {
    use vnm_render::Remedy;
    if let Some(vnm_bake::BakeError::LutTooLarge { fits_res, .. }) = e
        .chain()
        .find_map(|c| c.downcast_ref::<vnm_bake::BakeError>())
    {
        return Some(match fits_res {
            Some(r) => format!("--res {r} fits, or raise --max-lut-mib"),
            None => "raise --max-lut-mib, or use --lut light".into(),
        });
    }
    let render = e
        .chain()
        .find_map(|c| c.downcast_ref::<vnm_render::RenderError>())?;
    let flags: Vec<&str> = render
        .remedies()
        .iter()
        .map(|r| match r {
            Remedy::LowerResolution => "bake at a lower --res",
            Remedy::SmallerLightMap => "lower --light-map",
            Remedy::SmallerRadius => "lower --radius",
            Remedy::SmoothLookup => "--lookup smooth",
            Remedy::SimplerMeshes => "simplify the meshes",
        })
        .collect();
    (!flags.is_empty()).then(|| flags.join(", or "))
}

//! The command line of `vnm`: its subcommands and [`main`], which the binary runs.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::{app, bake_cmd, bench_cmd, inspect_cmd, render_cmd};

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
    Bake(bake_cmd::BakeArgs),
    /// Print the header and statistics of a .vnm file.
    Inspect(inspect_cmd::InspectArgs),
    /// Render a scene or bake headless to PNG (and EXR).
    Render(render_cmd::RenderArgs),
    /// Measure speed (and, for rendering, error).
    Bench(bench_cmd::BenchArgs),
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
        Some(Command::Bake(args)) => bake_cmd::run(&args),
        Some(Command::Inspect(args)) => inspect_cmd::run(&args),
        Some(Command::Render(args)) => render_cmd::run(&args),
        Some(Command::Bench(args)) => bench_cmd::run(&args),
        Some(Command::View(args)) => app::run(&args),
        None => app::run_default(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

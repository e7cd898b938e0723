//! `vnm view` (and `vnm` with no subcommand): the desktop app. An eframe window whose 3D view is
//! rendered by the same [`vnm_render::Renderer`] as `vnm render` into its own HDR targets, then
//! tone-mapped by [`vnm_render::DisplayPass`] into an app-owned texture shown as an egui image.

mod controls;
mod device;
mod legend;
mod loader;
mod orbit;
mod panel;
mod progressive;
mod reference_job;
mod screenshot;
mod script;
mod stats;
mod view_blit;
mod viewer;
mod viewport;

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use anyhow::Context;
use vnm_bake::{BakeOptions, LutMethod};

pub(crate) use script::Assignment;

/// Open the interactive viewer.
#[derive(clap::Args, Debug)]
pub(crate) struct ViewArgs {
    /// Scene (.glb, .gltf, .obj, .toml) or bake (.vnm); the bundled cube_cavity when omitted.
    pub(crate) scene: Option<PathBuf>,
    /// Voxels along the longest axis when a scene needs a bake.
    #[arg(long, default_value_t = BakeOptions::default().res)]
    pub(crate) res: u32,
    /// How a bake computes per-medium lengths: `dda` or `exact`.
    #[arg(long, default_value_t = BakeOptions::default().method)]
    pub(crate) lut_method: LutMethod,
    /// Window size WxH in logical points.
    #[arg(long, default_value = "1280x800", value_parser = parse_window_size)]
    pub(crate) window_size: (u32, u32),
    /// Render N frames of the loaded scene, save the window to this PNG and exit; prints a JSON
    /// line with the layout (physical pixels), the measured frame rate and the latest table
    /// builds (`tau_table_build_ms`, `cell_table_build_ms`: from the light change to the table
    /// in place, on its worker thread). The screenshot waits for the final frame.
    #[arg(long, value_name = "OUT.png")]
    pub(crate) screenshot: Option<PathBuf>,
    /// Frames rendered before `--screenshot` is taken.
    #[arg(long, default_value_t = 10)]
    pub(crate) frames: u32,
    /// Scripted change KEY=VALUE applied before frame `--set-frame` (repeatable), e.g.
    /// `medium.jelly.density=200`, `light.azimuth=90`, `method=tsm`; see `vnm view --help-set`.
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = script::parse_assignment)]
    pub(crate) set: Vec<Assignment>,
    /// Rendered frame (1-based) before which the `--set` changes apply; past 1, not before the
    /// first frame is complete (its tables built), so that the change measures its own rebuild.
    #[arg(long, default_value_t = 1)]
    pub(crate) set_frame: u32,
    /// Re-render every frame even when nothing changed (to measure frames per second).
    #[arg(long)]
    pub(crate) continuous: bool,
    /// With `--screenshot`: turn the camera by DEG degrees before each of the `--frames`
    /// frames, then stop; the screenshot is of the final frame, and the JSON line adds
    /// `fps_moving` (preview frames per second during the turn) and `converge_ms` (from the
    /// stop until the final frame was shown).
    #[arg(
        long,
        value_name = "DEG",
        requires = "screenshot",
        allow_hyphen_values = true
    )]
    pub(crate) orbit: Option<f32>,
    /// Equirectangular environment (.hdr or .exr) the surface reflects and the background
    /// shows; the built-in studio when omitted.
    #[arg(long, value_name = "FILE")]
    pub(crate) env: Option<PathBuf>,
    /// List the keys `--set` accepts and exit.
    #[arg(long)]
    pub(crate) help_set: bool,
}

fn parse_window_size(s: &str) -> Result<(u32, u32), String> {
    crate::args::parse_size("", s, 200..=16384, 150..=16384)
}

/// Opens the viewer on the bundled scene (`vnm` with no subcommand): `vnm view` with every
/// argument at its default.
pub(crate) fn run_default() -> anyhow::Result<()> {
    run(&crate::args::parse_args::<ViewArgs>(&["view"])?)
}

/// Runs the viewer until its window closes (or, with `--screenshot`, until the screenshot is
/// saved); an error of the screenshot run or of the window system is returned.
pub(crate) fn run(args: &ViewArgs) -> anyhow::Result<()> {
    if args.help_set {
        println!("{}", script::help());
        return Ok(());
    }
    if args.screenshot.is_some() && args.frames == 0 {
        anyhow::bail!("--frames must be at least 1");
    }
    if let Some(deg) = args.orbit {
        if !deg.is_finite() || deg.abs() > 360.0 {
            anyhow::bail!("--orbit {deg}: give the degrees per frame, from -360 to 360");
        }
    }
    let scene = args
        .scene
        .clone()
        .unwrap_or_else(crate::scene_cache::default_scene_path);
    // A bad environment file fails before any window opens.
    let env = match &args.env {
        Some(path) => {
            let map = vnm_render::EnvMap::load(path)?;
            Some((path.clone(), vnm_render::PrefilteredEnv::new(&map)))
        }
        None => None,
    };
    let outcome: Arc<Mutex<Option<anyhow::Error>>> = Arc::default();
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("vnm — translucent objects with a Voxel Number Map")
            .with_inner_size([args.window_size.0 as f32, args.window_size.1 as f32])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: device::wgpu_configuration(),
        // Dithering costs every pixel of the window some arithmetic, which on a software
        // adapter is frame time; the UI is flat colours and the 3D view is already 8-bit.
        dithering: false,
        ..Default::default()
    };
    let config = viewer::Config {
        scene,
        bake_options: BakeOptions {
            res: args.res,
            method: args.lut_method,
            ..BakeOptions::default()
        },
        screenshot: args.screenshot.clone(),
        frames: args.frames,
        script: args.set.clone(),
        script_frame: args.set_frame.max(1),
        continuous: args.continuous,
        orbit: args.orbit,
        env,
        outcome: Arc::clone(&outcome),
    };
    eframe::run_native(
        "vnm",
        options,
        Box::new(move |cc| Ok(Box::new(viewer::Viewer::new(cc, config)?))),
    )
    .map_err(|e| anyhow::anyhow!("{e}"))
    .context(
        "the window could not be opened (a display and a GPU adapter are needed; without a GPU \
         install a software Vulkan driver: `apt-get install mesa-vulkan-drivers`)",
    )?;
    let failure = outcome.lock().map(|mut o| o.take()).unwrap_or(None);
    match failure {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

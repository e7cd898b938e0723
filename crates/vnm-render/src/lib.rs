//! vnm-render: the run-time half of the Voxel Number Map method (paper §2.2, DESIGN §4).
//!
//! A [`Renderer`] uploads a [`vnm_bake::Bake`] once and renders frames through a small render
//! graph. Per frame the **light** pass renders the irradiance map
//! `E = Ft(eta, w_l) |N . w_l| I` and the Voxel Number Map (surface ids, [`SENTINEL`] off the
//! object) from the light; the **camera** pass the visible surface; the **gather** sums, per
//! pixel, `K` taps ([`model::taps::tap_pattern`]) of radius `R` around the light-space
//! projection of `x_out`: `L = (1/pi) Ft(eta, w_out) sum_k w_k Ft_in,k I exp(-tau_k)`, with
//! `tau` from the baked table ([`Method::Vnm`]), the light depth ([`Method::Tsm`]) or a march
//! through the media's distance fields ([`Method::Raymarch`], [`model::raymarch_field`]). The kernel integrates the flux over
//! light-space area, so it stays finite at grazing light. The **reflect**, **environment** and
//! **ground** passes add the surface's GGX reflection, the environment and the ground plane
//! with its coloured shadow. A `--lut light` bake carries no pair table: the renderer builds the
//! pairs the current light needs ([`tables`]). [`cpu`] holds a CPU twin of every pass and the
//! converged `reference`.
//!
//! The crate is a stack of layers (docs/ARCHITECTURE.md): [`model`] (settings and maths, no
//! device), `gpu`, [`program`] (slots, bindings, shaders), `graph`, `scene_gpu`, [`trace`],
//! `passes`, [`tables`], [`cpu`] and `renderer` on top.
//!
//! One frame, headless:
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use std::path::Path;
//! use std::sync::Arc;
//!
//! // A jelly cube with a spherical cavity, baked at 12 voxels across.
//! let scene = vnm_bake::scenes::cube_cavity(true).validate(Path::new("cube"))?;
//! let options = vnm_bake::BakeOptions { res: 12, ..Default::default() };
//! let bake = Arc::new(vnm_bake::bake(&scene, &options)?);
//!
//! let gpu = vnm_render::headless_device()?;
//! let mut renderer = vnm_render::Renderer::new(gpu.device, gpu.queue, bake.clone())?;
//! let mut settings = vnm_render::RenderSettings::new(&bake);
//! (settings.width, settings.height, settings.light_map) = (64, 64, 128);
//! renderer.render(&settings)?;
//!
//! let frame = renderer.read_frame()?;
//! let lit = frame.shaded().iter().filter(|p| p[3] > 0.5 && p[0] > 0.0).count();
//! assert!(lit > 100, "the cube covers part of the frame and is lit");
//! # Ok(())
//! # }
//! ```

// The layers, bottom to top (docs/ARCHITECTURE.md): each imports only from the ones above it
// in this list, never from a later one; `cargo xtask test` checks it.
pub mod cpu;
mod error;
mod gpu;
mod graph;
pub mod model;
pub mod objects;
mod passes;
pub mod program;
mod renderer;
mod scene_gpu;
pub mod tables;
pub mod trace;
pub mod view_paths;

pub use error::{Amount, Remedy, RenderError, Result};
pub use gpu::device::{
    headless_device, headless_device_forcing_timestamps, headless_device_with_limits,
    HeadlessDevice,
};
pub use gpu::resources::GpuResource;
pub use gpu::util::texture_2d;
pub use graph::Timing;
pub use model::aov::{AovPixel, Aovs};
pub use model::caster::CasterSource;
pub use model::choices::{Lookup, Method, Processor, TableBuildMode};
pub use model::display::{DisplayMode, DisplaySettings};
pub use model::env_map::EnvMap;
pub use model::env_prefilter::PrefilteredEnv;
pub use model::frame_data::FrameData;
pub use model::light::Light;
pub use model::limits::{
    DEFAULT_LIGHT_MAP, DEFAULT_TAPS, LUT_BINDINGS, MAX_TAPS, REQUIRED_STORAGE_BUFFERS, SENTINEL,
};
pub use model::names::UnknownName;
pub use model::params::{
    FrameParams, RenderSettings, DEFAULT_IRRADIANCE, MAX_LIGHTS, MAX_RAYMARCH_STEPS, MAX_SIZE,
};
pub use model::view::camera_ray;
pub use model::view::{direction_from_az_el, CameraPose, CameraView, LightView};
pub use objects::{ObjectsRenderer, SceneImage};
pub use passes::display::{CompareImage, DISPLAY_FORMAT};
pub use renderer::{FrameTimings, Renderer};
pub use trace::gpu_tracer::{GpuPairTracer, PairLengths};

//! vnm-render: the run-time half of the Voxel Number Map method (paper §2.2, DESIGN §4).
//!
//! A [`Renderer`] uploads a [`vnm_bake::Bake`] once and renders frames through a small render
//! graph of four passes:
//!
//! 1. **light** (raster, MRT, orthographic light fitted to the scene): irradiance map
//!    `E = Ft(eta, w_l) |N . w_l| I` in rgb and `Ft(eta, w_l)` in alpha, the Voxel Number Map
//!    (R32Uint surface id, [`SENTINEL`] off the object), light-space world position, depth;
//! 2. **camera** (raster, MRT): the visible exterior surface: position + medium, normal, `s_out`;
//! 3. **reflect** (compute): the surface reflection of the light at every visible point, a GGX
//!    lobe of the medium's roughness weighted by the Fresnel reflectance `1 - Ft`
//!    ([`specular`]); the radiance shown and written is reflect + gather ([`FrameData::shaded`]);
//! 4. **gather** (compute): per pixel, `K` taps ([`taps::tap_pattern`]) of radius `R` around the
//!    light-space projection of `x_out`, weights normalised over the taps that hit the object:
//!    `L = (1/pi) Ft(eta, w_out) sum_k w_k Ft_in,k I exp(-tau_k)`. Following DESIGN §4 the kernel
//!    integrates the flux `Ft_in I` over light-space area (no `|N . w_l|`: `dA |N . w_l|` is the
//!    light-space area element), so it stays finite at grazing light. Only tau differs between
//!    [`Method`]s, and every per-frame parameter is a uniform.
//!
//! A visible point whose surface id is missing (none found in its voxel or its 26 neighbours;
//! the tests count zero on the bundled scenes) falls back to the `tsm` tau under `vnm`.
//!
//! A `--lut light` bake carries no pair LUT: when the light, the light-map size or the kernel
//! radius change, the renderer builds the light-space tau table ([`light_table`]) from the
//! light pass's VNM and the meshes, and the gather reads it in place of the LUT; a tap whose
//! pair is missing is counted and takes the label ray-march's tau.
//!
//! [`cpu`] holds a CPU twin of the gather for each method and the converged CPU `reference`.

mod aov;
mod bindings;
mod camera_pass;
pub mod cpu;
mod device;
pub mod display_pass;
pub mod env_map;
mod env_pass;
pub mod env_prefilter;
mod error;
mod gather_pass;
pub mod gpu_data;
mod gpu_util;
mod graph;
pub mod ground_pass;
pub mod light_cells;
mod light_pass;
pub mod light_table;
pub mod mesh_bvh;
mod names;
pub mod optics;
mod params;
mod readback;
mod reflect_pass;
mod renderer;
mod resources;
mod scene_gpu;
mod screen_pass;
pub mod shaders;
pub mod specular;
mod surface_pass;
pub mod table_search;
pub mod tap_coverage;
mod tap_coverage_pass;
pub mod taps;
pub mod tonemap;
mod trace_pass;
pub mod view;

pub use aov::{AovPixel, Aovs};
pub use device::{
    headless_device, headless_device_forcing_timestamps, headless_device_with_limits,
    HeadlessDevice,
};
pub use display_pass::{CompareImage, DisplayMode, DisplaySettings, DISPLAY_FORMAT};
pub use env_map::EnvMap;
pub use env_pass::camera_ray;
pub use env_prefilter::PrefilteredEnv;
pub use error::{RenderError, Result};
pub use gpu_util::texture_2d;
pub use graph::Timing;
pub use names::UnknownName;
pub use params::{FrameParams, MAX_RAYMARCH_STEPS, MAX_SIZE};
pub use readback::FrameData;
pub use renderer::{FrameTimings, Lookup, Method, RenderSettings, Renderer};
pub use resources::GpuResource;
pub use trace_pass::{GpuPairTracer, PairLengths};
pub use view::{direction_from_az_el, CameraView, LightView};

/// Surface id where the light (or camera) sees no surface voxel.
pub const SENTINEL: u32 = u32::MAX;
/// Default number of gather taps.
pub const DEFAULT_TAPS: u32 = 21;
/// Largest number of gather taps on the GPU.
pub const MAX_TAPS: u32 = 64;
/// Default light-map size (texels per side).
pub const DEFAULT_LIGHT_MAP: u32 = 1024;
/// Number of storage bindings the LUT may be split across.
pub const LUT_BINDINGS: usize = 8;
/// Storage buffers the gather binds: the LUT's and the tau-fallback counter. A device that
/// offers fewer per shader stage is refused at upload.
pub const REQUIRED_STORAGE_BUFFERS: u32 = LUT_BINDINGS as u32 + 1;

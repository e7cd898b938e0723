//! The renderer's fixed limits and defaults, shared by the CPU and the GPU sides (the WGSL
//! constants are generated from these).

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
/// Storage buffers the gather binds: the LUT's, the tau-fallback counter and the traced taps of
/// `trace`. A device that offers fewer per shader stage is refused at upload.
pub const REQUIRED_STORAGE_BUFFERS: u32 = LUT_BINDINGS as u32 + 2;
/// How far path ends are moved inside the medium, in voxels (the bake's endpoint inset; the
/// reference and the cell table's exact paths).
pub const PATH_END_INSET_VOXELS: f64 = 1e-4;

/// LUT channels one camera path through the media records (`crate::view_paths`); a path
/// through more distinct media is dropped.
pub const PATH_CHANNELS: usize = 3;

/// Most lights in one frame (the first and `RenderSettings::extra_lights`).
pub const MAX_LIGHTS: usize = 8;

/// Most translucent objects in one scene ([`crate::objects`]), each with its own bake: the
/// caster maps of every object and light fill a texture array of at most 256 layers (wgpu's
/// default), and one frame's casters a uniform buffer of at most 64 KiB (checked in `gpu_data`).
pub const MAX_OBJECTS: usize = 32;
const _: () = assert!(MAX_OBJECTS * MAX_LIGHTS <= 256);

/// Most other objects whose coloured shadow one object's frame receives from one light.
pub const MAX_CASTERS: usize = MAX_OBJECTS - 1;

/// Largest side of an object's caster map and light tint, texels: past it they take every
/// other light-map texel (or fewer), which still resolves a voxel of a 512³ grid, at a quarter
/// of the cost (docs/DECISIONS.md, "Scenes of several objects").
pub const MAX_CASTER_SIDE: u32 = 512;

/// The side of the caster map and light tint of a `light_map`² light map.
pub fn caster_side(light_map: u32) -> u32 {
    light_map.min(MAX_CASTER_SIDE)
}

/// A camera path's channel byte naming no channel.
pub const NO_CHANNEL: u32 = 0xFF;

/// A camera path's `hit_surface` where it meets no opaque surface.
pub const NO_SURFACE: u32 = u32::MAX;

/// Interface events (refractions and total internal reflections) a camera path may have
/// before it is dropped.
pub const MAX_PATH_EVENTS: u32 = 8;

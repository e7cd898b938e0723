//! Every struct and constant shared with WGSL, defined once, here.
//!
//! Each uniform struct is declared with `gpu_struct!`: a `#[repr(C)]` bytemuck `Pod` Rust
//! struct with named, documented fields, whose WGSL declaration is *generated* from the same
//! field list ([`GpuStruct::wgsl_decl`]). The shaders include the generated text as
//! `#include "gpu_types.wgsl"` ([`crate::program::shaders`]), together with the shared constants
//! ([`wgsl_constants`]: `SENTINEL`, `PI`, `MAX_TAPS`, `METHOD_*`, `MODE_*`, `TONEMAP_*`). A unit test checks
//! naga's layout of every generated struct, as every pass shader sees it, against the Rust
//! offsets and sizes.
//!
//! WGSL alignment rules apply to the Rust side by construction: a `vec3` is 16-byte aligned in
//! WGSL and 4-byte aligned in Rust, so every `Vec3` field is followed by a scalar that fills its
//! last four bytes, and padding is spelled out as `_pad` fields (bytemuck forbids implicit
//! padding). The layout test fails when a field is placed where WGSL would not put it.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, UVec2, UVec3, Vec3, Vec4};

use crate::model::choices::{Lookup, Method};
use crate::model::display::DisplayMode;
use crate::model::limits::{LUT_BINDINGS, MAX_TAPS, SENTINEL};

use crate::model::wgsl_struct::gpu_struct;
pub use crate::model::wgsl_struct::{GpuField, GpuStruct, WgslType};

gpu_struct! {
    /// Per-frame uniforms (group 0, binding `frame`): camera, light, kernel and method.
    pub struct FrameUniforms as "Frame" {
        /// Camera clip space from world space (column-major).
        pub clip_from_world: Mat4,
        /// Light clip space (orthographic: NDC xy in [-1, 1], depth in [0, 1]) from world space.
        pub light_from_world: Mat4,
        /// The opaque surfaces' shadow map's clip space from world space: orthographic along
        /// `light_dir`, fitted to everything in the scene (the light camera is fitted to the
        /// translucent object alone).
        pub shadow_from_world: Mat4,
        /// Camera position, world units.
        pub camera_position: Vec3,
        /// Gather method: `METHOD_VNM`, `METHOD_TSM` or `METHOD_RAYMARCH` (`Method::index`).
        pub method: u32,
        /// Unit direction from the scene towards a directional light (from the object's centre
        /// towards a point or spot light; the shaders ask `towards_light`).
        pub light_dir: Vec3,
        /// Gather taps used, 1..=MAX_TAPS.
        pub tap_count: u32,
        /// RGB irradiance of a directional light; RGB intensity of a point or spot light (the
        /// irradiance at unit distance; `light_falloff` scales it).
        pub irradiance: Vec3,
        /// Kernel radius in light NDC units at light clip `w` = 1 (world radius / light half
        /// extent; a perspective light's NDC radius at a point is this over its clip `w`).
        pub tap_radius_ndc: f32,
        /// Light-map width and height, texels.
        pub light_map_size: UVec2,
        /// Output width and height, pixels.
        pub output_size: UVec2,
        /// `raymarch` step count: n > 0 takes n midpoint steps; 0 walks every voxel (a DDA,
        /// the fields sampled in the voxels a surface may cross).
        pub raymarch_steps: u32,
        /// `vnm` LUT lookup: `LOOKUP_NEAREST` or `LOOKUP_SMOOTH` (`Lookup::index`).
        pub lookup: u32,
        /// The coverage map's blocks are `2^coverage_level` light-map texels wide
        /// (`tap_coverage::coverage_level`).
        pub coverage_level: u32,
        /// 1: taps weighted by the coverage map (`RenderSettings::tap_coverage`, more than one
        /// tap); 0: point taps.
        pub tap_coverage: u32,
        /// Side of the shadow map, texels (1 and empty without opaque surfaces).
        pub shadow_map_size: u32,
        /// How far (world units, towards the light) an occluder in the shadow map must lie
        /// above a point to shadow it: a texel and a half of the map.
        pub shadow_bias: f32,
        /// Number of opaque surfaces (their materials in the ground pass's `opaque_materials`).
        pub opaque_count: u32,
        /// Padding.
        pub _pad0: u32,
        /// A point or spot light's position (unused for a directional light).
        pub light_position: Vec3,
        /// `LIGHT_DIRECTIONAL`, `LIGHT_POINT` or `LIGHT_SPOT` ([`crate::model::light`]).
        pub light_type: u32,
        /// A spot light's unit axis, the direction it shines along.
        pub spot_axis: Vec3,
        /// A spot's cone: its falloff is `clamp(cos * spot_scale + spot_offset, 0, 1)^2`.
        pub spot_scale: f32,
        /// See `spot_scale`.
        pub spot_offset: f32,
        /// Distance past which a point or spot light gives no light; 0: no cut-off.
        pub light_range: f32,
        /// A point light's cube shadow map ([`crate::model::cube_shadow`]): its near plane, world
        /// units.
        pub shadow_cube_near: f32,
        /// The cube shadow map's far plane; 0 when the shadow map is `shadow_from_world`.
        pub shadow_cube_far: f32,
        /// Which of the frame's lights this is: 0 for the first; the gather, reflect and
        /// ground passes of a later one add their term to the sums of those before
        /// (`previous_*`).
        pub light_index: u32,
        /// Padding.
        pub _pad1: u32,
        /// Padding.
        pub _pad2: u32,
        /// Padding.
        pub _pad3: u32,
        /// Per tap: xy offset in units of the radius, z weight, w unused.
        pub taps: [Vec4; MAX_TAPS as usize],
    }
}

gpu_struct! {
    /// One medium's optical constants as the shaders read them.
    pub struct GpuMedium as "Medium" {
        /// Extinction per world unit, RGB (zero for void media).
        pub sigma_t: Vec3,
        /// Index of refraction.
        pub ior: f32,
        /// Perceptual surface roughness in [0, 1] (the GGX width is its square).
        pub roughness: f32,
        /// How light leaves it, in [0, 1]: 1 the VNM term alone, 0 seen through.
        pub scatter: f32,
        /// Padding.
        pub _pad1: u32,
        /// Padding.
        pub _pad2: u32,
    }
}

/// Largest number of media (and of LUT channels) the uniforms hold.
pub const MAX_MEDIA: usize = 256;

gpu_struct! {
    /// The media table (group 0, binding `media`); per frame, so the sliders need no re-bake.
    pub struct MediaUniforms as "Media" {
        /// Per medium, in painter's order (label `k` is medium `k - 1`).
        pub medium: [GpuMedium; MAX_MEDIA],
        /// Per LUT channel: rgb sigma_t of the medium owning it, w unused.
        pub channel_sigma_t: [Vec4; MAX_MEDIA],
    }
}

impl Default for MediaUniforms {
    fn default() -> Self {
        Self::zeroed()
    }
}

gpu_struct! {
    /// The voxel grid of the bake.
    pub struct GpuGrid as "Grid" {
        /// World position of the grid's minimum corner.
        pub origin: Vec3,
        /// Edge of a voxel, world units.
        pub voxel_size: f32,
        /// Voxel counts along x, y, z.
        pub dims: UVec3,
        /// Number of surface voxels S.
        pub surface_count: u32,
    }
}

gpu_struct! {
    /// How the LUT is packed into storage words and split across bindings.
    pub struct GpuLut as "Lut" {
        /// Channels (non-void media) per pair.
        pub channels: u32,
        /// Bits per entry: 8 or 16.
        pub bits: u32,
        /// u32 words per storage binding (`lut0` .. `lut7`).
        pub words_per_chunk: u32,
        /// Storage bindings in use, 1..=LUT_BINDINGS.
        pub chunk_count: u32,
        /// World length of one LUT step.
        pub scale: f32,
        /// 0: the full pair LUT; 1: a light bake's light-space tau table
        /// ([`crate::tables::tau_table`]'s layout).
        pub mode: u32,
        /// Light table: first word of the rows' id blocks (the row directory starts at word 0;
        /// [`crate::tables::tau_table`]'s layout).
        pub blocks_base: u32,
        /// Light table: first word of the 16-bit entries.
        pub entries_base: u32,
        /// Light cell table ([`crate::tables::cell_table`]'s layout): the LUT binding holding its
        /// first word; 0 when there is none (the LUT always starts at binding 0).
        pub cell_chunk: u32,
        /// Light cell table: cells a side.
        pub cell_grid: u32,
        /// Light cell table: the largest in-cell offset, cells.
        pub cell_reach: u32,
        /// Light cell table: cell side in light NDC.
        pub cell_side_ndc: f32,
        /// Light cell table: first word of the cells' entry and exit points.
        pub cell_points_base: u32,
        /// Light cell table: first word of the shares.
        pub cell_shares_base: u32,
        /// Padding.
        pub _pad0: u32,
        /// Padding.
        pub _pad1: u32,
    }
}

gpu_struct! {
    /// The ray-march's volumes (`raymarch_cells`, `raymarch_field`;
    /// [`crate::model::raymarch_field`]).
    pub struct GpuRaymarch as "Raymarch" {
        /// Media with a distance field (all of the bake's, in painter's order).
        pub media: u32,
        /// Texel layers of the field, four media each.
        pub layers: u32,
        /// Padding.
        pub _pad0: u32,
        /// Padding.
        pub _pad1: u32,
    }
}

gpu_struct! {
    /// What depends only on the bake (group 1, binding `scene`); written once at upload.
    pub struct SceneUniforms as "Scene" {
        /// The voxel grid.
        pub grid: GpuGrid,
        /// The LUT packing.
        pub lut: GpuLut,
        /// The ray-march's volumes.
        pub raymarch: GpuRaymarch,
    }
}

impl GpuGrid {
    /// The grid of `bake` in f32, exactly as the shaders see it (the CPU twins use this too).
    pub fn of(bake: &vnm_bake::Bake) -> Self {
        let g = &bake.grid;
        Self {
            origin: Vec3::new(g.origin[0] as f32, g.origin[1] as f32, g.origin[2] as f32),
            voxel_size: g.voxel_size as f32,
            dims: UVec3::from(g.dims),
            surface_count: bake.surface_voxels.len() as u32,
        }
    }
}

gpu_struct! {
    /// Display-pass uniforms (binding `display` of shaders/display.wgsl).
    pub struct DisplayUniforms as "Display" {
        /// What to show: `MODE_*` (`DisplayMode::index`).
        pub mode: u32,
        /// Light-map side, texels (the light-space views are fitted as a square).
        pub light_map_size: u32,
        /// View width and height, pixels.
        pub view_size: UVec2,
        /// Comparison image width and height, pixels.
        pub compare_size: UVec2,
        /// Linear factor applied to radiance before tone mapping.
        pub exposure: f32,
        /// Exposed luminance difference shown in full colour (difference view).
        pub difference_scale: f32,
        /// Linear background colour.
        pub background: Vec3,
        /// Mean tau at the top of the heat map.
        pub tau_max: f32,
        /// Tone-mapping curve of the radiance view: `TONEMAP_*` (`ToneMap::index`).
        pub tone_map: u32,
        /// 1: uncovered pixels show the environment term's background (its alpha-0 texels);
        /// 0: the flat `background` colour.
        pub env_background: u32,
        /// Where the frame's window starts in the target, pixels (a layer of a scene of
        /// several objects; 0 otherwise).
        pub origin: UVec2,
        /// The frame's camera position (its object's bake frame): a layer's depth is the
        /// distance to it.
        pub camera_position: Vec3,
        /// `LAYER_*`: the frame alone, the base layer of a scene of several objects (every
        /// pixel) or another object's layer (its own pixels only).
        pub layer: u32,
        /// A layer's depth per unit of distance (`crate::passes::display::DisplayLayer`).
        pub depth_scale: f32,
        /// Padding.
        pub _pad1: u32,
        /// Padding.
        pub _pad2: u32,
        /// Padding.
        pub _pad3: u32,
    }
}
gpu_struct! {
    /// What the ground pass reads as `ground`.
    pub struct GroundUniforms as "Ground" {
        /// World space from camera clip space (the camera rays).
        pub world_from_clip: Mat4,
        /// Diffuse albedo of the plane (linear RGB).
        pub albedo: Vec3,
        /// Height of the plane along `up`.
        pub height: f32,
        /// Centre of the object's bounding sphere (the plane's centre, along it).
        pub centre: Vec3,
        /// Radius of the plane (it fades out over its last fifth).
        pub radius: f32,
        /// Radiance a white Lambertian plane reflects under the environment (0 without one).
        pub ambient: Vec3,
        /// 1: the object shadows the plane; 0: it does not.
        pub shadow: u32,
        /// 1: the frame's see-through paths are bound (`view_paths`), and on the object's
        /// pixels the pass shades what each path meets behind the object; 0: the plane behind
        /// the object along the camera ray.
        pub paths: u32,
        /// Padding.
        pub _pad0: u32,
        /// Padding.
        pub _pad1: u32,
        /// Padding.
        pub _pad2: u32,
        /// The scene's up in the frame: the plane is `dot(x, up) = height` (+y unless the
        /// object is turned off the vertical).
        pub up: Vec3,
        /// Padding.
        pub _pad3: u32,
    }
}

gpu_struct! {
    /// One opaque surface's material as the shaders read it (`opaque_materials[i]` for the
    /// surface whose vertices carry `OPAQUE_FLAG | i`).
    pub struct GpuOpaqueMaterial as "OpaqueMaterial" {
        /// Linear base colour.
        pub base_color: Vec3,
        /// Metalness in [0, 1].
        pub metallic: f32,
        /// Perceptual roughness in [0, 1].
        pub roughness: f32,
        /// Padding.
        pub _pad0: u32,
        /// Padding.
        pub _pad1: u32,
        /// Padding.
        pub _pad2: u32,
    }
}

gpu_struct! {
    /// What the environment pass reads as `env`.
    pub struct EnvUniforms as "Environment" {
        /// World space from camera clip space (the camera rays of background pixels).
        pub world_from_clip: Mat4,
        /// The environment map's directions from the frame's (`FrameParams::env_from_object`,
        /// its upper 3x3).
        pub env_from_object: Mat4,
        /// Linear factor on the environment's radiance.
        pub intensity: f32,
        /// 1: the object reflects the environment; 0: it does not.
        pub reflect: u32,
        /// 1: background pixels show the environment; 0: they stay black (the flat background).
        pub background: u32,
        /// Padding.
        pub _pad0: u32,
    }
}

/// Largest number of media (and channels) the GPU mesh tracer resolves ([`crate::trace::gpu_tracer::GpuPairTracer`]).
pub const MAX_TRACE_MEDIA: usize = 16;
/// Largest number of crossings of one segment the GPU mesh tracer keeps; a segment with more is
/// flagged [`TRACE_OVERFLOW`].
pub const MAX_TRACE_CROSSINGS: usize = 64;
/// Set in [`GpuBvhNode::entry`] of a leaf, whose low bits are then its triangle's index.
pub const TRACE_LEAF: u32 = 1 << 31;
/// Per-pair status of the GPU mesh tracer: the lengths are exact.
pub const TRACE_OK: u32 = 0;
/// Most distinct ids one row of the light-space table's search keeps on the GPU (half the hash
/// set of shaders/table_search.wgsl); a row with more is searched on the CPU.
pub const TABLE_ROW_IDS: u32 = 128;
/// A row's word after the search's first pass when the CPU must search it (more than the
/// bound's distinct ids, or a distance too small to square exactly).
pub const ROW_FLAGGED: u32 = u32::MAX;
/// Status bit: the segment crosses the meshes more than [`MAX_TRACE_CROSSINGS`] times; its
/// lengths are zero and the caller must trace it on the CPU.
pub const TRACE_OVERFLOW: u32 = 1;
/// Status bit: an end point is not finite; its lengths are zero.
pub const TRACE_INVALID: u32 = 2;
/// Status bit: the segment crosses a triangle so obliquely that f32 places the crossing less
/// precisely than [`TraceUniforms::tolerance`] (a segment grazing a face or a silhouette); its
/// lengths are zero and the caller must trace it on the CPU.
pub const TRACE_UNCERTAIN: u32 = 4;
/// Status bit: the segment runs through an open mesh where the CPU would ask the exact winding
/// tree (a [`vnm_bake::winding::Side::Ask`] cell, a connected cell with no crossing to take the
/// side of, a point outside the lattice), or where f32 cannot be sure to take the CPU's decision
/// (a sample within its position error of a cell boundary whose cells answer differently, an
/// interpolated `|w|` within that error of 1/2, a sample count, bisection step or piece order
/// that could differ); its lengths are zero and the caller must trace it on the CPU.
pub const TRACE_ASK: u32 = 8;
/// The GPU tracer's tolerance as a fraction of the grid diagonal (f32 against the CPU's f64).
pub const TRACE_TOLERANCE: f64 = 1e-4;

/// Lattice cell state codes of the GPU tracer's open meshes (`trace_lattice`, `trace_fine`),
/// mirroring [`vnm_bake::winding::Cell`]: clearly outside.
pub const LATTICE_OUTSIDE: u32 = 0;
/// Clearly inside.
pub const LATTICE_INSIDE: u32 = 1;
/// No surface: interpolate `|w|` trilinearly against 1/2.
pub const LATTICE_SMOOTH: u32 = 2;
/// Ask the exact tree (finer cells only).
pub const LATTICE_ASK: u32 = 3;
/// Connected with the sign of its inside corners: `LATTICE_CONNECTED + 1 + sign` (4, 5, 6).
pub const LATTICE_CONNECTED: u32 = 4;
/// A split cell: `LATTICE_FINE + slot`, its finer cells at `slot * LATTICE_FINE_WORDS` words
/// of `trace_fine`.
pub const LATTICE_FINE: u32 = 8;
/// Words of one split cell in `trace_fine`: the `5³` corner values (f32 bits), then the `4³`
/// finer cells' states, one byte each, four to a word (low byte first).
pub const LATTICE_FINE_WORDS: u32 = 125 + 16;

gpu_struct! {
    /// One node of the flattened mesh BVH (`trace_nodes`), in depth-first order: an inner node
    /// is entered when the line meets its box, else skipped to `exit`; a leaf tests one
    /// triangle and continues at `exit`.
    pub struct GpuBvhNode as "BvhNode" {
        /// Minimum corner of the node's box (inner nodes; unused in leaves).
        pub lo: Vec3,
        /// Inner node: index of its first child (the next node). Leaf: `TRACE_LEAF | triangle`.
        pub entry: u32,
        /// Maximum corner of the node's box (inner nodes; unused in leaves).
        pub hi: Vec3,
        /// Index of the node after this one's subtree (the node count ends the traversal).
        pub exit: u32,
    }
}

gpu_struct! {
    /// One pixel's camera path through the media (`view_paths[pixel]` of the see-through pass;
    /// `view_paths::ViewPath`).
    pub struct GpuViewPath as "ViewPath" {
        /// Unit direction the path leaves the object in.
        pub exit_dir: Vec3,
        /// Product of the Fresnel transmittances along it; 0 for a dropped path.
        pub throughput: f32,
        /// Length in each of its channels.
        pub lengths: Vec3,
        /// The channels of `lengths`, a byte each from the lowest
        /// (`view_paths::NO_CHANNEL`, 0xFF, for none).
        pub channels: u32,
        /// Where it leaves the object (world units).
        pub exit_point: Vec3,
        /// Its refractions and total internal reflections.
        pub events: u32,
        /// Where the ray that leaves meets an opaque surface first.
        pub hit_point: Vec3,
        /// The opaque surface it meets (its index), or `NO_SURFACE`.
        pub hit_surface: u32,
        /// The surface's unit shading normal there.
        pub hit_normal: Vec3,
        /// The surface's base-colour texture there, sRGB-encoded RGBA8 as `pack4x8unorm`
        /// packs it (red lowest): `u32::MAX`, white, without one or without a hit.
        pub hit_texture: u32,
    }
}

gpu_struct! {
    /// Another translucent object whose coloured shadow falls into this frame: where its
    /// caster map (the transmittance of the light's rays through it, [`crate::objects`]) lies
    /// and how a point of this frame finds its texel there.
    pub struct GpuCaster as "Caster" {
        /// The caster's bake frame from this frame (both rigid placements of the scene).
        pub caster_from_here: Mat4,
        /// The caster's light camera: its light clip space from its bake frame.
        pub light_from_caster: Mat4,
        /// Unit direction towards a directional light, in the caster's frame.
        pub light_dir: Vec3,
        /// The caster map's layer in `caster_maps`.
        pub layer: u32,
        /// A point or spot light's position, in the caster's frame.
        pub light_position: Vec3,
        /// `LIGHT_*` of the light.
        pub light_type: u32,
        /// The caster map's side in its layer, texels (from the layer's corner).
        pub side: u32,
        /// Padding.
        pub _pad0: u32,
        /// Padding.
        pub _pad1: u32,
        /// Padding.
        pub _pad2: u32,
    }
}

gpu_struct! {
    /// What the passes that receive other objects' coloured shadows read as `casters`: per
    /// light, `count` casters from entry `light_index * MAX_CASTERS` on.
    pub struct CasterUniforms as "Casters" {
        /// Casters per light (0: a scene of one translucent object).
        pub count: u32,
        /// Padding.
        pub _pad0: u32,
        /// Padding.
        pub _pad1: u32,
        /// Padding.
        pub _pad2: u32,
        /// The casters of every light, `MAX_CASTERS` a light.
        pub casters: [GpuCaster; CASTER_ENTRIES],
    }
}

/// Entries of [`CasterUniforms::casters`]: [`crate::model::limits::MAX_CASTERS`] per light.
pub const CASTER_ENTRIES: usize =
    crate::model::limits::MAX_CASTERS * crate::model::limits::MAX_LIGHTS;
// Within the default uniform binding of 64 KiB.
const _: () = assert!(std::mem::size_of::<CasterUniforms>() <= 64 << 10);

gpu_struct! {
    /// What the see-through pass reads as `seen`.
    pub struct SeeThroughUniforms as "SeeThrough" {
        /// 1 when the frame's ground pass ran (its output, what each object pixel's path meets
        /// behind the object, is bound); 0 otherwise.
        pub has_ground: u32,
        /// 1 when the frame draws the ground plane (which may hide an opaque surface a path
        /// meets: that surface's reflection of the environment is then left out).
        pub has_plane: u32,
        /// Padding.
        pub _pad1: u32,
        /// Padding.
        pub _pad2: u32,
    }
}

impl GpuOpaqueMaterial {
    /// The material with its base colour times `texture` (the linear texel of its base-colour
    /// texture, white without one).
    pub fn textured(&self, texture: Vec3) -> Self {
        Self {
            base_color: self.base_color * texture,
            ..*self
        }
    }
}

impl GpuViewPath {
    /// The LUT channel of the path's `k`-th length, `None` where it has fewer.
    pub fn channel(&self, k: usize) -> Option<usize> {
        let c = (self.channels >> (8 * k)) & 0xFF;
        (k < crate::model::limits::PATH_CHANNELS && c != crate::model::limits::NO_CHANNEL)
            .then_some(c as usize)
    }

    /// The optical thickness along the path, `sum_c sigma_t[c] len_c` (`view_tau`).
    pub fn tau(&self, media: &MediaUniforms) -> Vec3 {
        (0..crate::model::limits::PATH_CHANNELS)
            .filter_map(|k| {
                Some(media.channel_sigma_t[self.channel(k)?].truncate() * self.lengths[k])
            })
            .sum()
    }
}

gpu_struct! {
    /// One triangle of the GPU mesh tracer (`trace_triangles`), in the bake's triangle order.
    pub struct GpuTraceTriangle as "TraceTriangle" {
        /// First vertex, world units.
        pub v0: Vec3,
        /// Medium index of the triangle.
        pub medium: u32,
        /// Second vertex.
        pub v1: Vec3,
        /// Padding.
        pub _pad0: u32,
        /// Third vertex.
        pub v2: Vec3,
        /// Padding.
        pub _pad1: u32,
    }
}

gpu_struct! {
    /// How the GPU mesh tracer resolves one medium.
    pub struct GpuTraceMedium as "TraceMedium" {
        /// 1: inside is the crossing parity (a closed mesh with flipped triangles); 0: the signed
        /// crossing count is not 0 (an oriented closed mesh).
        pub parity: u32,
        /// LUT channel of the medium, `SENTINEL` for void.
        pub channel: u32,
        /// An open mesh: its slab of `trace_lattice` (decided by its winding lattice);
        /// `SENTINEL` for a closed mesh (decided by its crossing count or parity).
        pub lattice: u32,
        /// Padding.
        pub _pad1: u32,
    }
}

gpu_struct! {
    /// The GPU mesh tracer's scene (binding `trace` of `mesh_bvh_bindings.wgsl`).
    pub struct TraceUniforms as "Trace" {
        /// Nodes in `trace_nodes` (0: no triangles).
        pub node_count: u32,
        /// Media, in painter's order (at most `MAX_TRACE_MEDIA`).
        pub medium_count: u32,
        /// Channels written per segment.
        pub channel_count: u32,
        /// Padding added to every box, world units, so that f32 box tests never lose a triangle.
        pub box_pad: f32,
        /// Largest uncertainty of a crossing's position along a segment, world units, before
        /// the segment is flagged `TRACE_UNCERTAIN`.
        pub tolerance: f32,
        /// 1 when some medium is open (its pieces resolved on its lattice), else 0.
        pub open: u32,
        /// Open meshes: a change of side inside a piece is bisected down to this length, world
        /// units (the CPU's `open_resolution`, an eighth of a voxel).
        pub open_resolution: f32,
        /// Open meshes: spacing of the samples along a piece, world units (half a lattice cell).
        pub sample_spacing: f32,
        /// The lattices' first corner (every open mesh's lattice is on the bake's grid).
        pub lattice_origin: Vec3,
        /// Edge of a lattice cell, world units.
        pub lattice_step: f32,
        /// Cells along x, y, z (corners: one more).
        pub lattice_cells: UVec3,
        /// 1 when `ambiguous_lo..ambiguous_hi` holds the cells where a side can change without a
        /// crossing (sampled), 0 when there are none.
        pub has_ambiguous: u32,
        /// Minimum corner of the union of the lattices' ambiguous bounds.
        pub ambiguous_lo: Vec3,
        /// Padding.
        pub _pad0: u32,
        /// Maximum corner of the union of the lattices' ambiguous bounds.
        pub ambiguous_hi: Vec3,
        /// Padding.
        pub _pad1: u32,
        /// Per medium: inside rule and channel.
        pub media: [GpuTraceMedium; MAX_TRACE_MEDIA],
    }
}

gpu_struct! {
    /// One dispatch of the pair tracer (binding `pairs_info` of `trace_pairs_bindings.wgsl`).
    pub struct TracePairsUniforms as "TracePairs" {
        /// Pairs to trace.
        pub pair_count: u32,
        /// u32 words per pair in `pair_out`: `channel_count` lengths, then the status.
        pub stride: u32,
        /// Padding.
        pub _pad0: u32,
        /// Padding.
        pub _pad1: u32,
    }
}

gpu_struct! {
    /// One dispatch of the table-search pass (binding `search` of
    /// `table_search_bindings.wgsl`, [`crate::tables::gpu_search`]).
    pub struct TableSearchUniforms as "TableSearch" {
        /// Rows (surface voxels), also the bound of the ids kept (`id < surface_count`).
        pub row_count: u32,
        /// Light-map side, texels.
        pub light_map: u32,
        /// Most distinct ids a row keeps on the GPU (at most `TABLE_ROW_IDS`); past it the row
        /// is flagged and searched on the CPU.
        pub row_bound: u32,
        /// Surface voxels: ids at or past it are not surface ids.
        pub surface_count: u32,
        /// Footprint radius, texels.
        pub radius: f32,
        /// `radius * radius` as the CPU rounds it.
        pub radius2: f32,
        /// First pair of this expansion.
        pub pair_base: u32,
        /// Pairs of this expansion.
        pub pair_count: u32,
    }
}

/// One mesh vertex. Mirrors `VertexIn` in shaders/common.wgsl (locations 0, 1, 2); the naga
/// test in [`crate::program::shaders`] checks the locations and types against [`GpuVertex::LAYOUT`].
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuVertex {
    /// World position.
    pub position: [f32; 3],
    /// Unit shading normal.
    pub normal: [f32; 3],
    /// Medium index, or [`OPAQUE_FLAG`] `|` the index of an opaque surface.
    pub medium: u32,
    /// An opaque surface's texture coordinate (0 on the translucent object's vertices).
    pub uv: [f32; 2],
}

/// The word of an opaque surface without a texture in the camera pass's texture table
/// ([`crate::model::opaque_textures::texture_words`]).
pub const NO_TEXTURE: u32 = u32::MAX;

/// The bit of [`GpuVertex::medium`] that marks a vertex of an opaque surface; the bits below it
/// are the surface's index. The camera pass writes such a pixel's position with
/// `w = -(1 + surface index)`.
pub const OPAQUE_FLAG: u32 = 1 << 31;
const _: () = assert!(std::mem::size_of::<GpuVertex>() == 36);

impl GpuVertex {
    /// The vertex buffer layout matching `VertexIn`.
    pub const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<GpuVertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Uint32, 3 => Float32x2],
    };
}

/// The WGSL declarations of every [`GpuStruct`], dependencies first.
pub fn wgsl_structs() -> String {
    [
        FrameUniforms::wgsl_decl(),
        GpuMedium::wgsl_decl(),
        MediaUniforms::wgsl_decl(),
        GpuGrid::wgsl_decl(),
        GpuLut::wgsl_decl(),
        GpuRaymarch::wgsl_decl(),
        SceneUniforms::wgsl_decl(),
        DisplayUniforms::wgsl_decl(),
        EnvUniforms::wgsl_decl(),
        GroundUniforms::wgsl_decl(),
        GpuOpaqueMaterial::wgsl_decl(),
        GpuBvhNode::wgsl_decl(),
        GpuTraceTriangle::wgsl_decl(),
        GpuTraceMedium::wgsl_decl(),
        TraceUniforms::wgsl_decl(),
        TracePairsUniforms::wgsl_decl(),
        TableSearchUniforms::wgsl_decl(),
        GpuViewPath::wgsl_decl(),
        SeeThroughUniforms::wgsl_decl(),
        GpuCaster::wgsl_decl(),
        CasterUniforms::wgsl_decl(),
    ]
    .join("\n")
}

/// [`DisplayUniforms::layer`] of a frame displayed alone.
pub const LAYER_NONE: u32 = 0;
/// [`DisplayUniforms::layer`] of the first object's frame of a scene of several: every pixel,
/// the opaque surfaces and the background included.
pub const LAYER_BASE: u32 = 1;
/// [`DisplayUniforms::layer`] of another object's frame: its own pixels only, over the base.
pub const LAYER_OBJECT: u32 = 2;

/// The constants the shaders share with Rust, as WGSL.
pub fn wgsl_constants() -> String {
    let mut out = String::new();
    let mut u32_const = |name: &str, v: u32| out.push_str(&format!("const {name}: u32 = {v}u;\n"));
    u32_const("SENTINEL", SENTINEL);
    u32_const("NO_SURFACE", crate::model::limits::NO_SURFACE);
    u32_const("OPAQUE_FLAG", OPAQUE_FLAG);
    u32_const("NO_TEXTURE", NO_TEXTURE);
    u32_const("MAX_TAPS", MAX_TAPS);
    u32_const("MAX_CASTERS", crate::model::limits::MAX_CASTERS as u32);
    u32_const("LUT_BINDINGS", LUT_BINDINGS as u32);
    u32_const("MAX_TRACE_MEDIA", MAX_TRACE_MEDIA as u32);
    u32_const("MAX_TRACE_CROSSINGS", MAX_TRACE_CROSSINGS as u32);
    u32_const("TRACE_LEAF", TRACE_LEAF);
    u32_const("TRACE_OK", TRACE_OK);
    u32_const("TRACE_OVERFLOW", TRACE_OVERFLOW);
    u32_const("TRACE_INVALID", TRACE_INVALID);
    u32_const("TRACE_UNCERTAIN", TRACE_UNCERTAIN);
    u32_const("TRACE_ASK", TRACE_ASK);
    u32_const("LATTICE_OUTSIDE", LATTICE_OUTSIDE);
    u32_const("LATTICE_INSIDE", LATTICE_INSIDE);
    u32_const("LATTICE_SMOOTH", LATTICE_SMOOTH);
    u32_const("LATTICE_ASK", LATTICE_ASK);
    u32_const("LATTICE_CONNECTED", LATTICE_CONNECTED);
    u32_const("LATTICE_FINE", LATTICE_FINE);
    u32_const("LATTICE_FINE_WORDS", LATTICE_FINE_WORDS);
    u32_const("TABLE_ROW_IDS", TABLE_ROW_IDS);
    u32_const("ROW_FLAGGED", ROW_FLAGGED);
    u32_const("LIGHT_DIRECTIONAL", crate::model::light::LIGHT_DIRECTIONAL);
    u32_const("LIGHT_POINT", crate::model::light::LIGHT_POINT);
    u32_const("LIGHT_SPOT", crate::model::light::LIGHT_SPOT);
    for m in Method::ALL {
        u32_const(&format!("METHOD_{}", m.name().to_uppercase()), m.index());
    }
    for d in DisplayMode::ALL {
        u32_const(&format!("MODE_{}", d.name().to_uppercase()), d.index());
    }
    for t in crate::model::tonemap::ToneMap::ALL {
        u32_const(&format!("TONEMAP_{}", t.name().to_uppercase()), t.index());
    }
    for (name, layer) in [
        ("LAYER_NONE", LAYER_NONE),
        ("LAYER_BASE", LAYER_BASE),
        ("LAYER_OBJECT", LAYER_OBJECT),
    ] {
        u32_const(name, layer);
    }
    for l in Lookup::ALL {
        u32_const(&format!("LOOKUP_{}", l.name().to_uppercase()), l.index());
    }
    // `Lut.mode`: what the LUT bindings hold.
    for m in vnm_bake::LutMode::ALL {
        u32_const(&format!("LUT_MODE_{}", m.name().to_uppercase()), m.index());
    }
    // The ray-march's volumes (crate::model::raymarch_field).
    {
        use crate::model::raymarch_field as rf;
        u32_const("RAYMARCH_MIXED", rf::RAYMARCH_MIXED);
        u32_const("FIELD_ZERO", rf::FIELD_ZERO);
        u32_const("MIXED_VOXEL_SAMPLES", rf::MIXED_VOXEL_SAMPLES);
        out.push_str(&format!(
            "const FIELD_INSIDE_BELOW_STEPS: f32 = {:?};\n",
            rf::FIELD_INSIDE_BELOW_STEPS
        ));
    }
    out.push_str(&format!("const PI: f32 = {:?};\n", std::f32::consts::PI));
    out.push_str(&format!(
        "const COVERAGE_MIN_SHARE: f32 = {:?};\nconst COVERAGE_NUDGE_TEXELS: f32 = {:?};\n",
        crate::model::tap_coverage::MIN_SHARE,
        crate::model::tap_coverage::CENTROID_NUDGE_TEXELS
    ));
    out
}

/// The generated include `gpu_types.wgsl`: constants and structs.
pub fn wgsl_prelude() -> String {
    format!(
        "// Generated from crates/vnm-render/src/model/gpu_data.rs: edit the Rust definitions.\n\n{}\n{}",
        wgsl_constants(),
        wgsl_structs()
    )
}

/// Every generated struct's name and Rust layout (for the naga layout test).
pub fn struct_layouts() -> Vec<(&'static str, usize, Vec<GpuField>)> {
    fn one<T: GpuStruct>() -> (&'static str, usize, Vec<GpuField>) {
        (T::WGSL_NAME, std::mem::size_of::<T>(), T::fields())
    }
    vec![
        one::<FrameUniforms>(),
        one::<GpuMedium>(),
        one::<MediaUniforms>(),
        one::<GpuGrid>(),
        one::<GpuLut>(),
        one::<GpuRaymarch>(),
        one::<SceneUniforms>(),
        one::<DisplayUniforms>(),
        one::<EnvUniforms>(),
        one::<GroundUniforms>(),
        one::<GpuOpaqueMaterial>(),
        one::<GpuBvhNode>(),
        one::<GpuTraceTriangle>(),
        one::<GpuTraceMedium>(),
        one::<TraceUniforms>(),
        one::<TracePairsUniforms>(),
        one::<TableSearchUniforms>(),
        one::<GpuViewPath>(),
        one::<SeeThroughUniforms>(),
        one::<GpuCaster>(),
        one::<CasterUniforms>(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    // The named enums the shaders read: one spelling, one index each.
    #[test]
    fn names_round_trip_and_indices_are_distinct() {
        for m in &Method::ALL {
            assert_eq!(m.name().parse::<Method>(), Ok(*m));
            assert_eq!(m.to_string(), m.name());
        }
        for d in &DisplayMode::ALL {
            assert_eq!(d.name().parse::<DisplayMode>(), Ok(*d));
        }
        let mut indices: Vec<u32> = DisplayMode::ALL.iter().map(|d| d.index()).collect();
        indices.dedup();
        assert_eq!(indices.len(), DisplayMode::ALL.len());
    }

    #[test]
    fn unknown_names_list_the_choices() {
        let e = "rt".parse::<Method>().unwrap_err().to_string();
        assert_eq!(
            e,
            "unknown method \"rt\" (expected one of: vnm, tsm, raymarch, trace)"
        );
    }

    #[test]
    fn generated_wgsl_names_every_field_with_its_doc() {
        let decl = FrameUniforms::wgsl_decl();
        assert!(decl.starts_with("struct Frame {\n"));
        assert!(decl.contains("    // Kernel radius in light NDC units"));
        assert!(decl.contains("    tap_radius_ndc: f32,\n"));
        assert!(decl.contains("    taps: array<vec4<f32>, 64>,\n"));
        let consts = wgsl_constants();
        assert!(consts.contains("const METHOD_RAYMARCH: u32 = 2u;"));
        assert!(consts.contains("const MODE_IDS: u32 = 3u;"));
        assert!(consts.contains("const SENTINEL: u32 = 4294967295u;"));
        assert!(consts.contains("const TONEMAP_CLIP: u32 = 1u;"));
    }
}

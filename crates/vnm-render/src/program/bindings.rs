//! Bind groups declared once: every group is a table of named bindings from which both the wgpu
//! layout and the WGSL declarations (`@group(g) @binding(b) var ...`, a generated include) are
//! made, so a binding number is never written by hand on either side.
//!
//! | group | include                | owner                      | changes            |
//! |-------|------------------------|----------------------------|--------------------|
//! | 0     | `frame_bindings.wgsl`  | [`crate::renderer::Renderer`]        | uniforms per frame |
//! | 1     | `scene_bindings.wgsl`  | [`crate::scene_gpu`]       | never (upload)     |
//! | 2     | `gather_targets.wgsl`  | the gather pass            | transient targets  |
//! | 1     | `tap_coverage_targets.wgsl` | the coverage pass     | transient targets  |
//! | 1     | `reflect_targets.wgsl` | the reflect pass           | transient targets  |
//! | 1     | `environment_bindings.wgsl` | the environment pass  | targets, env maps  |
//! | 2     | `ground_targets.wgsl`  | the ground pass            | transient targets  |
//! | 2     | `light_targets.wgsl`   | the light pass             | the shadow map     |
//! | 0     | `display_bindings.wgsl`| the display pass           | transient targets  |
//! | 0     | `mesh_bvh_bindings.wgsl`| [`crate::trace::gpu_tracer::GpuPairTracer`]  | never (upload)     |
//! | 1     | `trace_pairs_bindings.wgsl`| the pair-trace pass    | per dispatch       |
//! | 0     | `table_search_bindings.wgsl`| the table-search pass | per table build    |

use crate::model::limits::LUT_BINDINGS;
use crate::program::slots::TargetDesc;
use crate::program::slots::{FrameSize, Slot};

/// What a binding holds, as both wgpu and WGSL see it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BindingKind {
    /// A uniform buffer of the named WGSL struct.
    Uniform(&'static str),
    /// A read-only storage buffer of `array<u32>`.
    StorageWords,
    /// A read-only storage buffer of `array<T>`, `T` the named WGSL type.
    StorageArray(&'static str),
    /// A read-write storage buffer of `array<T>`, `T` the named WGSL type.
    StorageArrayOut(&'static str),
    /// A sampled (`textureLoad`) 2D texture of the slot's format.
    Target(Slot),
    /// A sampled 2D float texture not in the graph (e.g. a comparison image).
    FloatTexture,
    /// A 2D float texture of the bake (surface points, surface normals).
    SceneFloatTexture,
    /// A 3D u32 texture of the bake (voxel-to-surface ids, the ray-march's volumes).
    SceneUintVolume,
    /// A write-only storage texture of the slot's format.
    Output(Slot),
    /// A filterable 2D float texture not in the graph (`textureSampleLevel`).
    FilterableTexture,
    /// A filterable 2D-array float texture not in the graph.
    FilterableTextureArray,
    /// A sampled (`textureLoad`) 2D-array float texture not in the graph (the other objects'
    /// caster maps).
    FloatTextureArray,
    /// A filtering sampler.
    Sampler,
    /// A read-write storage buffer of `array<atomic<u32>>` (counters).
    Counters,
}

/// One binding: its WGSL name, kind and stages; its number is its index in the group.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Binding {
    pub(crate) name: &'static str,
    pub(crate) kind: BindingKind,
    pub(crate) visibility: wgpu::ShaderStages,
}

/// A bind group layout as a table.
#[derive(Clone, Debug)]
pub(crate) struct BindGroupDecl {
    /// Label and name of the generated include.
    pub(crate) include: &'static str,
    /// Group index in every pipeline that uses it.
    pub(crate) group: u32,
    pub(crate) bindings: Vec<Binding>,
}

const ALL_STAGES: wgpu::ShaderStages =
    wgpu::ShaderStages::VERTEX_FRAGMENT.union(wgpu::ShaderStages::COMPUTE);

fn binding(name: &'static str, kind: BindingKind, visibility: wgpu::ShaderStages) -> Binding {
    Binding {
        name,
        kind,
        visibility,
    }
}

/// Group 0 of the light, camera and gather passes: frame and media uniforms.
pub(crate) fn frame_group() -> BindGroupDecl {
    BindGroupDecl {
        include: "frame_bindings.wgsl",
        group: 0,
        bindings: vec![
            binding("frame", BindingKind::Uniform("Frame"), ALL_STAGES),
            binding("media", BindingKind::Uniform("Media"), ALL_STAGES),
        ],
    }
}

/// Names of the LUT bindings, `lut0` ..
const LUT_NAMES: [&str; LUT_BINDINGS] = [
    "lut0", "lut1", "lut2", "lut3", "lut4", "lut5", "lut6", "lut7",
];

/// Group 1: what depends only on the bake, and the opaque surfaces' textures. The raster passes
/// and the gather read the voxel-to-surface-id volume and the surface points and normals
/// (textures); the gather alone the LUT (storage buffers), so each stage stays within the default
/// eight storage buffers; the camera pass alone the opaque surfaces' textures. The ray-march's
/// volumes, the gather's alone too, are in its group 2.
pub(crate) fn scene_group() -> BindGroupDecl {
    let fragment = wgpu::ShaderStages::FRAGMENT;
    let compute = wgpu::ShaderStages::COMPUTE;
    let mut bindings = vec![
        binding("scene", BindingKind::Uniform("Scene"), ALL_STAGES),
        binding(
            "voxel_ids",
            BindingKind::SceneUintVolume,
            fragment | compute,
        ),
        binding(
            "surface_points",
            BindingKind::SceneFloatTexture,
            fragment | compute,
        ),
        binding(
            "surface_normals",
            BindingKind::SceneFloatTexture,
            fragment | compute,
        ),
    ];
    bindings.extend(
        LUT_NAMES
            .iter()
            .map(|n| binding(n, BindingKind::StorageWords, compute)),
    );
    // The opaque surfaces' base-colour textures, for the camera pass (gpu::opaque_textures).
    bindings.extend([
        binding(
            "opaque_textures",
            BindingKind::FilterableTextureArray,
            fragment,
        ),
        binding("opaque_sampler", BindingKind::Sampler, fragment),
        binding("opaque_texture_words", BindingKind::StorageWords, fragment),
    ]);
    BindGroupDecl {
        include: "scene_bindings.wgsl",
        group: 1,
        bindings,
    }
}

/// Group 2 of the gather: the targets it reads and the ones it writes.
pub(crate) fn gather_targets_group() -> BindGroupDecl {
    let c = wgpu::ShaderStages::COMPUTE;
    let read = |name, slot| binding(name, BindingKind::Target(slot), c);
    let write = |name, slot| binding(name, BindingKind::Output(slot), c);
    BindGroupDecl {
        include: "gather_targets.wgsl",
        group: 2,
        bindings: vec![
            read("cam_position", Slot::CameraPosition),
            read("cam_normal", Slot::CameraNormal),
            read("cam_id", Slot::CameraId),
            read("light_irradiance", Slot::LightIrradiance),
            read("light_vnm", Slot::LightVnm),
            read("light_position", Slot::LightPosition),
            read("light_coverage", Slot::LightCoverage),
            read("light_tint", Slot::LightTint),
            write("out_radiance", Slot::Radiance),
            write("out_tau", Slot::Tau),
            write("out_centre_tau", Slot::CentreTau),
            write("out_transmittance", Slot::Transmittance),
            // [0]: taps whose pair the light-space tau table lacks (ray-march instead).
            binding("tau_fallbacks", BindingKind::Counters, c),
            // `trace`: per pixel and tap, the tau traced on the CPU (rgb); one entry otherwise.
            binding("traced_tau", BindingKind::StorageArray("vec4<f32>"), c),
            // The radiance of the frame's lights before this one (`frame.light_index` > 0).
            binding("previous_radiance", BindingKind::FloatTexture, c),
            // The ray-march's volumes (the bake's; here, not in group 1, so that the other
            // passes reading group 1 stay within 16 sampled textures a stage).
            binding("raymarch_cells", BindingKind::SceneUintVolume, c),
            binding("raymarch_field", BindingKind::SceneUintVolume, c),
        ],
    }
}

/// Group 1 of the coverage pass: the light maps it box-filters and the coverage map it writes.
pub(crate) fn tap_coverage_group() -> BindGroupDecl {
    let c = wgpu::ShaderStages::COMPUTE;
    BindGroupDecl {
        include: "tap_coverage_targets.wgsl",
        group: 1,
        bindings: vec![
            binding("light_vnm", BindingKind::Target(Slot::LightVnm), c),
            binding(
                "light_irradiance",
                BindingKind::Target(Slot::LightIrradiance),
                c,
            ),
            binding("out_coverage", BindingKind::Output(Slot::LightCoverage), c),
        ],
    }
}

/// Group 1 of the reflect pass: the camera G-buffer and the light's first-surface positions
/// (for the highlight's shadow) it reads, and the reflection it writes.
pub(crate) fn reflect_targets_group() -> BindGroupDecl {
    let c = wgpu::ShaderStages::COMPUTE;
    BindGroupDecl {
        include: "reflect_targets.wgsl",
        group: 1,
        bindings: vec![
            binding("cam_position", BindingKind::Target(Slot::CameraPosition), c),
            binding("cam_normal", BindingKind::Target(Slot::CameraNormal), c),
            binding(
                "light_position",
                BindingKind::Target(Slot::LightPosition),
                c,
            ),
            binding("shadow_height", BindingKind::Target(Slot::ShadowHeight), c),
            binding("casters", BindingKind::Uniform("Casters"), c),
            binding("caster_maps", BindingKind::FloatTextureArray, c),
            binding("out_reflect", BindingKind::Output(Slot::Reflect), c),
            // The reflection of the frame's lights before this one.
            binding("previous_reflect", BindingKind::FloatTexture, c),
        ],
    }
}

/// Group 1 of the environment pass: its uniforms, the camera G-buffer, the environment's
/// map and prefiltered levels with their sampler, the opaque surfaces' materials, and the
/// environment term it writes.
pub(crate) fn environment_group() -> BindGroupDecl {
    let c = wgpu::ShaderStages::COMPUTE;
    BindGroupDecl {
        include: "environment_bindings.wgsl",
        group: 1,
        bindings: vec![
            binding("env", BindingKind::Uniform("Environment"), c),
            binding("cam_position", BindingKind::Target(Slot::CameraPosition), c),
            binding("cam_normal", BindingKind::Target(Slot::CameraNormal), c),
            binding("cam_texture", BindingKind::Target(Slot::CameraTexture), c),
            binding("env_sky", BindingKind::FilterableTexture, c),
            binding("env_levels", BindingKind::FilterableTextureArray, c),
            binding("env_sampler", BindingKind::Sampler, c),
            binding(
                "opaque_materials",
                BindingKind::StorageArray("OpaqueMaterial"),
                c,
            ),
            binding("out_environment", BindingKind::Output(Slot::Environment), c),
        ],
    }
}

/// Group 1 of the see-through pass: the environment as the environment pass binds it, the
/// camera's positions, each pixel's path through the media, the ground, and the term it
/// writes.
pub(crate) fn see_through_group() -> BindGroupDecl {
    let c = wgpu::ShaderStages::COMPUTE;
    BindGroupDecl {
        include: "see_through_bindings.wgsl",
        group: 1,
        bindings: vec![
            binding("env", BindingKind::Uniform("Environment"), c),
            binding("cam_position", BindingKind::Target(Slot::CameraPosition), c),
            binding("env_sky", BindingKind::FilterableTexture, c),
            binding("env_levels", BindingKind::FilterableTextureArray, c),
            binding("env_sampler", BindingKind::Sampler, c),
            binding("view_paths", BindingKind::StorageArray("ViewPath"), c),
            binding(
                "opaque_materials",
                BindingKind::StorageArray("OpaqueMaterial"),
                c,
            ),
            binding("seen", BindingKind::Uniform("SeeThrough"), c),
            // The ground pass's output of this frame (a graph target of an earlier run: the
            // pass runs after every light's), or a placeholder without the ground.
            binding("ground", BindingKind::FloatTexture, c),
            binding("out_see_through", BindingKind::Output(Slot::SeeThrough), c),
        ],
    }
}

/// Group 2 of the ground pass: its uniforms, the camera's coverage, the light and light-exit
/// maps it reads, and the ground and its shadow it writes.
pub(crate) fn ground_targets_group() -> BindGroupDecl {
    let c = wgpu::ShaderStages::COMPUTE;
    let read = |name, slot| binding(name, BindingKind::Target(slot), c);
    let write = |name, slot| binding(name, BindingKind::Output(slot), c);
    BindGroupDecl {
        include: "ground_targets.wgsl",
        group: 2,
        bindings: vec![
            binding("ground", BindingKind::Uniform("Ground"), c),
            read("cam_position", Slot::CameraPosition),
            read("light_irradiance", Slot::LightIrradiance),
            read("light_vnm", Slot::LightVnm),
            read("light_position", Slot::LightPosition),
            read("exit_ft", Slot::LightExitFt),
            read("exit_id", Slot::LightExitId),
            read("exit_position", Slot::LightExitPosition),
            read("cam_normal", Slot::CameraNormal),
            read("cam_texture", Slot::CameraTexture),
            read("shadow_height", Slot::ShadowHeight),
            binding("casters", BindingKind::Uniform("Casters"), c),
            binding("caster_maps", BindingKind::FloatTextureArray, c),
            binding(
                "opaque_materials",
                BindingKind::StorageArray("OpaqueMaterial"),
                c,
            ),
            // The see-through paths of the frame: what each object pixel sees behind the object.
            binding("view_paths", BindingKind::StorageArray("ViewPath"), c),
            write("out_ground", Slot::Ground),
            write("out_ground_shadow", Slot::GroundShadow),
            // The ground of the frame's lights before this one (rgb).
            binding("previous_ground", BindingKind::FloatTexture, c),
        ],
    }
}

/// Group 2 of the caster pass: the light maps and light-exit maps it reads (with the bake,
/// group 1, for the LUT) and the caster map it writes.
pub(crate) fn caster_group() -> BindGroupDecl {
    let c = wgpu::ShaderStages::COMPUTE;
    let read = |name, slot| binding(name, BindingKind::Target(slot), c);
    BindGroupDecl {
        include: "caster_targets.wgsl",
        group: 2,
        bindings: vec![
            read("light_irradiance", Slot::LightIrradiance),
            read("light_vnm", Slot::LightVnm),
            read("light_position", Slot::LightPosition),
            read("exit_ft", Slot::LightExitFt),
            read("exit_id", Slot::LightExitId),
            read("exit_position", Slot::LightExitPosition),
            binding("out_caster", BindingKind::Output(Slot::CasterMap), c),
        ],
    }
}

/// Group 1 of the tint pass: the other objects' casters, the light map's surface points, and
/// the tint it writes.
pub(crate) fn tint_group() -> BindGroupDecl {
    let c = wgpu::ShaderStages::COMPUTE;
    BindGroupDecl {
        include: "tint_targets.wgsl",
        group: 1,
        bindings: vec![
            binding("casters", BindingKind::Uniform("Casters"), c),
            binding("caster_maps", BindingKind::FloatTextureArray, c),
            binding(
                "light_position",
                BindingKind::Target(Slot::LightPosition),
                c,
            ),
            binding("out_tint", BindingKind::Output(Slot::LightTint), c),
        ],
    }
}

/// Group 2 of the light pass: the opaque surfaces' shadow map, which takes the light from the
/// object's points behind them.
pub(crate) fn light_targets_group() -> BindGroupDecl {
    BindGroupDecl {
        include: "light_targets.wgsl",
        group: 2,
        bindings: vec![binding(
            "shadow_height",
            BindingKind::Target(Slot::ShadowHeight),
            wgpu::ShaderStages::FRAGMENT,
        )],
    }
}

/// Group 0 of the display pass.
pub(crate) fn display_group() -> BindGroupDecl {
    let f = wgpu::ShaderStages::FRAGMENT;
    let read = |name, slot| binding(name, BindingKind::Target(slot), f);
    BindGroupDecl {
        include: "display_bindings.wgsl",
        group: 0,
        bindings: vec![
            binding("display", BindingKind::Uniform("Display"), f),
            read("radiance", Slot::Radiance),
            read("tau", Slot::Tau),
            read("camera_id", Slot::CameraId),
            // A layer's depth and which pixels are its object's.
            read("cam_position", Slot::CameraPosition),
            read("light_irradiance", Slot::LightIrradiance),
            read("light_vnm", Slot::LightVnm),
            binding("compare", BindingKind::FloatTexture, f),
            // The latest frame's reflection, or a black placeholder when it had none (the reflect
            // pass does not run then), so it is not a graph read.
            binding("reflection", BindingKind::FloatTexture, f),
            // The environment term (reflection on the object, the background elsewhere), or the
            // black placeholder, likewise.
            binding("environment", BindingKind::FloatTexture, f),
            // The ground (rgb, alpha its weight over the background), or the placeholder.
            binding("ground", BindingKind::FloatTexture, f),
            // The see-through term (rgb, alpha its weight over the transmission term), or the
            // placeholder (weight 0: the transmission term alone).
            binding("see_through", BindingKind::FloatTexture, f),
        ],
    }
}

/// Group 0 of the mesh tracer (shaders/mesh_trace.wgsl): its scene uniforms, the flattened BVH
/// and the triangles ([`crate::trace::mesh_bvh`]).
pub(crate) fn mesh_bvh_group() -> BindGroupDecl {
    let c = wgpu::ShaderStages::COMPUTE;
    BindGroupDecl {
        include: "mesh_bvh_bindings.wgsl",
        group: 0,
        bindings: vec![
            binding("trace", BindingKind::Uniform("Trace"), c),
            binding("trace_nodes", BindingKind::StorageArray("BvhNode"), c),
            binding(
                "trace_triangles",
                BindingKind::StorageArray("TraceTriangle"),
                c,
            ),
            // Open meshes' winding lattices (mesh_bvh.rs documents both layouts).
            binding("trace_lattice", BindingKind::SceneUintVolume, c),
            binding("trace_fine", BindingKind::StorageWords, c),
        ],
    }
}

/// Group 1 of the pair-trace pass: the dispatch, its point pairs and its output
/// ([`crate::trace::gpu_tracer::GpuPairTracer`] documents the layouts).
pub(crate) fn trace_pairs_group() -> BindGroupDecl {
    let c = wgpu::ShaderStages::COMPUTE;
    BindGroupDecl {
        include: "trace_pairs_bindings.wgsl",
        group: 1,
        bindings: vec![
            binding("pairs_info", BindingKind::Uniform("TracePairs"), c),
            binding("pairs", BindingKind::StorageArray("vec4<f32>"), c),
            binding("pair_out", BindingKind::StorageArrayOut("u32"), c),
        ],
    }
}

/// Group 0 of the table-search pass ([`crate::tables::gpu_search`] documents the layouts): the light
/// map, the rows' light-space texel positions, the rows' counts then offsets, their ids, the
/// surface voxels' inner points and the expanded segments, and a status counter.
pub(crate) fn table_search_group() -> BindGroupDecl {
    let c = wgpu::ShaderStages::COMPUTE;
    BindGroupDecl {
        include: "table_search_bindings.wgsl",
        group: 0,
        bindings: vec![
            binding("search", BindingKind::Uniform("TableSearch"), c),
            binding("light_vnm", BindingKind::Target(Slot::LightVnm), c),
            binding("row_texel", BindingKind::StorageArray("vec2<f32>"), c),
            binding("row_words", BindingKind::StorageArrayOut("u32"), c),
            binding("row_ids", BindingKind::StorageArrayOut("u32"), c),
            binding("inner_points", BindingKind::StorageArray("vec4<f32>"), c),
            binding(
                "pair_segments",
                BindingKind::StorageArrayOut("vec4<f32>"),
                c,
            ),
            binding("search_status", BindingKind::Counters, c),
        ],
    }
}

/// Every group, for the shader resolver and the tests.
pub(crate) fn all_groups() -> [BindGroupDecl; 15] {
    [
        caster_group(),
        tint_group(),
        tap_coverage_group(),
        ground_targets_group(),
        light_targets_group(),
        frame_group(),
        scene_group(),
        gather_targets_group(),
        reflect_targets_group(),
        environment_group(),
        display_group(),
        see_through_group(),
        mesh_bvh_group(),
        trace_pairs_group(),
        table_search_group(),
    ]
}

fn is_uint(format: wgpu::TextureFormat) -> bool {
    matches!(
        format.sample_type(None, None),
        Some(wgpu::TextureSampleType::Uint)
    )
}

fn sampled(uint: bool, dim: wgpu::TextureViewDimension) -> wgpu::BindingType {
    wgpu::BindingType::Texture {
        sample_type: if uint {
            wgpu::TextureSampleType::Uint
        } else {
            wgpu::TextureSampleType::Float { filterable: false }
        },
        view_dimension: dim,
        multisampled: false,
    }
}

impl BindingKind {
    fn binding_type(self) -> wgpu::BindingType {
        let d2 = wgpu::TextureViewDimension::D2;
        match self {
            BindingKind::Uniform(_) => wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            BindingKind::StorageWords | BindingKind::StorageArray(_) => wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            BindingKind::StorageArrayOut(_) => wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: false },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            BindingKind::Target(slot) => sampled(is_uint(slot.format()), d2),
            BindingKind::FloatTexture | BindingKind::SceneFloatTexture => sampled(false, d2),
            BindingKind::FloatTextureArray => sampled(false, wgpu::TextureViewDimension::D2Array),
            BindingKind::SceneUintVolume => sampled(true, wgpu::TextureViewDimension::D3),
            BindingKind::Output(slot) => wgpu::BindingType::StorageTexture {
                access: wgpu::StorageTextureAccess::WriteOnly,
                format: slot.format(),
                view_dimension: d2,
            },
            BindingKind::FilterableTexture | BindingKind::FilterableTextureArray => {
                wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: if self == BindingKind::FilterableTexture {
                        d2
                    } else {
                        wgpu::TextureViewDimension::D2Array
                    },
                    multisampled: false,
                }
            }
            BindingKind::Sampler => wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            BindingKind::Counters => wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: false },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
        }
    }

    fn wgsl(self, name: &str) -> String {
        let texture = |uint: bool| {
            if uint {
                "texture_2d<u32>"
            } else {
                "texture_2d<f32>"
            }
        };
        match self {
            BindingKind::Uniform(ty) => format!("var<uniform> {name}: {ty};"),
            BindingKind::StorageWords => format!("var<storage, read> {name}: array<u32>;"),
            BindingKind::StorageArray(ty) => format!("var<storage, read> {name}: array<{ty}>;"),
            BindingKind::StorageArrayOut(ty) => {
                format!("var<storage, read_write> {name}: array<{ty}>;")
            }
            BindingKind::Target(slot) => {
                format!("var {name}: {};", texture(is_uint(slot.format())))
            }
            BindingKind::FloatTexture
            | BindingKind::SceneFloatTexture
            | BindingKind::FilterableTexture => {
                format!("var {name}: texture_2d<f32>;")
            }
            BindingKind::FilterableTextureArray | BindingKind::FloatTextureArray => {
                format!("var {name}: texture_2d_array<f32>;")
            }
            BindingKind::Sampler => format!("var {name}: sampler;"),
            BindingKind::SceneUintVolume => format!("var {name}: texture_3d<u32>;"),
            BindingKind::Output(slot) => format!(
                "var {name}: texture_storage_2d<{}, write>;",
                storage_format_wgsl(slot.format())
            ),
            BindingKind::Counters => {
                format!("var<storage, read_write> {name}: array<atomic<u32>>;")
            }
        }
    }
}

/// The WGSL texel format of a storage texture.
fn storage_format_wgsl(format: wgpu::TextureFormat) -> &'static str {
    match format {
        wgpu::TextureFormat::Rgba32Float => "rgba32float",
        wgpu::TextureFormat::Rgba16Float => "rgba16float",
        wgpu::TextureFormat::R32Uint => "r32uint",
        wgpu::TextureFormat::R32Float => "r32float",
        _ => "unsupported_storage_format",
    }
}

impl BindGroupDecl {
    /// The graph slots the group samples (what a pass using it reads).
    pub(crate) fn read_slots(&self) -> Vec<Slot> {
        self.bindings
            .iter()
            .filter_map(|b| match b.kind {
                BindingKind::Target(slot) => Some(slot),
                _ => None,
            })
            .collect()
    }

    /// The graph slots the group writes as storage textures.
    pub(crate) fn written_slots(&self) -> Vec<Slot> {
        self.bindings
            .iter()
            .filter_map(|b| match b.kind {
                BindingKind::Output(slot) => Some(slot),
                _ => None,
            })
            .collect()
    }

    /// The targets a compute pass with this group writes, at the frame's output size: storage
    /// textures that later passes sample and the read-back copies.
    pub(crate) fn output_targets(&self, size: FrameSize) -> Vec<(Slot, TargetDesc)> {
        self.written_slots()
            .into_iter()
            .map(|slot| {
                let (width, height) = slot.compute_extent(size);
                let desc = TargetDesc {
                    width,
                    height,
                    format: slot.format(),
                    usage: wgpu::TextureUsages::STORAGE_BINDING
                        | wgpu::TextureUsages::TEXTURE_BINDING
                        | wgpu::TextureUsages::COPY_SRC,
                };
                (slot, desc)
            })
            .collect()
    }

    /// The wgpu layout entries, binding `i` for table row `i`.
    pub(crate) fn layout_entries(&self) -> Vec<wgpu::BindGroupLayoutEntry> {
        self.bindings
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupLayoutEntry {
                binding: i as u32,
                visibility: b.visibility,
                ty: b.kind.binding_type(),
                count: None,
            })
            .collect()
    }

    /// Creates the layout.
    pub(crate) fn create_layout(&self, device: &wgpu::Device) -> wgpu::BindGroupLayout {
        device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(self.include),
            entries: &self.layout_entries(),
        })
    }

    /// Creates a bind group from one resource per table row, in order.
    pub(crate) fn create_group(
        &self,
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        resources: Vec<wgpu::BindingResource<'_>>,
    ) -> wgpu::BindGroup {
        debug_assert_eq!(resources.len(), self.bindings.len(), "{}", self.include);
        let entries: Vec<_> = resources
            .into_iter()
            .enumerate()
            .map(|(i, resource)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource,
            })
            .collect();
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(self.include),
            layout,
            entries: &entries,
        })
    }

    /// The generated WGSL include.
    pub(crate) fn wgsl(&self) -> String {
        let mut out = format!(
            "// Generated from crates/vnm-render/src/program/bindings.rs (group {}).\n",
            self.group
        );
        for (i, b) in self.bindings.iter().enumerate() {
            out.push_str(&format!(
                "@group({}) @binding({i}) {}\n",
                self.group,
                b.kind.wgsl(b.name)
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_group_fits_the_storage_limits_per_stage() {
        // The default limits plus the gather's one counter buffer past the eight LUT bindings
        // ([`crate::model::limits::REQUIRED_STORAGE_BUFFERS`], checked against the device at upload).
        let limits = wgpu::Limits {
            max_storage_buffers_per_shader_stage: crate::model::limits::REQUIRED_STORAGE_BUFFERS,
            ..wgpu::Limits::default()
        };
        for stage in [
            wgpu::ShaderStages::VERTEX,
            wgpu::ShaderStages::FRAGMENT,
            wgpu::ShaderStages::COMPUTE,
        ] {
            let mut buffers = 0;
            let mut textures = 0;
            for g in [frame_group(), scene_group(), gather_targets_group()] {
                for b in g.bindings.iter().filter(|b| b.visibility.contains(stage)) {
                    match b.kind {
                        BindingKind::StorageWords | BindingKind::Counters => buffers += 1,
                        BindingKind::Output(_) => textures += 1,
                        _ => {}
                    }
                }
            }
            assert!(
                buffers <= limits.max_storage_buffers_per_shader_stage,
                "{stage:?}"
            );
            assert!(
                textures <= limits.max_storage_textures_per_shader_stage,
                "{stage:?}"
            );
        }
    }

    #[test]
    fn generated_bindings_are_numbered_by_row() {
        let text = gather_targets_group().wgsl();
        assert!(text.contains("@group(2) @binding(0) var cam_position: texture_2d<f32>;"));
        assert!(text.contains("@group(2) @binding(2) var cam_id: texture_2d<u32>;"));
        assert!(text.contains(
            "@group(2) @binding(9) var out_tau: texture_storage_2d<rgba16float, write>;"
        ));
        assert!(!text.contains("unsupported"));
    }
}

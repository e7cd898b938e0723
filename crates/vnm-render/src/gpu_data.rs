//! Every struct shared with WGSL: `#[repr(C)]`, bytemuck `Pod`, a size check, and the WGSL
//! struct it mirrors (shaders/common.wgsl).

use bytemuck::{Pod, Zeroable};

/// Per-frame uniforms. Mirrors `Frame` in shaders/common.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FrameUniforms {
    /// Camera clip space from world space (column-major).
    pub clip_from_world: [[f32; 4]; 4],
    /// Light clip space (orthographic, NDC xy in [-1, 1], depth in [0, 1]) from world space.
    pub light_from_world: [[f32; 4]; 4],
    /// xyz: camera position.
    pub camera_pos: [f32; 4],
    /// xyz: unit direction towards the light.
    pub light_dir: [f32; 4],
    /// rgb: irradiance of the directional light.
    pub irradiance: [f32; 4],
    /// xyz: grid origin, w: voxel size.
    pub grid_origin: [f32; 4],
    /// xyz: voxel counts, w: surface voxel count.
    pub grid_dims: [u32; 4],
    /// Method, tap count, LUT channel count, LUT words per storage chunk.
    pub counts: [u32; 4],
    /// Light map width, height; output width, height.
    pub sizes: [u32; 4],
    /// LUT bits per entry, LUT chunk count, raymarch steps (0 = exact DDA), 0.
    pub lut: [u32; 4],
    /// LUT scale, tap radius in light NDC units, 0, 0.
    pub scalars: [f32; 4],
    /// xy: tap offset in units of the radius, z: weight.
    pub taps: [[f32; 4]; 64],
}
const _: () = assert!(std::mem::size_of::<FrameUniforms>() == 128 + 9 * 16 + 64 * 16);

/// Media table. Mirrors `Media` in shaders/common.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct MediaUniforms {
    /// Per medium: rgb sigma_t (zero for void media), a: ior.
    pub medium: [[f32; 4]; 256],
    /// Per LUT channel: rgb sigma_t of the medium that owns it.
    pub channel: [[f32; 4]; 256],
}
const _: () = assert!(std::mem::size_of::<MediaUniforms>() == 2 * 256 * 16);

/// One mesh vertex. Mirrors `VertexIn` in shaders/common.wgsl (locations 0, 1, 2).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuVertex {
    /// World position.
    pub position: [f32; 3],
    /// Unit shading normal.
    pub normal: [f32; 3],
    /// Medium index.
    pub medium: u32,
}
const _: () = assert!(std::mem::size_of::<GpuVertex>() == 28);

impl GpuVertex {
    /// The vertex buffer layout matching `VertexIn`.
    pub const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<GpuVertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Uint32],
    };
}

/// Display-pass uniforms. Mirrors `Display` in shaders/display.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct DisplayUniforms {
    /// Display mode, view width, view height, light-map side.
    pub mode: [u32; 4],
    /// Comparison image width, height, 0, 0.
    pub compare: [u32; 4],
    /// Exposure, difference scale (full colour at this exposed difference), tau at the top of
    /// the heat map, 0.
    pub scalars: [f32; 4],
    /// rgb: linear background colour, a: 1.
    pub background: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<DisplayUniforms>() == 64);

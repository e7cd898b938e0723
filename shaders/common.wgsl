// Shared by every pass: frame uniforms, the media table, the vertex layout and optics.
// Mirrors crates/vnm-render/src/gpu_data.rs (`FrameUniforms`, `MediaUniforms`, `GpuVertex`).

const SENTINEL: u32 = 0xffffffffu;
const PI: f32 = 3.141592653589793;
const MAX_TAPS: u32 = 64u;
const METHOD_VNM: u32 = 0u;
const METHOD_TSM: u32 = 1u;
const METHOD_RAYMARCH: u32 = 2u;

struct Frame {
    clip_from_world: mat4x4<f32>,
    light_from_world: mat4x4<f32>,
    // xyz: camera position (world)
    camera_pos: vec4<f32>,
    // xyz: unit direction towards the light
    light_dir: vec4<f32>,
    // rgb: irradiance I of the directional light
    irradiance: vec4<f32>,
    // xyz: grid origin (min corner of voxel 0), w: voxel size
    grid_origin: vec4<f32>,
    // xyz: voxel counts, w: surface voxel count
    grid_dims: vec4<u32>,
    // method, tap count, LUT channel count, LUT words per storage chunk
    counts: vec4<u32>,
    // light map width, height; output width, height
    sizes: vec4<u32>,
    // LUT bits per entry (8 or 16), LUT chunk count, raymarch steps (0 = exact DDA), unused
    lut: vec4<u32>,
    // LUT scale (world length per step), tap radius in light NDC units, unused, unused
    scalars: vec4<f32>,
    // xy: tap offset in units of the radius, z: weight
    taps: array<vec4<f32>, 64>,
}

struct Media {
    // rgb: sigma_t (zero for void media), a: ior
    medium: array<vec4<f32>, 256>,
    // rgb: sigma_t of the medium owning LUT channel c
    channel: array<vec4<f32>, 256>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> media: Media;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) medium: u32,
}

struct Varyings {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) @interpolate(flat) medium: u32,
}

fn transform_vertex(v: VertexIn, clip_from_world: mat4x4<f32>) -> Varyings {
    var out: Varyings;
    out.clip = clip_from_world * vec4<f32>(v.position, 1.0);
    out.world = v.position;
    out.normal = v.normal;
    out.medium = v.medium;
    return out;
}

fn safe_normalize(v: vec3<f32>) -> vec3<f32> {
    let l2 = dot(v, v);
    if (l2 > 1e-30) {
        return v * inverseSqrt(l2);
    }
    return vec3<f32>(0.0, 1.0, 0.0);
}

// 1 - Fresnel reflectance of an unpolarized ray entering a dielectric of relative index `eta`,
// `cos_i` the cosine with the normal on the exterior side. 0 at grazing; never NaN.
fn fresnel_transmittance(eta_in: f32, cos_in: f32) -> f32 {
    let eta = max(eta_in, 1e-3);
    let cos_i = clamp(abs(cos_in), 0.0, 1.0);
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0) {
        return 0.0;
    }
    let cos_t = sqrt(1.0 - sin2_t);
    let rs_den = cos_i + eta * cos_t;
    let rp_den = eta * cos_i + cos_t;
    if (rs_den <= 0.0 || rp_den <= 0.0) {
        return 0.0;
    }
    let rs = (cos_i - eta * cos_t) / rs_den;
    let rp = (eta * cos_i - cos_t) / rp_den;
    return clamp(1.0 - 0.5 * (rs * rs + rp * rp), 0.0, 1.0);
}

// Display pass (full-screen triangle): turns the linear HDR radiance (the reflect pass's
// reflection + the gather's transmission), or one of the debug views, into the app's
// Rgba8UnormSrgb view texture (the target format applies the sRGB transfer function, so every
// colour written here is linear). The tone map has a CPU twin: crates/vnm-render/src/model/tonemap.rs.
// Reads: radiance, mean tau, camera surface ids, irradiance map, VNM, a comparison image, the
// reflection, the environment term and the see-through term (black placeholders for frames
// without).
// Uniforms and bindings are generated (gpu_data.rs, bindings.rs); the colour maps have CPU twins
// in crates/vnm-render/src/model/display.rs (`heat_colour`, `diverging_colour`, `id_colour`).

#include "gpu_types.wgsl"
#include "display_bindings.wgsl"

@vertex
fn vs_display(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let lo = x / 12.92;
    let hi = pow((x + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, x <= vec3<f32>(0.04045));
}

// Inferno colour map (sRGB), polynomial fit; t in [0, 1].
fn heat_colour(t_in: f32) -> vec3<f32> {
    let t = clamp(t_in, 0.0, 1.0);
    let c0 = vec3<f32>(0.00021894037, 0.0016510046, -0.019480898);
    let c1 = vec3<f32>(0.10651342, 0.56395644, 3.9327124);
    let c2 = vec3<f32>(11.602493, -3.972854, -15.942394);
    let c3 = vec3<f32>(-41.703995, 17.436399, 44.354145);
    let c4 = vec3<f32>(77.162936, -33.402359, -81.807309);
    let c5 = vec3<f32>(-71.319428, 32.626064, 73.20952);
    let c6 = vec3<f32>(25.131126, -12.242669, -23.070325);
    return clamp(c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * (c5 + t * c6))))), vec3<f32>(0.0), vec3<f32>(1.0));
}

// Blue - light grey - red (sRGB); t in [-1, 1], 0 = no difference.
fn diverging_colour(t_in: f32) -> vec3<f32> {
    let t = clamp(t_in, -1.0, 1.0);
    let mid = vec3<f32>(0.866, 0.866, 0.866);
    let neg = vec3<f32>(0.231, 0.298, 0.753);
    let pos = vec3<f32>(0.706, 0.016, 0.149);
    if (t < 0.0) {
        return mix(mid, neg, -t);
    }
    return mix(mid, pos, t);
}

// A distinct bright colour per surface id (sRGB).
fn id_colour(id: u32) -> vec3<f32> {
    var h = id * 747796405u + 2891336453u;
    h = ((h >> ((h >> 28u) + 4u)) ^ h) * 277803737u;
    h = (h >> 22u) ^ h;
    let rgb = vec3<u32>(h & 255u, (h >> 8u) & 255u, (h >> 16u) & 255u);
    return vec3<f32>(64u + (rgb * 191u) / 255u) / 255.0;
}

fn luminance(c: vec3<f32>) -> f32 {
    return dot(c, vec3<f32>(0.2126, 0.7152, 0.0722));
}

// Texel of the light maps under view pixel `px` (the map fitted as a centred square), or -1.
fn light_map_texel(px: vec2<f32>) -> vec2<i32> {
    let view = vec2<f32>(display.view_size);
    let side = min(view.x, view.y);
    let origin = 0.5 * (view - vec2<f32>(side));
    let uv = (px - origin) / side;
    if (any(uv < vec2<f32>(0.0)) || any(uv >= vec2<f32>(1.0))) {
        return vec2<i32>(-1);
    }
    let n = f32(display.light_map_size);
    return vec2<i32>(min(floor(uv * n), vec2<f32>(n - 1.0)));
}

fn exposed(c: vec3<f32>) -> vec3<f32> {
    return clamp(c * display.exposure, vec3<f32>(0.0), vec3<f32>(1.0));
}

// Khronos PBR Neutral (reference GLSL `PBRNeutralToneMapping`) of linear rgb >= 0.
fn pbr_neutral(rgb: vec3<f32>) -> vec3<f32> {
    let start_compression = 0.8 - 0.04;
    let desaturation = 0.15;
    var c = max(rgb, vec3<f32>(0.0));
    let x = min(c.r, min(c.g, c.b));
    var offset = 0.04;
    if (x < 0.08) {
        offset = x - 6.25 * x * x;
    }
    c = c - vec3<f32>(offset);
    let peak = max(c.r, max(c.g, c.b));
    if (peak < start_compression) {
        return clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    }
    let d = 1.0 - start_compression;
    let new_peak = 1.0 - d * d / (peak + d - start_compression);
    c = c * (new_peak / peak);
    let g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
    return clamp(mix(c, vec3<f32>(new_peak), g), vec3<f32>(0.0), vec3<f32>(1.0));
}

// Exposure, then the frame's curve (mirrors `tone_map` in tonemap.rs).
fn tone_map(c: vec3<f32>) -> vec3<f32> {
    if (display.tone_map == TONEMAP_CLIP) {
        return exposed(c);
    }
    return pbr_neutral(c * display.exposure);
}

@fragment
fn fs_display(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return display_colour(frag.xy);
}

struct LayerOut {
    @location(0) colour: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

// A layer of a scene of several objects (passes/display.rs, `DisplayLayer`): the frame drawn into
// its window of the scene's target under a shared depth, half the distance to the camera per
// `depth_scale` on a surface, 0.75 on the background (the target is cleared to 1). The base
// layer draws every pixel; another object's layer only the pixels its gather covered.
@fragment
fn fs_display_layer(@builtin(position) frag: vec4<f32>) -> LayerOut {
    let local = frag.xy - vec2<f32>(display.origin);
    let px = vec2<i32>(local);
    let pos = textureLoad(cam_position, px, 0);
    let on_object = pos.w > 0.5 && textureLoad(radiance, px, 0).a > 0.5;
    if (display.layer == LAYER_OBJECT && !on_object) {
        discard;
    }
    var depth = 0.75;
    if (abs(pos.w) > 0.5) {
        depth = 0.5 * clamp(distance(pos.xyz, display.camera_position) * display.depth_scale, 0.0, 1.0);
    }
    return LayerOut(display_colour(local), depth);
}

// What pixel `at` (of the frame) shows.
fn display_colour(at: vec2<f32>) -> vec4<f32> {
    let frag = vec4<f32>(at, 0.0, 1.0);
    let px = vec2<i32>(frag.xy);
    let bg = vec4<f32>(display.background, 1.0);
    let mode = display.mode;
    if (mode == MODE_IRRADIANCE || mode == MODE_VNM) {
        let t = light_map_texel(frag.xy);
        if (t.x < 0) {
            return bg;
        }
        if (mode == MODE_IRRADIANCE) {
            // E / pi: the radiance of a white diffuser under that irradiance.
            return vec4<f32>(exposed(textureLoad(light_irradiance, t, 0).rgb / PI), 1.0);
        }
        let id = textureLoad(light_vnm, t, 0).r;
        if (id == SENTINEL) {
            return bg;
        }
        return vec4<f32>(srgb_to_linear(id_colour(id)), 1.0);
    }
    let vnm = textureLoad(radiance, px, 0);
    let covered = vnm.a > 0.5;
    // The transmission: the VNM term, and the see-through term by its weight (0 without).
    let sp = min(px, vec2<i32>(textureDimensions(see_through)) - vec2<i32>(1));
    let see = textureLoad(see_through, sp, 0);
    let l = vec4<f32>(vnm.rgb * (1.0 - see.a) + see.rgb * see.a, vnm.a);
    let ep = min(px, vec2<i32>(textureDimensions(environment)) - vec2<i32>(1));
    let env_term = textureLoad(environment, ep, 0);
    if (mode == MODE_IDS) {
        let id = textureLoad(camera_id, px, 0).r;
        if (!covered) {
            return bg;
        }
        if (id == SENTINEL) {
            return vec4<f32>(1.0, 0.0, 1.0, 1.0);
        }
        return vec4<f32>(srgb_to_linear(id_colour(id)), 1.0);
    }
    if (mode == MODE_TAU) {
        if (!covered) {
            return bg;
        }
        let t = textureLoad(tau, px, 0);
        if (t.a < 0.5) {
            return vec4<f32>(0.25, 0.25, 0.25, 1.0);
        }
        let mean = (t.r + t.g + t.b) / 3.0;
        let top = max(display.tau_max, 1e-6);
        return vec4<f32>(srgb_to_linear(heat_colour(mean / top)), 1.0);
    }
    if (mode == MODE_DIFFERENCE) {
        let size = vec2<f32>(display.view_size);
        let csize = vec2<f32>(display.compare_size);
        let cp = vec2<i32>(min(floor(frag.xy / size * csize), csize - vec2<f32>(1.0)));
        let r = textureLoad(compare, cp, 0);
        let r_covered = r.a > 0.5;
        if (!covered && !r_covered) {
            return bg;
        }
        if (covered != r_covered) {
            // Coverage differs (silhouette of a lower-resolution comparison image).
            return vec4<f32>(0.0, 0.0, 0.0, 1.0);
        }
        let d = (luminance(l.rgb) - luminance(r.rgb)) * display.exposure;
        let scale = max(display.difference_scale, 1e-9);
        return vec4<f32>(srgb_to_linear(diverging_colour(d / scale)), 1.0);
    }
    if (!covered) {
        // The ground over the environment (both tone-mapped like the object) or over the flat
        // background (mixed after the tone map), as `to_srgb8_over` does.
        let gp = min(px, vec2<i32>(textureDimensions(ground)) - vec2<i32>(1));
        let g = textureLoad(ground, gp, 0);
        if (env_term.a > 0.5) {
            // An opaque surface: its shading and the environment's reflection on it.
            return vec4<f32>(tone_map(g.rgb + env_term.rgb), 1.0);
        }
        if (display.env_background != 0u) {
            return vec4<f32>(tone_map(mix(env_term.rgb, g.rgb, g.a)), 1.0);
        }
        return vec4<f32>(mix(bg.rgb, tone_map(g.rgb), g.a), 1.0);
    }
    let rp = min(px, vec2<i32>(textureDimensions(reflection)) - vec2<i32>(1));
    // The environment term holds its reflection on covered pixels (0 without one).
    let env_reflect = select(vec3<f32>(0.0), env_term.rgb, env_term.a > 0.5);
    return vec4<f32>(tone_map(l.rgb + textureLoad(reflection, rp, 0).rgb + env_reflect), 1.0);
}

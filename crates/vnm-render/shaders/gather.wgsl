// Gather pass (compute, one thread per output pixel): for every visible x_out, a normalised
// kernel of taps around its light-space projection; one kernel for every method, only tau differs.
//   L = (1/pi) Ft(eta, w_out) * sum_k w_k Ft_in,k I f(x_in,k) exp(-tau_k) / sum_k w_k
// over the taps that hit, f the light's falloff (1 for a directional light; `light_falloff`).
// With `frame.tap_coverage`, each tap's weight w_k is its cell's mass times the share of the cell
// on the object, from the coverage map (crates/vnm-render/src/model/tap_coverage.rs).
// Reads: camera G-buffer, light maps and their coverage map, LUT chunks, label and voxel-id
// volumes, surface points and normals, and for `trace` the taps' tau traced on the CPU
// (crates/vnm-render/src/cpu/traced_taps.rs). Writes: linear HDR radiance.
// CPU twin: crates/vnm-render/src/cpu/twin.rs.

#include "common.wgsl"

#include "scene.wgsl"
#include "lut.wgsl"
#include "gather_targets.wgsl"

// Outputs (gather_targets.wgsl): out_radiance (linear HDR, alpha = coverage); out_tau (rgb:
// kernel-weighted mean tau over the taps that hit, a: 1 where any tap hit; debug views);
// out_centre_tau (rgb: tau of the centre tap, the light ray through x_out; AOV); out_transmittance
// (rgb: sum_k w_k exp(-tau_k) / sum_k w_k; AOV).

// What `gather` gives for one pixel: the radiance and the AOVs written beside it.
struct Gathered {
    radiance: vec3<f32>,
    // Kernel-weighted mean tau (written to `out_tau`).
    mean_tau: vec4<f32>,
    // The centre tap's tau.
    centre_tau: vec4<f32>,
    // The kernel's transmittance.
    transmittance: vec4<f32>,
}

#include "gather_stencil.wgsl"
#include "gather_vnm_tau.wgsl"
#include "gather_cells.wgsl"
#include "raymarch.wgsl"

// Bilinear sample of the coverage map at light NDC q, edges clamped: (share of the kernel cell
// around q on the object, share * mean Ft, share * mean light NDC xy of the covered part).
// CPU twin: `tap_coverage::sample`.
fn coverage_at(q: vec2<f32>) -> vec4<f32> {
    let side = vec2<i32>(textureDimensions(light_coverage));
    let block = f32(1u << frame.coverage_level);
    let t = vec2<f32>(q.x * 0.5 + 0.5, 0.5 - q.y * 0.5) * vec2<f32>(frame.light_map_size) / block
        - vec2<f32>(0.5);
    let i0 = floor(t);
    let f = t - i0;
    let base = vec2<i32>(i0);
    let hi = side - vec2<i32>(1);
    let a = textureLoad(light_coverage, clamp(base, vec2<i32>(0), hi), 0);
    let b = textureLoad(light_coverage, clamp(base + vec2<i32>(1, 0), vec2<i32>(0), hi), 0);
    let c = textureLoad(light_coverage, clamp(base + vec2<i32>(0, 1), vec2<i32>(0), hi), 0);
    let d = textureLoad(light_coverage, clamp(base + vec2<i32>(1, 1), vec2<i32>(0), hi), 0);
    let top = a * (1.0 - f.x) + b * f.x;
    let bottom = c * (1.0 - f.x) + d * f.x;
    return top * (1.0 - f.y) + bottom * f.y;
}

// The VNM at `texel` (`light_texel`'s result), SENTINEL outside the map.
fn light_vnm_at(texel: vec2<i32>) -> u32 {
    if (texel.x < 0) {
        return SENTINEL;
    }
    return textureLoad(light_vnm, texel, 0).r;
}

// `vnm` tau of one tap whose x_in was taken at light NDC q_in: from the cell table where the
// pixel uses it and it places the tap, else `tau_vnm`; a pair the light-space tau table lacks
// takes the ray-march baseline's tau, counted.
fn tau_vnm_tap(
    stencil: ptr<function, Stencil>,
    cache: ptr<function, SigmaCache>,
    cells: ptr<function, CellPixel>,
    s_in: u32,
    q_in: vec2<f32>,
    x_in: vec3<f32>,
    x_out: vec3<f32>,
    surface_sigma: vec3<f32>,
    use_cells: bool,
) -> vec3<f32> {
    if (use_cells) {
        let sigma = cells_mean_sigma(cells, q_in, x_in);
        if (sigma.found) {
            return sigma.value * distance(x_in, x_out);
        }
    }
    let tau = tau_vnm(stencil, cache, s_in, x_in, x_out, surface_sigma);
    if (!tau.found) {
        atomicAdd(&tau_fallbacks[0], 1u);
        return tau_raymarch(x_in, x_out);
    }
    return tau.value;
}

// `pixel`: the row-major index of the output pixel (`trace` reads its taps' tau by it).
fn gather(
    x_out: vec3<f32>,
    n: vec3<f32>,
    medium: u32,
    s_out: u32,
    cells: bool,
    pixel: u32,
) -> Gathered {
    let w_out = safe_normalize(frame.camera_position - x_out);
    let m = media.medium[medium];
    let ft_out = fresnel_transmittance(m.ior, dot(n, w_out));
    let q_out = light_ndc(x_out);
    let p = q_out.xy;
    // The kernel's radius in light NDC at x_out (w = 1 under the orthographic camera).
    let radius = frame.tap_radius_ndc / q_out.z;
    let method = frame.method;
    var stencil: Stencil;
    var cache: SigmaCache;
    var cell_pixel: CellPixel;
    var use_cells = false;
    if (method == METHOD_VNM && s_out != SENTINEL) {
        if (frame.lookup != LOOKUP_NEAREST) {
            build_stencil(&stencil, x_out, n, s_out);
        } else {
            stencil_of_one(&stencil, s_out);
        }
        if (scene.lut.mode == LUT_MODE_LIGHT) {
            for (var j = 0u; j < stencil.count; j++) {
                stencil.rows[j] = table_row(stencil.ids[j]);
            }
        }
        if (cells && scene.lut.cell_grid > 0u) {
            cell_pixel = cells_for_pixel(p, x_out);
            use_cells = cell_pixel.found;
        }
        // One row (the nearest lookup) costs about what finding the voxels would; with the cell
        // table few taps read the stencil.
        if (stencil.count > 1u && !use_cells) {
            fill_sigma_cache(&cache, &stencil, p, radius, m.sigma_t);
        }
    }
    var sum = vec3<f32>(0.0);
    var tau_sum = vec3<f32>(0.0);
    var t_sum = vec3<f32>(0.0);
    var wsum = 0.0;
    var result: Gathered;
    let tint_side = i32(textureDimensions(light_tint).x);
    for (var k = 0u; k < min(frame.tap_count, MAX_TAPS); k++) {
        let tap = frame.taps[k];
        let q = p + radius * tap.xy;
        var texel = light_texel(q);
        var s_in = light_vnm_at(texel);
        // Where x_in is taken, in light NDC (the cell table's in-cell).
        var q_in = q;
        var weight = tap.z;
        var ft_in: f32;
        if (frame.tap_coverage != 0u) {
            // Coverage-weighted tap (crates/vnm-render/src/model/tap_coverage.rs): the share of its
            // cell on the object, the cell's mean Ft, and x_in at the tap or, where the tap's
            // texel misses, at the covered part's centroid.
            let cover = coverage_at(q);
            if (!(cover.x > COVERAGE_MIN_SHARE)) {
                continue;
            }
            weight *= cover.x;
            ft_in = cover.y / cover.x;
            if (s_in == SENTINEL) {
                // The centroid, nudged off texel edges (`tap_coverage::centroid`).
                let nudge = COVERAGE_NUDGE_TEXELS * 2.0 / f32(frame.light_map_size.x);
                q_in = cover.zw / cover.x + vec2<f32>(nudge, -nudge);
                texel = light_texel(q_in);
                s_in = light_vnm_at(texel);
            }
        }
        if (s_in == SENTINEL) {
            continue;
        }
        if (frame.tap_coverage == 0u) {
            ft_in = textureLoad(light_irradiance, texel, 0).a;
        }
        let x_in = textureLoad(light_position, texel, 0).xyz;
        var tau: vec3<f32>;
        if (method == METHOD_VNM && s_out != SENTINEL) {
            tau = tau_vnm_tap(
                &stencil,
                &cache,
                &cell_pixel,
                s_in,
                q_in,
                x_in,
                x_out,
                m.sigma_t,
                use_cells,
            );
        } else if (method == METHOD_RAYMARCH) {
            tau = tau_raymarch(x_in, x_out);
        } else if (method == METHOD_TRACE) {
            tau = traced_tau[pixel * frame.tap_count + k].xyz;
        } else {
            tau = m.sigma_t * distance(x_out, x_in);
        }
        let t = exp(-tau);
        // What the other objects' coloured shadows leave of the light here: the tint over
        // the tap's light-map texel (a one-texel tint, not read, in a scene of one object).
        var tint = vec3<f32>(1.0);
        if (tint_side > 1) {
            tint = textureLoad(light_tint, texel * tint_side / i32(frame.light_map_size.x), 0).rgb;
        }
        sum += weight * ft_in * light_falloff(x_in) * t * tint;
        tau_sum += weight * tau;
        t_sum += weight * t;
        wsum += weight;
        if (k == 0u) {
            result.centre_tau = vec4<f32>(tau, 1.0);
        }
    }
    if (!(wsum > 0.0)) {
        return result;
    }
    result.mean_tau = vec4<f32>(tau_sum / wsum, 1.0);
    result.transmittance = vec4<f32>(t_sum / wsum, 1.0);
    result.radiance = frame.irradiance.rgb * (ft_out / PI) * sum / wsum;
    return result;
}

// One output pixel; `cells`: the light cell table where it places the pixel (`cs_gather_cells`).
fn shade(gid: vec3<u32>, cells: bool) {
    if (any(gid.xy >= frame.output_size)) {
        return;
    }
    let px = vec2<i32>(gid.xy);
    let pos = textureLoad(cam_position, px, 0);
    var out = vec4<f32>(0.0);
    var g: Gathered;
    if (pos.w > 0.5) {
        let n = safe_normalize(textureLoad(cam_normal, px, 0).xyz);
        let s_out = textureLoad(cam_id, px, 0).r;
        let medium = u32(pos.w + 0.5) - 1u;
        g = gather(pos.xyz, n, medium, s_out, cells, gid.y * frame.output_size.x + gid.x);
        out = vec4<f32>(g.radiance, 1.0);
        // The frame's lights before this one (renderer/frame.rs sums them).
        if (frame.light_index > 0u) {
            out += vec4<f32>(textureLoad(previous_radiance, px, 0).rgb, 0.0);
        }
    }
    textureStore(out_radiance, px, out);
    textureStore(out_tau, px, g.mean_tau);
    textureStore(out_centre_tau, px, g.centre_tau);
    textureStore(out_transmittance, px, g.transmittance);
}

// Every method and lookup but `vnm` with the light cell table. Two entry points, so that the
// shader compiler drops the cell table's code from this one (on llvmpipe it slowed the other
// lookups by 14-23 % when it was only skipped by a uniform).
@compute @workgroup_size(8, 8, 1)
fn cs_gather(@builtin(global_invocation_id) gid: vec3<u32>) {
    shade(gid, false);
}

// `vnm` with `Lookup::Cells`.
@compute @workgroup_size(8, 8, 1)
fn cs_gather_cells(@builtin(global_invocation_id) gid: vec3<u32>) {
    shade(gid, true);
}

// Gather pass (compute, one thread per output pixel): for every visible x_out, a normalised
// kernel of taps around its light-space projection; one kernel for every method, only tau differs.
//   L = (1/pi) Ft(eta, w_out) * sum_k w_k Ft_in,k I exp(-tau_k) / sum_k w_k   (taps that hit)
// With `frame.tap_coverage`, each tap's weight w_k is its cell's mass times the share of the cell
// on the object, from the coverage map (crates/vnm-render/src/tap_coverage.rs).
// Reads: camera G-buffer, light maps and their coverage map, LUT chunks, label and voxel-id
// volumes, surface points and normals. Writes: linear HDR radiance.
// CPU twin: crates/vnm-render/src/cpu/twin.rs.

#include "common.wgsl"

#include "scene.wgsl"
#include "lut.wgsl"
#include "gather_targets.wgsl"

// Outputs (gather_targets.wgsl): out_radiance (linear HDR, alpha = coverage); out_tau (rgb:
// kernel-weighted mean tau over the taps that hit, a: 1 where any tap hit; debug views);
// out_centre_tau (rgb: tau of the centre tap, the light ray through x_out; AOV); out_transmittance
// (rgb: sum_k w_k exp(-tau_k) / sum_k w_k; AOV).

// The mean tau of the latest `gather` call (written to `out_tau`).
var<private> gathered_tau: vec4<f32>;
// The centre tap's tau and the kernel's transmittance of the latest `gather` call.
var<private> centre_tau: vec4<f32>;
var<private> transmittance: vec4<f32>;

// The surface voxels the smooth lookup blends for the current pixel (see `build_stencil`).
var<private> stencil_ids: array<u32, 8>;
var<private> stencil_points: array<vec3<f32>, 8>;
var<private> stencil_weights: array<f32, 8>;
var<private> stencil_count: u32;
// With a light bake, the light-space table's directory entry of each stencil row (`table_row`).
var<private> stencil_rows: array<vec3<u32>, 8>;

// The paper's nearest lookup: s_out's row alone.
fn stencil_of_one(s_out: u32) {
    stencil_ids[0] = s_out;
    stencil_points[0] = surface_point(s_out);
    stencil_weights[0] = 1.0;
    stencil_count = 1u;
}

// How much surface voxel `id` lies on the sheet of surface through x (unit normal n): 1 when its
// endpoint faces the same way (normals within 60 degrees) within half a voxel of x's tangent
// plane, 0 when it faces away by 75 degrees or more or sits a voxel off the plane (the other side
// of a thin wall), smooth in between so that the blend stays continuous.
fn sheet_weight(id: u32, x: vec3<f32>, n: vec3<f32>) -> f32 {
    let facing = dot(surface_normal(id), n);
    let offset = abs(dot(surface_point(id) - x, n)) / scene.grid.voxel_size;
    return smoothstep(0.25, 0.5, facing) * (1.0 - smoothstep(0.5, 1.0, offset));
}

// The smooth lookup's stencil for x_out (normal n, surface voxel s_out): the eight voxels whose
// centres are the corners of the dual-grid cell holding x_out, those that are surface voxels on
// x_out's sheet (s_out's own voxel too: a voxel that a thin wall fills holds one endpoint, maybe
// on the other side), with trilinear weights renormalised over them; with no weight left, s_out
// alone (the paper's lookup).
fn build_stencil(x_out: vec3<f32>, n: vec3<f32>, s_out: u32) {
    stencil_count = 0u;
    let dims = vec3<i32>(scene.grid.dims);
    let g = (x_out - scene.grid.origin) / scene.grid.voxel_size - vec3<f32>(0.5);
    let base = vec3<i32>(floor(g));
    let f = g - floor(g);
    var total = 0.0;
    for (var c = 0u; c < 8u; c++) {
        let corner = vec3<u32>(c & 1u, (c >> 1u) & 1u, (c >> 2u) & 1u);
        let v = base + vec3<i32>(corner);
        if (any(v < vec3<i32>(0)) || any(v >= dims)) {
            continue;
        }
        let id = voxel_surface_id(v);
        if (id == SENTINEL) {
            continue;
        }
        let t = select(vec3<f32>(1.0) - f, f, corner == vec3<u32>(1u));
        let w = t.x * t.y * t.z * sheet_weight(id, x_out, n);
        if (!(w > 0.0)) {
            continue;
        }
        stencil_ids[stencil_count] = id;
        stencil_points[stencil_count] = surface_point(id);
        stencil_weights[stencil_count] = w;
        stencil_count += 1u;
        total += w;
    }
    if (!(total > 1e-6)) {
        stencil_of_one(s_out);
        return;
    }
    for (var j = 0u; j < stencil_count; j++) {
        stencil_weights[j] /= total;
    }
    correct_stencil(x_out);
}

// Regularisation of `correct_stencil`'s moment matrix, in squared voxels: directions along which
// the endpoints spread less than about a tenth of a voxel (the normal of a flat sheet) are not
// extrapolated along.
const STENCIL_RIDGE: f32 = 0.01;

// First-order correction of the stencil's weights. Trilinear weights on the voxel centres
// reproduce a linear function of the centres, but the rows are values at the endpoints, which sit
// up to a voxel from the centres: the blend is then the value at the weighted mean endpoint m,
// not at x_out. Re-weighting w_j <- w_j (1 + l . (p_j - m)), with l solving
// (C + ridge I) l = x_out - m (C the weighted covariance of the endpoints), keeps sum w_j = 1 and
// moves the weighted mean endpoint to x_out (up to the ridge), so a linear variation of the
// media's shares along the surface is blended exactly. Weights may turn negative (extrapolation);
// `tau_vnm` clamps tau at 0. CPU twin: `LutLookup::correct` (same arithmetic).
fn correct_stencil(x_out: vec3<f32>) {
    if (stencil_count < 2u) {
        return;
    }
    let vs = scene.grid.voxel_size;
    var mean = vec3<f32>(0.0);
    for (var j = 0u; j < stencil_count; j++) {
        mean += stencil_weights[j] * stencil_points[j];
    }
    // Symmetric moment matrix: xx, yy, zz, xy, xz, yz.
    var c0 = vec3<f32>(STENCIL_RIDGE);
    var c1 = vec3<f32>(0.0);
    for (var j = 0u; j < stencil_count; j++) {
        let d = (stencil_points[j] - mean) / vs;
        let w = stencil_weights[j];
        c0 += w * d * d;
        c1 += w * vec3<f32>(d.x * d.y, d.x * d.z, d.y * d.z);
    }
    let b = (x_out - mean) / vs;
    // Cramer's rule on [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]].
    let a00 = c0.y * c0.z - c1.z * c1.z;
    let a01 = c1.y * c1.z - c1.x * c0.z;
    let a02 = c1.x * c1.z - c1.y * c0.y;
    let a11 = c0.x * c0.z - c1.y * c1.y;
    let a12 = c1.x * c1.y - c0.x * c1.z;
    let a22 = c0.x * c0.y - c1.x * c1.x;
    let det = c0.x * a00 + c1.x * a01 + c1.y * a02;
    if (!(det > 0.0)) {
        return;
    }
    let l = vec3<f32>(
        a00 * b.x + a01 * b.y + a02 * b.z,
        a01 * b.x + a11 * b.y + a12 * b.z,
        a02 * b.x + a12 * b.y + a22 * b.z,
    ) / det;
    for (var j = 0u; j < stencil_count; j++) {
        stencil_weights[j] *= 1.0 + dot(l, (stencil_points[j] - mean) / vs);
    }
}

// `vnm`'s mean extinction from s_in to the pixel's stencil. The LUT gives the media's shares
// of the chord between stored endpoints, which lie up to about a voxel from x_in and x_out; the
// actual path's length scales them:
//   tau = |x_out - x_in| * sum_j w_j tau_LUT(s_in, s_j) / |p_in - p_j|
// over the pixel's stencil (one entry, s_out, for the paper's nearest lookup): each row read
// gives the mean extinction along its chord, the LUT's tau (or the light-space table's row s_j)
// over the chord's length. Within one voxel (s_in == s_j) the LUT knows nothing: the surface
// medium's sigma_t (a straight path under the surface). One `inverseSqrt` per row, not a
// square root and a division of three channels. Sets `table_missed` when the light-space table
// lacks a pair. CPU twin: `LutLookup::try_tau`.
fn mean_sigma_vnm(s_in: u32, surface_sigma: vec3<f32>) -> vec3<f32> {
    let p_in = surface_point(s_in);
    let light_table = scene.lut.mode == LUT_MODE_LIGHT;
    var sigma_mean = vec3<f32>(0.0);
    for (var j = 0u; j < stencil_count; j++) {
        let s_j = stencil_ids[j];
        let chord = stencil_points[j] - p_in;
        let squared = dot(chord, chord);
        let w = stencil_weights[j];
        if (s_in == s_j || !(squared > 0.0)) {
            sigma_mean += w * surface_sigma;
        } else if (light_table) {
            sigma_mean += (w * inverseSqrt(squared)) * table_tau_in(stencil_rows[j], s_in);
        } else {
            sigma_mean += (w * inverseSqrt(squared)) * lut_tau(s_in, s_j);
        }
    }
    return max(sigma_mean, vec3<f32>(0.0));
}

// The mean extinctions of the surface voxels s_in that the current pixel's taps hit
// (`mean_sigma_vnm`; x < 0: the light-space table lacks a pair). A pixel's 21 taps fall in a
// few voxels: `fill_sigma_cache` finds them first and reads the stencil's rows once per voxel
// instead of once per tap, so the lanes of a SIMD group run that costly loop as often as their
// most varied pixel has voxels, not once per tap. The same arithmetic per tap as without the
// cache, so the same images. The nearest lookup (one row) goes without: finding the voxels costs
// about what it saves there.
const SIGMA_CACHE_SIZE: u32 = 8u;
var<private> cached_ids: array<u32, 8>;
var<private> cached_sigma: array<vec3<f32>, 8>;
var<private> cached_count: u32;

// Fills the cache with the first SIGMA_CACHE_SIZE distinct surface ids under the taps' own
// texels around light NDC p (a coverage-weighted tap whose texel misses takes an id from its
// cell's centroid: `tau_vnm` reads that one itself if it is not here).
fn fill_sigma_cache(p: vec2<f32>, surface_sigma: vec3<f32>) {
    cached_count = 0u;
    for (var k = 0u; k < min(frame.tap_count, MAX_TAPS) && cached_count < SIGMA_CACHE_SIZE; k++) {
        let s_in = light_vnm_at(light_texel(p + frame.tap_radius_ndc * frame.taps[k].xy));
        if (s_in == SENTINEL) {
            continue;
        }
        var known = false;
        for (var i = 0u; i < cached_count; i++) {
            known = known || cached_ids[i] == s_in;
        }
        if (!known) {
            cached_ids[cached_count] = s_in;
            cached_count += 1u;
        }
    }
    for (var i = 0u; i < cached_count; i++) {
        table_missed = false;
        var sigma = mean_sigma_vnm(cached_ids[i], surface_sigma);
        if (table_missed) {
            sigma = vec3<f32>(-1.0);
        }
        cached_sigma[i] = sigma;
    }
}

// `vnm` tau of one tap: `mean_sigma_vnm` of its s_in (from the pixel's cache when
// `fill_sigma_cache` found it) times the path's length; sets `table_missed` as that does.
fn tau_vnm(s_in: u32, x_in: vec3<f32>, x_out: vec3<f32>, surface_sigma: vec3<f32>) -> vec3<f32> {
    var sigma = vec3<f32>(0.0);
    var found = false;
    for (var i = 0u; i < cached_count; i++) {
        if (cached_ids[i] == s_in) {
            sigma = cached_sigma[i];
            found = true;
        }
    }
    if (!found) {
        table_missed = false;
        sigma = mean_sigma_vnm(s_in, surface_sigma);
        if (table_missed) {
            sigma = vec3<f32>(-1.0);
        }
    }
    if (sigma.x < 0.0) {
        table_missed = true;
        return vec3<f32>(0.0);
    }
    return sigma * distance(x_in, x_out);
}

// The light cell table's out-cells of the current pixel (`cells_for_pixel`): the cell of the
// lower-left one, and the four rows and bilinear weights in the order (0, 0), (1, 0), (0, 1),
// (1, 1). Layout: crates/vnm-render/src/light_cells.rs.
var<private> cell_base: vec2<i32>;
var<private> cell_rows: array<u32, 4>;
var<private> cell_weights: array<f32, 4>;

// Point `k` of cell `cell`: 0 its entry, 1 its exit (NaN where the light ray misses).
fn cell_point(cell: u32, k: u32) -> vec3<f32> {
    let at = scene.lut.cell_points_base + 6u * cell + 3u * k;
    return vec3<f32>(
        bitcast<f32>(cell_word(at)),
        bitcast<f32>(cell_word(at + 1u)),
        bitcast<f32>(cell_word(at + 2u)),
    );
}

// The index of cell `c`, SENTINEL outside the grid.
fn cell_index(c: vec2<i32>) -> u32 {
    let g = i32(scene.lut.cell_grid);
    if (any(c < vec2<i32>(0)) || any(c >= vec2<i32>(g))) {
        return SENTINEL;
    }
    return u32(c.x + c.y * g);
}

// Whether the cell table places x_out (light NDC p): the four cells around p are rows whose exit
// points lie within a voxel of x_out (x_out is where those light rays leave the object). Sets
// the pixel's out-cells. CPU twin: `CellTable::pixel`.
fn cells_for_pixel(p: vec2<f32>, x_out: vec3<f32>) -> bool {
    let g = (p + vec2<f32>(1.0)) / scene.lut.cell_side_ndc - vec2<f32>(0.5);
    let base_f = floor(g);
    let f = g - base_f;
    cell_base = vec2<i32>(base_f);
    for (var k = 0u; k < 4u; k++) {
        let corner = vec2<i32>(i32(k & 1u), i32(k >> 1u));
        let cell = cell_index(cell_base + corner);
        if (cell == SENTINEL) {
            return false;
        }
        let row = cell_word(cell);
        if (row == SENTINEL || !(distance(cell_point(cell, 1u), x_out) < scene.grid.voxel_size)) {
            return false;
        }
        let wx = select(1.0 - f.x, f.x, corner.x == 1);
        let wy = select(1.0 - f.y, f.y, corner.y == 1);
        cell_rows[k] = row;
        cell_weights[k] = wx * wy;
    }
    return true;
}

// The mean extinction along a tap's path from the cell table: the pairs of the in-cell of light
// NDC q_in (where x_in was taken) in the pixel's four rows, blended; x < 0 where the in-cell's
// entry is not within a voxel of x_in, the in-cell is out of reach or a pair is invalid (the tap
// then takes the smooth lookup). CPU twin: `CellTable::mean_sigma`.
fn cells_mean_sigma(q_in: vec2<f32>, x_in: vec3<f32>) -> vec3<f32> {
    let in_cell = vec2<i32>(floor((q_in + vec2<f32>(1.0)) / scene.lut.cell_side_ndc));
    let cell = cell_index(in_cell);
    if (cell == SENTINEL || !(distance(cell_point(cell, 0u), x_in) < scene.grid.voxel_size)) {
        return vec3<f32>(-1.0);
    }
    let reach = i32(scene.lut.cell_reach);
    let side = 2 * reach + 1;
    let per_row = u32(side * side);
    let channels = scene.lut.channels;
    var sigma = vec3<f32>(0.0);
    for (var k = 0u; k < 4u; k++) {
        let corner = vec2<i32>(i32(k & 1u), i32(k >> 1u));
        let d = in_cell - (cell_base + corner);
        if (any(abs(d) > vec2<i32>(reach))) {
            return vec3<f32>(-1.0);
        }
        let pair = cell_rows[k] * per_row + u32((d.y + reach) * side + d.x + reach);
        var s = vec3<f32>(0.0);
        for (var c = 0u; c < channels; c++) {
            let e = pair * channels + c;
            let word = cell_word(scene.lut.cell_shares_base + e / 2u);
            let raw = (word >> ((e % 2u) * 16u)) & 0xffffu;
            if (raw == 0xffffu) {
                return vec3<f32>(-1.0);
            }
            s += media.channel_sigma_t[c].rgb * (f32(raw) / CELL_SHARE_ONE);
        }
        sigma += cell_weights[k] * s;
    }
    return sigma;
}

// `light_cells::SHARE_ONE`: the share of a whole chord.
const CELL_SHARE_ONE: f32 = 65534.0;

fn label_sigma(v: vec3<i32>) -> vec3<f32> {
    let label = textureLoad(labels, v, 0).r;
    if (label == 0u) {
        return vec3<f32>(0.0);
    }
    return media.medium[label - 1u].sigma_t;
}

// Amanatides-Woo DDA through the label volume from a to b: sum of sigma_t * length per voxel;
// with `frame.raymarch_steps` = n > 0, n equal midpoint steps instead.
fn tau_raymarch(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    let vs = scene.grid.voxel_size;
    let dims_u = scene.grid.dims;
    let dims = vec3<f32>(dims_u);
    let g0 = (a - scene.grid.origin) / vs;
    let g1 = (b - scene.grid.origin) / vs;
    let d = g1 - g0;
    let len = length(d);
    if (!(len > 0.0)) {
        return vec3<f32>(0.0);
    }
    let dir = d / len;
    var t0 = 0.0;
    var t1 = len;
    for (var k = 0; k < 3; k++) {
        if (abs(dir[k]) < 1e-12) {
            if (g0[k] < 0.0 || g0[k] > dims[k]) {
                return vec3<f32>(0.0);
            }
        } else {
            let ta = (0.0 - g0[k]) / dir[k];
            let tb = (dims[k] - g0[k]) / dir[k];
            t0 = max(t0, min(ta, tb));
            t1 = min(t1, max(ta, tb));
        }
    }
    if (t0 >= t1) {
        return vec3<f32>(0.0);
    }
    let hi = vec3<i32>(dims_u) - vec3<i32>(1);
    let steps = frame.raymarch_steps;
    if (steps > 0u) {
        // Fixed step count: n equal steps over the clipped segment, label at each midpoint.
        let dt = (t1 - t0) / f32(steps);
        var acc = vec3<f32>(0.0);
        for (var i = 0u; i < steps; i++) {
            let q = g0 + dir * (t0 + (f32(i) + 0.5) * dt);
            acc += label_sigma(clamp(vec3<i32>(floor(q)), vec3<i32>(0), hi));
        }
        return acc * (dt * vs);
    }
    let p = g0 + dir * t0;
    var v = clamp(vec3<i32>(floor(p)), vec3<i32>(0), hi);
    var step = vec3<i32>(0);
    var t_max = vec3<f32>(3.4e38);
    var t_delta = vec3<f32>(3.4e38);
    for (var k = 0; k < 3; k++) {
        if (abs(dir[k]) >= 1e-12) {
            if (dir[k] > 0.0) {
                step[k] = 1;
                t_max[k] = t0 + (f32(v[k] + 1) - p[k]) / dir[k];
            } else {
                step[k] = -1;
                t_max[k] = t0 + (f32(v[k]) - p[k]) / dir[k];
            }
            t_delta[k] = abs(1.0 / dir[k]);
        }
    }
    var tau = vec3<f32>(0.0);
    var t = t0;
    let max_steps = dims_u.x + dims_u.y + dims_u.z + 3u;
    for (var i = 0u; i < max_steps; i++) {
        let t_next = min(min(t_max.x, t_max.y), min(t_max.z, t1));
        tau += label_sigma(v) * (max(t_next - t, 0.0) * vs);
        if (t_next >= t1) {
            break;
        }
        var axis = 2;
        if (t_max.x <= t_max.y && t_max.x <= t_max.z) {
            axis = 0;
        } else if (t_max.y <= t_max.z) {
            axis = 1;
        }
        v[axis] += step[axis];
        t_max[axis] += t_delta[axis];
        if (v[axis] < 0 || v[axis] >= i32(dims_u[axis])) {
            break;
        }
        t = t_next;
    }
    return tau;
}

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
    s_in: u32,
    q_in: vec2<f32>,
    x_in: vec3<f32>,
    x_out: vec3<f32>,
    surface_sigma: vec3<f32>,
    use_cells: bool,
) -> vec3<f32> {
    if (use_cells) {
        let sigma = cells_mean_sigma(q_in, x_in);
        if (sigma.x >= 0.0) {
            return sigma * distance(x_in, x_out);
        }
    }
    table_missed = false;
    let tau = tau_vnm(s_in, x_in, x_out, surface_sigma);
    if (table_missed) {
        atomicAdd(&tau_fallbacks[0], 1u);
        return tau_raymarch(x_in, x_out);
    }
    return tau;
}

fn gather(x_out: vec3<f32>, n: vec3<f32>, medium: u32, s_out: u32, cells: bool) -> vec3<f32> {
    let w_out = safe_normalize(frame.camera_position - x_out);
    let m = media.medium[medium];
    let ft_out = fresnel_transmittance(m.ior, dot(n, w_out));
    let p = (frame.light_from_world * vec4<f32>(x_out, 1.0)).xy;
    let method = frame.method;
    cached_count = 0u;
    var use_cells = false;
    if (method == METHOD_VNM && s_out != SENTINEL) {
        if (frame.lookup != LOOKUP_NEAREST) {
            build_stencil(x_out, n, s_out);
        } else {
            stencil_of_one(s_out);
        }
        if (scene.lut.mode == LUT_MODE_LIGHT) {
            for (var j = 0u; j < stencil_count; j++) {
                stencil_rows[j] = table_row(stencil_ids[j]);
            }
        }
        use_cells = cells && scene.lut.cell_grid > 0u && cells_for_pixel(p, x_out);
        // One row (the nearest lookup) costs about what finding the voxels would; with the cell
        // table few taps read the stencil.
        if (stencil_count > 1u && !use_cells) {
            fill_sigma_cache(p, m.sigma_t);
        }
    }
    var sum = vec3<f32>(0.0);
    var tau_sum = vec3<f32>(0.0);
    var t_sum = vec3<f32>(0.0);
    var wsum = 0.0;
    gathered_tau = vec4<f32>(0.0);
    centre_tau = vec4<f32>(0.0);
    transmittance = vec4<f32>(0.0);
    for (var k = 0u; k < min(frame.tap_count, MAX_TAPS); k++) {
        let tap = frame.taps[k];
        let q = p + frame.tap_radius_ndc * tap.xy;
        var texel = light_texel(q);
        var s_in = light_vnm_at(texel);
        // Where x_in is taken, in light NDC (the cell table's in-cell).
        var q_in = q;
        var weight = tap.z;
        var ft_in: f32;
        if (frame.tap_coverage != 0u) {
            // Coverage-weighted tap (crates/vnm-render/src/tap_coverage.rs): the share of its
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
            tau = tau_vnm_tap(s_in, q_in, x_in, x_out, m.sigma_t, use_cells);
        } else if (method == METHOD_RAYMARCH) {
            tau = tau_raymarch(x_in, x_out);
        } else {
            tau = m.sigma_t * distance(x_out, x_in);
        }
        let t = exp(-tau);
        sum += weight * ft_in * t;
        tau_sum += weight * tau;
        t_sum += weight * t;
        wsum += weight;
        if (k == 0u) {
            centre_tau = vec4<f32>(tau, 1.0);
        }
    }
    if (!(wsum > 0.0)) {
        return vec3<f32>(0.0);
    }
    gathered_tau = vec4<f32>(tau_sum / wsum, 1.0);
    transmittance = vec4<f32>(t_sum / wsum, 1.0);
    return frame.irradiance.rgb * (ft_out / PI) * sum / wsum;
}

// One output pixel; `cells`: the light cell table where it places the pixel (`cs_gather_cells`).
fn shade(gid: vec3<u32>, cells: bool) {
    if (any(gid.xy >= frame.output_size)) {
        return;
    }
    let px = vec2<i32>(gid.xy);
    let pos = textureLoad(cam_position, px, 0);
    var out = vec4<f32>(0.0);
    gathered_tau = vec4<f32>(0.0);
    centre_tau = vec4<f32>(0.0);
    transmittance = vec4<f32>(0.0);
    if (pos.w > 0.5) {
        let n = safe_normalize(textureLoad(cam_normal, px, 0).xyz);
        let s_out = textureLoad(cam_id, px, 0).r;
        let medium = u32(pos.w + 0.5) - 1u;
        out = vec4<f32>(gather(pos.xyz, n, medium, s_out, cells), 1.0);
    }
    textureStore(out_radiance, px, out);
    textureStore(out_tau, px, gathered_tau);
    textureStore(out_centre_tau, px, centre_tau);
    textureStore(out_transmittance, px, transmittance);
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

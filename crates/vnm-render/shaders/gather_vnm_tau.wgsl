// `vnm`'s tau from the LUT or the light-space table (part of gather.wgsl): the mean extinction
// from s_in to the pixel's stencil, cached per surface voxel of the pixel's taps.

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

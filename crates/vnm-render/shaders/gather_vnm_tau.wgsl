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
// square root and a division of three channels. Not found when the light-space table lacks a
// pair. CPU twin: `LutLookup::try_tau`.
fn mean_sigma_vnm(stencil: ptr<function, Stencil>, s_in: u32, surface_sigma: vec3<f32>) -> TableRead {
    let p_in = surface_point(s_in);
    let light_table = scene.lut.mode == LUT_MODE_LIGHT;
    var sigma_mean = vec3<f32>(0.0);
    var found = true;
    for (var j = 0u; j < (*stencil).count; j++) {
        let s_j = (*stencil).ids[j];
        let chord = (*stencil).points[j] - p_in;
        let squared = dot(chord, chord);
        let w = (*stencil).weights[j];
        if (s_in == s_j || !(squared > 0.0)) {
            sigma_mean += w * surface_sigma;
        } else if (light_table) {
            let read = table_tau_in((*stencil).rows[j], s_in);
            found = found && read.found;
            sigma_mean += (w * inverseSqrt(squared)) * read.value;
        } else {
            sigma_mean += (w * inverseSqrt(squared)) * lut_tau(s_in, s_j);
        }
    }
    return TableRead(max(sigma_mean, vec3<f32>(0.0)), found);
}

// The mean extinctions of the surface voxels s_in that the current pixel's taps hit
// (`mean_sigma_vnm`, with whether the light-space table held its pairs). A pixel's 21 taps fall in a
// few voxels: `fill_sigma_cache` finds them first and reads the stencil's rows once per voxel
// instead of once per tap, so the lanes of a SIMD group run that costly loop as often as their
// most varied pixel has voxels, not once per tap. The same arithmetic per tap as without the
// cache, so the same images. The nearest lookup (one row) goes without: finding the voxels costs
// about what it saves there.
const SIGMA_CACHE_SIZE: u32 = 8u;
struct SigmaCache {
    ids: array<u32, 8>,
    sigma: array<TableRead, 8>,
    count: u32,
}

// Fills `cache` with the first SIGMA_CACHE_SIZE distinct surface ids under the taps' own
// texels around light NDC p, `radius` the kernel's there (a coverage-weighted tap whose texel
// misses takes an id from its cell's centroid: `tau_vnm` reads that one itself if it is not
// here).
fn fill_sigma_cache(
    cache: ptr<function, SigmaCache>,
    stencil: ptr<function, Stencil>,
    p: vec2<f32>,
    radius: f32,
    surface_sigma: vec3<f32>,
) {
    (*cache).count = 0u;
    for (var k = 0u; k < min(frame.tap_count, MAX_TAPS) && (*cache).count < SIGMA_CACHE_SIZE; k++) {
        let s_in = light_vnm_at(light_texel(p + radius * frame.taps[k].xy));
        if (s_in == SENTINEL) {
            continue;
        }
        var known = false;
        for (var i = 0u; i < (*cache).count; i++) {
            known = known || (*cache).ids[i] == s_in;
        }
        if (!known) {
            (*cache).ids[(*cache).count] = s_in;
            (*cache).count += 1u;
        }
    }
    for (var i = 0u; i < (*cache).count; i++) {
        (*cache).sigma[i] = mean_sigma_vnm(stencil, (*cache).ids[i], surface_sigma);
    }
}

// `vnm` tau of one tap: `mean_sigma_vnm` of its s_in (from the pixel's cache when
// `fill_sigma_cache` found it) times the path's length; not found as that.
fn tau_vnm(
    stencil: ptr<function, Stencil>,
    cache: ptr<function, SigmaCache>,
    s_in: u32,
    x_in: vec3<f32>,
    x_out: vec3<f32>,
    surface_sigma: vec3<f32>,
) -> TableRead {
    var sigma = TABLE_MISS;
    var cached = false;
    for (var i = 0u; i < (*cache).count; i++) {
        if ((*cache).ids[i] == s_in) {
            sigma = (*cache).sigma[i];
            cached = true;
        }
    }
    if (!cached) {
        sigma = mean_sigma_vnm(stencil, s_in, surface_sigma);
    }
    if (!sigma.found) {
        return TABLE_MISS;
    }
    return TableRead(sigma.value * distance(x_in, x_out), true);
}

// The smooth lookup's stencil (part of gather.wgsl): the surface voxels whose rows a pixel
// blends, their weights, and the first-order correction of the weights.

// The surface voxels whose rows a pixel blends (`build_stencil`): their ids, endpoints and
// weights, and with a light bake the light-space table's directory entry of each (`table_row`).
struct Stencil {
    ids: array<u32, 8>,
    points: array<vec3<f32>, 8>,
    weights: array<f32, 8>,
    rows: array<vec3<u32>, 8>,
    count: u32,
}

// The paper's nearest lookup into `s`: s_out's row alone.
fn stencil_of_one(s: ptr<function, Stencil>, s_out: u32) {
    (*s).ids[0] = s_out;
    (*s).points[0] = surface_point(s_out);
    (*s).weights[0] = 1.0;
    (*s).count = 1u;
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

// The smooth lookup's stencil `s` for x_out (normal n, surface voxel s_out): the eight voxels whose
// centres are the corners of the dual-grid cell holding x_out, those that are surface voxels on
// x_out's sheet (s_out's own voxel too: a voxel that a thin wall fills holds one endpoint, maybe
// on the other side), with trilinear weights renormalised over them; with no weight left, s_out
// alone (the paper's lookup).
fn build_stencil(s: ptr<function, Stencil>, x_out: vec3<f32>, n: vec3<f32>, s_out: u32) {
    (*s).count = 0u;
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
        (*s).ids[(*s).count] = id;
        (*s).points[(*s).count] = surface_point(id);
        (*s).weights[(*s).count] = w;
        (*s).count += 1u;
        total += w;
    }
    if (!(total > 1e-6)) {
        stencil_of_one(s, s_out);
        return;
    }
    for (var j = 0u; j < (*s).count; j++) {
        (*s).weights[j] /= total;
    }
    correct_stencil(s, x_out);
}

// Regularisation of `correct_stencil`'s moment matrix, in squared voxels: directions along which
// the endpoints spread less than about a tenth of a voxel (the normal of a flat sheet) are not
// extrapolated along.
const STENCIL_RIDGE: f32 = 0.01;

// First-order correction of stencil `s`'s weights. Trilinear weights on the voxel centres
// reproduce a linear function of the centres, but the rows are values at the endpoints, which sit
// up to a voxel from the centres: the blend is then the value at the weighted mean endpoint m,
// not at x_out. Re-weighting w_j <- w_j (1 + l . (p_j - m)), with l solving
// (C + ridge I) l = x_out - m (C the weighted covariance of the endpoints), keeps sum w_j = 1 and
// moves the weighted mean endpoint to x_out (up to the ridge), so a linear variation of the
// media's shares along the surface is blended exactly. Weights may turn negative (extrapolation);
// `tau_vnm` clamps tau at 0. CPU twin: `LutLookup::correct` (same arithmetic).
fn correct_stencil(s: ptr<function, Stencil>, x_out: vec3<f32>) {
    if ((*s).count < 2u) {
        return;
    }
    let vs = scene.grid.voxel_size;
    var mean = vec3<f32>(0.0);
    for (var j = 0u; j < (*s).count; j++) {
        mean += (*s).weights[j] * (*s).points[j];
    }
    // Symmetric moment matrix: xx, yy, zz, xy, xz, yz.
    var c0 = vec3<f32>(STENCIL_RIDGE);
    var c1 = vec3<f32>(0.0);
    for (var j = 0u; j < (*s).count; j++) {
        let d = ((*s).points[j] - mean) / vs;
        let w = (*s).weights[j];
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
    for (var j = 0u; j < (*s).count; j++) {
        (*s).weights[j] *= 1.0 + dot(l, ((*s).points[j] - mean) / vs);
    }
}

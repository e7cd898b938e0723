// Exact per-channel lengths of a segment through the meshes: the GPU twin of
// `vnm_bake::ExactTracer` for scenes whose meshes are all closed (crates/vnm-render/src/trace/mesh_bvh.rs).
//
// A library, no entry point: a shader that includes it binds group 0 as `mesh_bvh_bindings.wgsl`
// (the BVH, the triangles, the `trace` uniform and the open meshes' lattices) and calls
// `trace_segment`. Open meshes (winding-number media) are resolved in mesh_trace_open.wgsl.
//
// The whole line through the segment is crossed with every triangle the flattened BVH does not
// cull (a stackless walk: enter a node whose box the line meets, else skip to its `exit`).
// Crossings before the segment only update each medium's running count (order does not matter
// for a sum or a parity); those on it are kept, sorted along it, in a list of at most
// MAX_TRACE_CROSSINGS (more: TRACE_OVERFLOW, lengths zero, the caller traces the pair on the
// CPU). Each piece between crossings belongs to the last medium containing it (painter's order):
// signed count != 0 for an oriented closed mesh, odd parity for one with flipped triangles.
//
// Crossings are watertight as on the CPU (crates/vnm-bake/src/trace.rs): the line is projected
// onto the plane perpendicular to it, an edge's function is exactly antisymmetric between the two
// triangles sharing it (here computed in a canonical vertex order, so that whatever a compiler
// fuses into FMAs the two values are exact negatives), and an origin exactly on an edge belongs to
// one side by the top-left rule.

#include "gpu_types.wgsl"
#include "mesh_bvh_bindings.wgsl"
#include "mesh_trace_open.wgsl"

// Larger than any coordinate the tracer meets; a box test's unbounded end.
const TRACE_BIG: f32 = 3.0e38;
// 2^-24, the unit roundoff of f32.
const TRACE_F32_EPSILON: f32 = 5.9604645e-8;

// The first of an orthonormal pair perpendicular to unit `dir` (the other is `cross(dir, u)`):
// exactly another axis when `dir` is an axis, as `perpendicular_basis` on the CPU.
fn trace_perpendicular(dir: vec3<f32>) -> vec3<f32> {
    let zeros = u32(dir.x == 0.0) + u32(dir.y == 0.0) + u32(dir.z == 0.0);
    if zeros == 2u {
        if dir.x != 0.0 {
            return vec3<f32>(0.0, 1.0, 0.0);
        }
        if dir.y != 0.0 {
            return vec3<f32>(0.0, 0.0, 1.0);
        }
        return vec3<f32>(1.0, 0.0, 0.0);
    }
    let a = abs(dir);
    var helper = vec3<f32>(0.0, 0.0, 1.0);
    if a.x <= a.y && a.x <= a.z {
        helper = vec3<f32>(1.0, 0.0, 0.0);
    } else if a.y <= a.z {
        helper = vec3<f32>(0.0, 1.0, 0.0);
    }
    return normalize(helper - dir * dot(dir, helper));
}

// `a x b` at the origin, computed with the smaller point (lexicographically) first, so that
// `trace_edge(b, a) == -trace_edge(a, b)` exactly.
fn trace_edge(a: vec2<f32>, b: vec2<f32>) -> f32 {
    if a.x < b.x || (a.x == b.x && a.y < b.y) {
        return a.x * b.y - a.y * b.x;
    }
    return -(b.x * a.y - b.y * a.x);
}

// Whether an edge `a -> b` of a counter-clockwise triangle owns the origin lying exactly on it
// (top-left rule: edges going down, or horizontal edges going right).
fn trace_owns_edge(a: vec2<f32>, b: vec2<f32>) -> bool {
    let dx = b.x - a.x;
    let dy = b.y - a.y;
    return dy < 0.0 || (dy == 0.0 && dx > 0.0);
}

// Whether the origin is on the inner side of edge `a -> b` with (orientation-corrected) edge
// function `w`, under the top-left rule.
fn trace_edge_admits(w: f32, a: vec2<f32>, b: vec2<f32>, ccw: bool) -> bool {
    if w < 0.0 {
        return false;
    }
    if w == 0.0 {
        return select(trace_owns_edge(b, a), trace_owns_edge(a, b), ccw);
    }
    return true;
}

// The crossing of the line `o + t dir` with `tri` (`u`, `v`: the basis of the projection):
// 0 for none, else its winding (+1 along the triangle's normal, -1 against it) with `t` set,
// `uncertainty` set to an estimate of f32's error in `t` (a few rounding errors of the vertices'
// offsets from `o`, divided by the cosine between the line and the triangle's normal) and
// `secant` to 1 over that cosine.
fn trace_triangle(
    o: vec3<f32>,
    dir: vec3<f32>,
    u: vec3<f32>,
    v: vec3<f32>,
    tri: TraceTriangle,
    t: ptr<function, f32>,
    uncertainty: ptr<function, f32>,
    secant: ptr<function, f32>,
) -> i32 {
    let r0 = tri.v0 - o;
    let r1 = tri.v1 - o;
    let r2 = tri.v2 - o;
    let p0 = vec2<f32>(dot(r0, u), dot(r0, v));
    let p1 = vec2<f32>(dot(r1, u), dot(r1, v));
    let p2 = vec2<f32>(dot(r2, u), dot(r2, v));
    let w0 = trace_edge(p1, p2);
    let w1 = trace_edge(p2, p0);
    let w2 = trace_edge(p0, p1);
    let area = w0 + w1 + w2;
    if area == 0.0 || !(abs(area) <= TRACE_BIG) {
        return 0;
    }
    let ccw = area > 0.0;
    let s = select(-1.0, 1.0, ccw);
    if !trace_edge_admits(s * w0, p1, p2, ccw) || !trace_edge_admits(s * w1, p2, p0, ccw)
        || !trace_edge_admits(s * w2, p0, p1, ccw) {
        return 0;
    }
    *t = (w0 / area) * dot(r0, dir) + (w1 / area) * dot(r1, dir) + (w2 / area) * dot(r2, dir);
    // |area| is twice the projected area, |n| twice the area: their ratio is |cos|.
    let n = length(cross(tri.v1 - tri.v0, tri.v2 - tri.v0));
    let reach = max(max(length(r0), length(r1)), length(r2));
    *secant = n / abs(area);
    *uncertainty = 8.0 * TRACE_F32_EPSILON * reach * *secant;
    return select(-1, 1, ccw);
}

// Whether the line `o + t dir`, t <= t_max, meets the box of `node` (padded by `trace.box_pad`);
// `inv` is 1/dir where dir is not 0.
fn trace_box_hit(o: vec3<f32>, dir: vec3<f32>, inv: vec3<f32>, node: BvhNode, t_max: f32) -> bool {
    let b0 = node.lo - vec3<f32>(trace.box_pad) - o;
    let b1 = node.hi + vec3<f32>(trace.box_pad) - o;
    let zero = dir == vec3<f32>(0.0);
    if any(zero & ((b0 > vec3<f32>(0.0)) | (b1 < vec3<f32>(0.0)))) {
        return false;
    }
    let t0 = b0 * inv;
    let t1 = b1 * inv;
    let near = select(min(t0, t1), vec3<f32>(-TRACE_BIG), zero);
    let far = select(max(t0, t1), vec3<f32>(TRACE_BIG), zero);
    let lo = max(max(near.x, near.y), near.z);
    let hi = min(min(min(far.x, far.y), far.z), t_max);
    return lo <= hi;
}

// Updates the running count of the medium of `packed` (medium << 1 | (winding < 0)) at a crossing.
fn trace_step(counts: ptr<function, array<i32, MAX_TRACE_MEDIA>>, packed: u32) {
    let m = packed >> 1u;
    if trace.media[m].parity != 0u {
        (*counts)[m] = (*counts)[m] ^ 1;
    } else {
        (*counts)[m] = (*counts)[m] - select(1, -1, (packed & 1u) != 0u);
    }
}

// Adds `piece` to the channel of the last medium whose count says it contains the piece.
fn trace_credit(
    counts: ptr<function, array<i32, MAX_TRACE_MEDIA>>,
    piece: f32,
    lengths: ptr<function, array<f32, MAX_TRACE_MEDIA>>,
) {
    for (var k = 0u; k < trace.medium_count; k++) {
        let m = trace.medium_count - 1u - k;
        if (*counts)[m] != 0 {
            let c = trace.media[m].channel;
            if c != SENTINEL {
                (*lengths)[c] += piece;
            }
            return;
        }
    }
}

// Sets every length to zero (a flagged segment's).
fn trace_zero(lengths: ptr<function, array<f32, MAX_TRACE_MEDIA>>) {
    for (var c = 0u; c < MAX_TRACE_MEDIA; c++) {
        (*lengths)[c] = 0.0;
    }
}

// Writes into `lengths[c]` the length of `a -> b` inside the medium of channel `c` (channels up
// to `trace.channel_count`; the rest zero) and returns the status: TRACE_OK, or TRACE_OVERFLOW /
// TRACE_INVALID / TRACE_UNCERTAIN / TRACE_ASK bits with every length zero.
fn trace_segment(a: vec3<f32>, b: vec3<f32>, lengths: ptr<function, array<f32, MAX_TRACE_MEDIA>>) -> u32 {
    trace_zero(lengths);
    if !(all(abs(a) <= vec3<f32>(TRACE_BIG)) && all(abs(b) <= vec3<f32>(TRACE_BIG))) {
        return TRACE_INVALID;
    }
    let len = length(b - a);
    if len == 0.0 {
        return TRACE_OK;
    }
    let dir = (b - a) / len;
    let u = trace_perpendicular(dir);
    let v = cross(dir, u);
    let zero = dir == vec3<f32>(0.0);
    let inv = select(vec3<f32>(1.0) / select(dir, vec3<f32>(1.0), zero), vec3<f32>(0.0), zero);
    // Open meshes: how far the CPU's f64 segment may lie from this one (its ends rounded to f32).
    let ends_err = open_endpoint_error(a, b);

    var counts: array<i32, MAX_TRACE_MEDIA>;
    var ts: array<f32, MAX_TRACE_CROSSINGS>;
    var packed: array<u32, MAX_TRACE_CROSSINGS>;
    // Open meshes: per kept crossing, how far the CPU may place it from `ts`.
    var errs: array<f32, MAX_TRACE_CROSSINGS>;
    // Open meshes: the largest error of an open mesh's crossing within its error of `a` (of `b`),
    // which the CPU may count on the other side of the segment's end; -1 for none.
    var start_err = -1.0;
    var end_err = -1.0;
    var n = 0u;
    var status = TRACE_OK;
    var i = 0u;
    while i < trace.node_count {
        let node = trace_nodes[i];
        if (node.entry & TRACE_LEAF) != 0u {
            let tri = trace_triangles[node.entry & ~TRACE_LEAF];
            var t = 0.0;
            var uncertainty = 0.0;
            var secant = 0.0;
            let winding = trace_triangle(a, dir, u, v, tri, &t, &uncertainty, &secant);
            if winding != 0 && t <= len + uncertainty && uncertainty > trace.tolerance {
                // Before the segment it would not matter where, but whether it is before.
                if t >= -uncertainty {
                    status |= TRACE_UNCERTAIN;
                }
            }
            let err = uncertainty + ends_err * (secant + 1.0);
            if winding != 0 && trace.media[tri.medium].lattice != SENTINEL {
                if abs(t) <= err {
                    start_err = max(start_err, err);
                }
                if abs(t - len) <= err {
                    end_err = max(end_err, err);
                }
            }
            if winding != 0 && t <= len {
                let p = (tri.medium << 1u) | u32(winding < 0);
                if t < 0.0 {
                    trace_step(&counts, p);
                } else if n == MAX_TRACE_CROSSINGS {
                    status |= TRACE_OVERFLOW;
                } else {
                    // Insert, keeping the list sorted along the segment.
                    var k = n;
                    while k > 0u && ts[k - 1u] > t {
                        ts[k] = ts[k - 1u];
                        packed[k] = packed[k - 1u];
                        errs[k] = errs[k - 1u];
                        k--;
                    }
                    ts[k] = t;
                    packed[k] = p;
                    errs[k] = err;
                    n++;
                }
            }
            i = node.exit;
        } else if trace_box_hit(a, dir, inv, node, len) {
            i = node.entry;
        } else {
            i = node.exit;
        }
    }
    if status != TRACE_OK {
        return status;
    }
    if trace.open != 0u {
        let open = open_segment(a, b, dir, len, n, &ts, &packed, &errs, vec2<f32>(start_err, end_err), &counts, lengths);
        if open != TRACE_OK {
            trace_zero(lengths);
        }
        return open;
    }
    var t = 0.0;
    for (var k = 0u; k < n; k++) {
        if ts[k] > t {
            trace_credit(&counts, ts[k] - t, lengths);
            t = ts[k];
        }
        trace_step(&counts, packed[k]);
    }
    if len > t {
        trace_credit(&counts, len - t, lengths);
    }
    return TRACE_OK;
}

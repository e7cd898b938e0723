// The light-space tau table's pair search (crates/vnm-render/src/tables/gpu_search.rs): for every
// surface voxel (a row), the sorted distinct surface ids of the VNM light map within the row's
// light-space footprint, texel by texel as `candidate_rows` in tables/cpu_search.rs tests them; then
// the (row, s_in) pairs expanded into the pair tracer's segments.
//
// The footprint test `dx * dx + dy * dy > r2` is decided as the CPU decides it (two rounded
// products, a rounded sum): the products are plain multiplications (correctly rounded) and the
// sum is added in integer arithmetic (`add_positive`), so no compiler can fuse them into an fma
// and move a texel across the footprint's edge.

#include "gpu_types.wgsl"
#include "table_search_bindings.wgsl"

const SEARCH_GROUP_SIZE: u32 = 64u;

// The invocation's index along a dispatch of `num_workgroups` groups (2D past 65535 groups).
fn search_index(gid: vec3<u32>, groups: vec3<u32>) -> u32 {
    return gid.x + gid.y * groups.x * SEARCH_GROUP_SIZE;
}

// The bits of fl(x + y) for the bits of two non-negative finite f32 values, rounded to nearest
// even as IEEE addition rounds.
fn add_positive(x: u32, y: u32) -> u32 {
    let a = max(x, y);
    let b = min(x, y);
    if b == 0u {
        return a;
    }
    let ea = a >> 23u;
    let eb = b >> 23u;
    // Mantissas with the hidden bit and three extra bits (guard, round, sticky).
    let ma = ((a & 0x7fffffu) | select(0u, 0x800000u, ea != 0u)) << 3u;
    var mb = ((b & 0x7fffffu) | select(0u, 0x800000u, eb != 0u)) << 3u;
    let fa = max(ea, 1u);
    let d = fa - max(eb, 1u);
    if d >= 27u {
        mb = 1u;
    } else if d > 0u {
        let lost = mb & ((1u << d) - 1u);
        mb = (mb >> d) | select(0u, 1u, lost != 0u);
    }
    var m = ma + mb;
    var e = fa;
    if m >= (1u << 27u) {
        m = (m >> 1u) | (m & 1u);
        e += 1u;
    }
    let low = m & 7u;
    m = m >> 3u;
    if low > 4u || (low == 4u && (m & 1u) == 1u) {
        m += 1u;
    }
    if m >= (1u << 24u) {
        m = m >> 1u;
        e += 1u;
    }
    if e >= 255u {
        return 0x7f800000u;
    }
    if (m & 0x800000u) == 0u {
        // Subnormal (e == 1).
        return m;
    }
    return (e << 23u) | (m & 0x7fffffu);
}

// Distances below this may be flushed to zero when squared: the row goes to the CPU.
const TINY_DISTANCE: f32 = 8.6736174e-19; // 2^-60

// One workgroup searches one row: its invocations share the footprint's texels and insert the
// ids into a hash set in workgroup memory (open addressing, twice the bound's slots). No loop
// of an invocation runs more than MAX_TEXELS_PER_INVOCATION times (llvmpipe ends a loop after
// 65535 iterations of one invocation, all its runs together).
const HASH_BITS: u32 = 8u;
const HASH_SLOTS: u32 = 256u; // 1 << HASH_BITS, 2 * TABLE_ROW_IDS
const MAX_TEXELS_PER_INVOCATION: u32 = 16384u;
// Retries of a compare-exchange that failed spuriously (the weak form may) before the row is
// left to the CPU.
const CAS_RETRIES: u32 = 64u;

var<workgroup> slots: array<atomic<u32>, HASH_SLOTS>;
var<workgroup> distinct: atomic<u32>;
var<workgroup> flagged: atomic<u32>;

// Inserts `id` into the row's set; false when the set is full or the row is flagged.
fn insert_id(id: u32) -> bool {
    let h = (id * 0x9e3779b1u) >> (32u - HASH_BITS);
    var retries = 0u;
    var p = 0u;
    while p < HASH_SLOTS {
        let slot = (h + p) & (HASH_SLOTS - 1u);
        let seen = atomicLoad(&slots[slot]);
        if seen == id {
            return true;
        }
        if seen != SENTINEL {
            p += 1u;
            continue;
        }
        let got = atomicCompareExchangeWeak(&slots[slot], SENTINEL, id);
        if got.exchanged {
            if atomicAdd(&distinct, 1u) >= search.row_bound {
                atomicStore(&flagged, 1u);
            }
            return true;
        }
        if got.old_value == id {
            return true;
        }
        if got.old_value == SENTINEL {
            // A spurious failure: try the same slot again.
            retries += 1u;
            if retries > CAS_RETRIES {
                return false;
            }
            continue;
        }
        p += 1u;
    }
    return false;
}

// Searches row `r` (the workgroup's) into `slots`; its distinct count, or ROW_FLAGGED when the
// row's ids overflow the bound, its footprint is too large for one workgroup or a distance is
// too small to square exactly (the CPU does that row). Every invocation of the group calls it.
fn search_row(r: u32, lid: u32) -> u32 {
    for (var k = lid; k < HASH_SLOTS; k += SEARCH_GROUP_SIZE) {
        atomicStore(&slots[k], SENTINEL);
    }
    if lid == 0u {
        atomicStore(&distinct, 0u);
        atomicStore(&flagged, 0u);
    }
    workgroupBarrier();
    let t = row_texel[r];
    let size = f32(search.light_map);
    let lo = max(floor(t - vec2<f32>(search.radius)), vec2<f32>(0.0));
    let hi = min(floor(t + vec2<f32>(search.radius)), vec2<f32>(size - 1.0));
    if hi.x >= lo.x && hi.y >= lo.y {
        let w = u32(hi.x - lo.x) + 1u;
        let h = u32(hi.y - lo.y) + 1u;
        // Each invocation takes every 64th texel row, left to right (neighbouring texels mostly
        // repeat an id: `last` skips them): at most ceil(h / 64) * w iterations.
        if (h / SEARCH_GROUP_SIZE + 1u) * w > MAX_TEXELS_PER_INVOCATION {
            if lid == 0u {
                atomicStore(&flagged, 1u);
            }
        } else {
            let r2 = search.radius2;
            // Far from the disc's edge any evaluation order (fma or not) agrees with the CPU's
            // rounded products and sum; near it (and for a radius so small that squares could
            // be flushed) the sum is done exactly as the CPU does it.
            let fast = r2 > 1.0e-30;
            let inside = r2 * (1.0 - 1.0 / 1048576.0);
            let outside = r2 * (1.0 + 1.0 / 1048576.0);
            let x0 = i32(lo.x);
            let x1 = i32(hi.x);
            var last = SENTINEL;
            let step = i32(SEARCH_GROUP_SIZE);
            for (var ty = i32(lo.y) + i32(lid); ty <= i32(hi.y); ty += step) {
                let dy = max(max(f32(ty) - t.y, 0.0), t.y - f32(ty + 1));
                let qy = dy * dy;
                if dy > 0.0 && dy < TINY_DISTANCE {
                    atomicStore(&flagged, 1u);
                }
                for (var tx = x0; tx <= x1; tx++) {
                    let dx = max(max(f32(tx) - t.x, 0.0), t.x - f32(tx + 1));
                    if dx > 0.0 && dx < TINY_DISTANCE {
                        atomicStore(&flagged, 1u);
                        break;
                    }
                    let d2 = dx * dx + qy;
                    if fast && d2 > outside {
                        continue;
                    }
                    if !(fast && d2 < inside)
                        && add_positive(bitcast<u32>(dx * dx), bitcast<u32>(qy))
                            > bitcast<u32>(r2) {
                        continue;
                    }
                    let id = textureLoad(light_vnm, vec2<i32>(tx, ty), 0).r;
                    if id == SENTINEL || id >= search.surface_count || id == last {
                        continue;
                    }
                    last = id;
                    if !insert_id(id) {
                        atomicStore(&flagged, 1u);
                    }
                    if atomicLoad(&flagged) != 0u {
                        break;
                    }
                }
                if atomicLoad(&flagged) != 0u {
                    break;
                }
            }
        }
    }
    workgroupBarrier();
    if atomicLoad(&flagged) != 0u {
        return ROW_FLAGGED;
    }
    return atomicLoad(&distinct);
}

// The row of a workgroup of `num_workgroups` (2D past 65535 groups).
fn search_group(wid: vec3<u32>, groups: vec3<u32>) -> u32 {
    return wid.x + wid.y * groups.x;
}

// Pass 1: each row's distinct count (or ROW_FLAGGED) into `row_words[r]`.
@compute @workgroup_size(64)
fn cs_count_rows(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let r = search_group(wid, groups);
    if r >= search.row_count {
        return;
    }
    let count = search_row(r, lid);
    if lid == 0u {
        row_words[r] = count;
    }
}

// Pass 2: with `row_words` now the rows' offsets (S + 1 words), each row's sorted ids into
// `row_ids` (an id's place is the number of smaller ids in the set). Flagged rows are left to
// the CPU; a row whose count differs from pass 1's is counted in `search_status[0]` (the
// caller refuses the table).
@compute @workgroup_size(64)
fn cs_write_rows(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let r = search_group(wid, groups);
    if r >= search.row_count {
        return;
    }
    let count = search_row(r, lid);
    if count == ROW_FLAGGED {
        return;
    }
    let base = row_words[r];
    if count != row_words[r + 1u] - base {
        if lid == 0u {
            atomicAdd(&search_status[0], 1u);
        }
        return;
    }
    for (var k = lid; k < HASH_SLOTS; k += SEARCH_GROUP_SIZE) {
        let v = atomicLoad(&slots[k]);
        if v == SENTINEL {
            continue;
        }
        var rank = 0u;
        for (var j = 0u; j < HASH_SLOTS; j++) {
            rank += select(0u, 1u, atomicLoad(&slots[j]) < v);
        }
        row_ids[base + rank] = v;
    }
}

// Pass 3: pairs `pair_base + i` (i < `pair_count`) as the pair tracer's segments, from the
// lower id's inner point to the higher's (`PairTracer::segment`).
@compute @workgroup_size(64)
fn cs_expand_pairs(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = search_index(gid, groups);
    if i >= search.pair_count {
        return;
    }
    let k = search.pair_base + i;
    // The last row whose offset is at most k (empty rows share their offset).
    var lo = 0u;
    var hi = search.row_count - 1u;
    while lo < hi {
        let mid = (lo + hi + 1u) / 2u;
        if row_words[mid] <= k {
            lo = mid;
        } else {
            hi = mid - 1u;
        }
    }
    let s_in = row_ids[k];
    pair_segments[2u * i] = inner_points[min(lo, s_in)];
    pair_segments[2u * i + 1u] = inner_points[max(lo, s_in)];
}

// A check of `add_positive` (tests only, `table_search::check_add_positive`): for i below
// `search.pair_count`, the bits of fl(a + b) for a, b the bits in `inner_points[i].xy`, into
// `row_ids[i]`.
@compute @workgroup_size(64)
fn cs_check_add(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = search_index(gid, groups);
    if i >= search.pair_count {
        return;
    }
    let ab = bitcast<vec2<u32>>(inner_points[i].xy);
    row_ids[i] = add_positive(ab.x, ab.y);
}

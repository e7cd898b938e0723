// Open meshes for mesh_trace.wgsl: the pieces of a segment between crossings resolved on the
// open meshes' winding lattices by the rule of the CPU's `ExactTracer` with lattices
// (crates/vnm-bake/src/lut/exact.rs: `add_open_piece`, `owner_at`, `locate_change`,
// `side_of_crossing`; the lattice: crates/vnm-bake/src/winding/lattice.rs `side`).
//
// Where the CPU would ask the exact winding tree (an `Ask` cell, a connected cell with no
// crossing of its medium at the piece's ends, a point off the lattice) the segment is flagged
// TRACE_ASK: the caller traces it on the CPU. So is every decision that f32 could take otherwise
// than f64: each sample carries a bound of how far the CPU's f64 sample may lie from it (`e`, in
// lattice cells), and a sample within that bound of a finer-cell boundary is looked up at the
// corners of its error box too (flagged when they differ), an interpolated |w| within its
// possible change of 1/2 is flagged, and so are a sample count, a clip against the ambiguous
// bounds or a bisection step count that sits within its error of the next integer or threshold,
// and a piece resolved by the side of a crossing whose order or end the CPU could see otherwise.
// Pieces shorter than a 1024th of the tracer's tolerance are left out (at most 65 of them: well
// inside the tolerance).

// What a lattice says about a point for one medium (the CPU's `Side`): outside, inside,
// connected (`OPEN_CONNECTED + 1 + sign`: 2, 3, 4), or ask (also: f32 cannot be sure).
const OPEN_OUTSIDE: u32 = 0u;
const OPEN_INSIDE: u32 = 1u;
const OPEN_CONNECTED: u32 = 2u;
const OPEN_ASK: u32 = 5u;

// The last medium containing a point (`owner_at`): a medium index, or one of these.
const OWNER_NONE: i32 = -1;
// Undecided: a connected cell, the point takes its neighbours' owner (the CPU's `None`).
const OWNER_DEFER: i32 = -2;
// The exact tree would be asked, or f32 cannot be sure: flag the segment.
const OWNER_ASK: i32 = -3;

// Most samples of one piece (a piece crosses at most ~1800 half-voxels at res 512).
const OPEN_MAX_SAMPLES: u32 = 8192u;
// Largest sample error, in lattice cells, before a piece is left to the CPU.
const OPEN_MAX_ERROR: f32 = 0.05;

fn open_max_abs(p: vec3<f32>) -> f32 {
    let q = abs(p);
    return max(max(q.x, q.y), q.z);
}

// A bound on how far the CPU's f64 end points lie from `a` and `b` (each coordinate rounded to
// f32 once).
fn open_endpoint_error(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return 2.0 * TRACE_F32_EPSILON * max(open_max_abs(a), open_max_abs(b));
}

// Corner `c` of slab `z0` of `trace_lattice`: `w` (bits) and the state of the cell it begins.
fn open_texel(z0: u32, c: vec3<u32>) -> vec2<u32> {
    return textureLoad(trace_lattice, vec3<i32>(c + vec3<u32>(0u, 0u, z0)), 0).xy;
}

fn open_lerp(a: f32, b: f32, t: f32) -> f32 {
    return a + (b - a) * t;
}

// A smooth cell (the CPU's `read`): `|w|` of corners `c` (x fastest) interpolated at `f`
// against 1/2; OPEN_ASK where a point `e` cells away (or f32 rounding) could read the other side.
fn open_smooth(c: array<f32, 8>, f: vec3<f32>, e: f32) -> u32 {
    var w: array<f32, 8>;
    var lo = 3.0e38;
    var hi = 0.0;
    for (var i = 0u; i < 8u; i++) {
        w[i] = abs(c[i]);
        lo = min(lo, w[i]);
        hi = max(hi, w[i]);
    }
    let x0 = open_lerp(w[0], w[1], f.x);
    let x1 = open_lerp(w[2], w[3], f.x);
    let x2 = open_lerp(w[4], w[5], f.x);
    let x3 = open_lerp(w[6], w[7], f.x);
    let v = open_lerp(open_lerp(x0, x1, f.y), open_lerp(x2, x3, f.y), f.z);
    // Along any axis |w| changes by at most (hi - lo) per cell.
    if abs(v - 0.5) <= 6.0 * (hi - lo) * e + 1.0e-5 {
        return OPEN_ASK;
    }
    return select(OPEN_OUTSIDE, OPEN_INSIDE, v > 0.5);
}

// The side of a cell state that needs no interpolation.
fn open_state_side(state: u32) -> u32 {
    if state == LATTICE_OUTSIDE {
        return OPEN_OUTSIDE;
    }
    if state == LATTICE_INSIDE {
        return OPEN_INSIDE;
    }
    if state >= LATTICE_CONNECTED && state < LATTICE_CONNECTED + 3u {
        return OPEN_CONNECTED + (state - LATTICE_CONNECTED);
    }
    return OPEN_ASK;
}

// What the lattice of slab `slab` says at `g` (lattice cells from its origin), as the CPU's
// `WindingLattice::side` does; `e` bounds the CPU's distance from `g` (for interpolation).
fn open_side_at(slab: u32, g: vec3<f32>, e: f32) -> u32 {
    let cells = trace.lattice_cells;
    if !(all(g >= vec3<f32>(0.0)) && all(g < vec3<f32>(cells))) {
        return OPEN_ASK;
    }
    let fl = floor(g);
    let base = min(vec3<u32>(fl), cells - vec3<u32>(1u));
    let frac = g - fl;
    let z0 = slab * (cells.z + 1u);
    let state = open_texel(z0, base).y;
    var c: array<f32, 8>;
    if state >= LATTICE_FINE {
        let word = (state - LATTICE_FINE) * LATTICE_FINE_WORDS;
        let f = frac * 4.0;
        let sub = min(vec3<u32>(floor(f)), vec3<u32>(3u));
        let k = sub.x + 4u * (sub.y + 4u * sub.z);
        let fine = (trace_fine[word + 125u + k / 4u] >> (8u * (k % 4u))) & 0xffu;
        if fine != LATTICE_SMOOTH {
            return open_state_side(fine);
        }
        for (var i = 0u; i < 8u; i++) {
            let d = sub + vec3<u32>(i & 1u, (i >> 1u) & 1u, i >> 2u);
            c[i] = bitcast<f32>(trace_fine[word + d.x + 5u * (d.y + 5u * d.z)]);
        }
        return open_smooth(c, f - vec3<f32>(sub), 4.0 * e);
    }
    if state != LATTICE_SMOOTH {
        return open_state_side(state);
    }
    for (var i = 0u; i < 8u; i++) {
        let d = base + vec3<u32>(i & 1u, (i >> 1u) & 1u, i >> 2u);
        c[i] = bitcast<f32>(open_texel(z0, d).x);
    }
    return open_smooth(c, frac, e);
}

// `open_side_at`, or OPEN_ASK where the CPU's point, within `e` cells of `g`, could lie in a
// finer cell (a quarter cell: coarse boundaries are among them) that answers otherwise.
fn open_side(slab: u32, g: vec3<f32>, e: f32) -> u32 {
    let s = open_side_at(slab, g, e);
    let f4 = g * 4.0;
    let near = abs(f4 - round(f4)) <= vec3<f32>(8.0 * e);
    if s == OPEN_ASK || !any(near) {
        return s;
    }
    for (var i = 0u; i < 8u; i++) {
        let d = vec3<f32>(f32(i & 1u), f32((i >> 1u) & 1u), f32(i >> 2u)) * 2.0 - 1.0;
        let p = g + select(vec3<f32>(0.0), d * (2.0 * e), near);
        if open_side_at(slab, p, e) != s {
            return OPEN_ASK;
        }
    }
    return s;
}

// The CPU's `side_of_crossing`: whether a connected cell whose inside corners have sign `sign`
// is inside medium `m`, by the crossing at an end of the piece (`ends`: packed crossings, or
// SENTINEL): 1 inside, 0 outside, -1 when neither end is a crossing of `m` or the sign is 0.
fn open_side_of_crossing(m: u32, sign: i32, ends: vec2<u32>) -> i32 {
    if sign == 0 {
        return -1;
    }
    // Bit 0 of a packed crossing: winding -1.
    var in_front = false;
    if ends.x != SENTINEL && (ends.x >> 1u) == m {
        in_front = (ends.x & 1u) == 0u;
    } else if ends.y != SENTINEL && (ends.y >> 1u) == m {
        in_front = (ends.y & 1u) != 0u;
    } else {
        return -1;
    }
    return i32(in_front == (sign < 0));
}

// The CPU's `owner_at` at lattice point `g` (error `e` cells): closed media by their crossing
// counts, open ones by their lattice; a connected cell defers, or with `resolve` takes the side
// of a crossing at the piece's `ends` (OWNER_ASK where those might not be the CPU's: `fragile`).
fn open_owner(
    counts: ptr<function, array<i32, MAX_TRACE_MEDIA>>,
    g: vec3<f32>,
    e: f32,
    resolve: bool,
    ends: vec2<u32>,
    fragile: bool,
) -> i32 {
    for (var k = 0u; k < trace.medium_count; k++) {
        let m = trace.medium_count - 1u - k;
        let slab = trace.media[m].lattice;
        var contains = (*counts)[m] != 0;
        if slab != SENTINEL {
            let side = open_side(slab, g, e);
            if side == OPEN_ASK {
                return OWNER_ASK;
            }
            if side >= OPEN_CONNECTED {
                if !resolve {
                    return OWNER_DEFER;
                }
                let by = open_side_of_crossing(m, i32(side - OPEN_CONNECTED) - 1, ends);
                if by < 0 || fragile {
                    return OWNER_ASK;
                }
                contains = by == 1;
            } else {
                contains = side == OPEN_INSIDE;
            }
        }
        if contains {
            return i32(m);
        }
    }
    return OWNER_NONE;
}

// Adds `piece` to the channel of medium `owner`, if it is one and has a channel.
fn open_credit(owner: i32, piece: f32, lengths: ptr<function, array<f32, MAX_TRACE_MEDIA>>) {
    if owner >= 0 {
        let c = trace.media[u32(owner)].channel;
        if c != SENTINEL {
            (*lengths)[c] += piece;
        }
    }
}

// One segment's geometry for the open-piece functions.
struct OpenLine {
    a: vec3<f32>,
    dir: vec3<f32>,
    // Error of any point of the segment against the CPU's, apart from its pieces' ends, world.
    base: f32,
    // Error of lattice coordinates from f32 rounding of the lattice's frame, cells.
    frame: f32,
}

// Lattice coordinates of the point `t` along the line.
fn open_grid(line: OpenLine, t: f32) -> vec3<f32> {
    return (line.a + line.dir * t - trace.lattice_origin) / trace.lattice_step;
}

// The CPU's `locate_change`: bisects `lo` (owned by `owner`) .. `hi` down to the open resolution
// into `change`; TRACE_ASK where a step could go otherwise than on the CPU.
fn open_locate(
    line: OpenLine,
    counts: ptr<function, array<i32, MAX_TRACE_MEDIA>>,
    range: vec2<f32>,
    owner: i32,
    es: f32,
    change: ptr<function, f32>,
) -> u32 {
    var lo = range.x;
    var hi = range.y;
    let res = trace.open_resolution;
    let e = es / trace.lattice_step + line.frame;
    for (var step = 0u; step < 64u; step++) {
        let l = hi - lo;
        // The CPU stops when its interval is no longer than the resolution: at the same step.
        if abs(l - res) <= 2.0 * es + 1.0e-5 * res {
            return TRACE_ASK;
        }
        if !(l > res) {
            break;
        }
        let mid = 0.5 * (lo + hi);
        let o = open_owner(counts, open_grid(line, mid), e, false, vec2<u32>(SENTINEL), false);
        if o == OWNER_ASK {
            return TRACE_ASK;
        }
        if o == OWNER_DEFER {
            break;
        }
        if o == owner {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    *change = 0.5 * (lo + hi);
    return TRACE_OK;
}

// The CPU's `add_open_piece` for the piece `t.x .. t.y` (ends placed within `err.x`, `err.y`
// of the CPU's, crossings `ends` at them; `fragile` when those might not be the CPU's):
// credits it to `lengths`, or returns TRACE_ASK.
fn open_piece(
    line: OpenLine,
    t: vec2<f32>,
    err: vec2<f32>,
    ends: vec2<u32>,
    fragile: bool,
    counts: ptr<function, array<i32, MAX_TRACE_MEDIA>>,
    lengths: ptr<function, array<f32, MAX_TRACE_MEDIA>>,
) -> u32 {
    let t0 = t.x;
    let t1 = t.y;
    let len = t1 - t0;
    if len <= trace.tolerance * (1.0 / 1024.0) {
        return TRACE_OK;
    }
    let eps4 = 4.0 * TRACE_F32_EPSILON;
    // The part within the ambiguous bounds (the CPU's `clip`), with the errors of its ends.
    var c0 = t0;
    var c1 = t0;
    var e0 = err.x;
    var e1 = err.x;
    var clipped = false;
    if trace.has_ambiguous != 0u {
        var near = t0;
        var far = t1;
        var en = err.x;
        var ef = err.y;
        var miss = false;
        for (var k = 0u; k < 3u; k++) {
            let lo = trace.ambiguous_lo[k];
            let hi = trace.ambiguous_hi[k];
            let ak = line.a[k];
            let plane_err = 2.0 * line.base + eps4 * (abs(lo) + abs(hi) + abs(ak));
            if line.dir[k] == 0.0 {
                if abs(ak - lo) <= plane_err || abs(ak - hi) <= plane_err {
                    return TRACE_ASK;
                }
                if ak < lo || ak > hi {
                    miss = true;
                }
                continue;
            }
            let inv = 1.0 / line.dir[k];
            let u = (lo - ak) * inv;
            let v = (hi - ak) * inv;
            let eu = plane_err * abs(inv) + eps4 * abs(u);
            let ev = plane_err * abs(inv) + eps4 * abs(v);
            let tn = min(u, v);
            let tf = max(u, v);
            if tn > near {
                near = tn;
                en = select(ev, eu, u < v);
            }
            if tf < far {
                far = tf;
                ef = select(eu, ev, u < v);
            }
        }
        if !miss {
            // Whether the CPU's clip is empty could go either way.
            if abs(far - near) <= en + ef {
                return TRACE_ASK;
            }
            if near < far {
                c0 = near;
                c1 = far;
                e0 = en;
                e1 = ef;
                clipped = true;
            }
        }
    }
    let span = c1 - c0;
    let x = span / trace.sample_spacing;
    let n = u32(ceil(x));
    if clipped && abs(x - round(x)) <= (e0 + e1) / trace.sample_spacing + 1.0e-6 * x + 1.0e-6 {
        return TRACE_ASK;
    }
    if n > OPEN_MAX_SAMPLES {
        return TRACE_ASK;
    }
    // Error of a sample's position, world units and lattice cells.
    let es = line.base + max(e0, e1) + eps4 * (abs(c0) + abs(c1));
    let e = es / trace.lattice_step + line.frame;
    if e > OPEN_MAX_ERROR {
        return TRACE_ASK;
    }
    // The first decided sample.
    var first = OWNER_DEFER;
    for (var k = 0u; k < n; k++) {
        let tk = c0 + (f32(k) + 0.5) / f32(n) * span;
        let o = open_owner(counts, open_grid(line, tk), e, false, ends, false);
        if o == OWNER_ASK {
            return TRACE_ASK;
        }
        if o != OWNER_DEFER {
            first = o;
            break;
        }
    }
    if first == OWNER_DEFER {
        // No sample decides: the midpoint, a connected cell by the side of a crossing at an end.
        let em = (line.base + max(err.x, err.y) + eps4 * (abs(t0) + abs(t1))) / trace.lattice_step
            + line.frame;
        let o = open_owner(counts, open_grid(line, t0 + 0.5 * len), em, true, ends, fragile);
        if o == OWNER_ASK {
            return TRACE_ASK;
        }
        open_credit(o, len, lengths);
        return TRACE_OK;
    }
    var current = first;
    var start = t0;
    var last = -1;
    for (var k = 0u; k < n; k++) {
        let tk = c0 + (f32(k) + 0.5) / f32(n) * span;
        let o = open_owner(counts, open_grid(line, tk), e, false, ends, false);
        if o == OWNER_DEFER {
            continue;
        }
        if o == OWNER_ASK {
            return TRACE_ASK;
        }
        if o != current {
            var lo = c0;
            if last >= 0 {
                lo = c0 + (f32(last) + 0.5) / f32(n) * span;
            }
            var change = 0.0;
            if open_locate(line, counts, vec2<f32>(lo, tk), current, es, &change) != TRACE_OK {
                return TRACE_ASK;
            }
            open_credit(current, change - start, lengths);
            start = change;
            current = o;
        }
        last = i32(k);
    }
    open_credit(current, t1 - start, lengths);
    return TRACE_OK;
}

// Whether packed crossing `p` is of an open mesh.
fn open_crossing(p: u32) -> bool {
    return trace.media[p >> 1u].lattice != SENTINEL;
}

// Whether kept crossing `k` of `n` might sit on the other side of a neighbour on the CPU (both
// within their errors, of different media or windings, one of an open mesh): the pieces it ends
// must not be resolved by it.
fn open_fragile(
    k: u32,
    n: u32,
    ts: ptr<function, array<f32, MAX_TRACE_CROSSINGS>>,
    packed: ptr<function, array<u32, MAX_TRACE_CROSSINGS>>,
    errs: ptr<function, array<f32, MAX_TRACE_CROSSINGS>>,
) -> bool {
    for (var j = max(k, 1u) - 1u; j <= min(k + 1u, n - 1u); j++) {
        if j != k && abs((*ts)[j] - (*ts)[k]) <= (*errs)[j] + (*errs)[k]
            && (*packed)[j] != (*packed)[k]
            && (open_crossing((*packed)[j]) || open_crossing((*packed)[k])) {
            return true;
        }
    }
    return false;
}

// The pieces of the segment `a -> b` (`len` along unit `dir`) between its `n` sorted crossings
// `ts`/`packed` (placed within `errs` of the CPU's), resolved as the CPU's `lengths` does with
// open meshes. `fragile_ends`: the largest error of an open mesh's crossing near `a` and near
// `b` (-1: none), which the CPU may see on the other side of the end. `counts` holds the
// crossing counts before the segment. TRACE_OK or TRACE_ASK.
fn open_segment(
    a: vec3<f32>,
    b: vec3<f32>,
    dir: vec3<f32>,
    len: f32,
    n: u32,
    ts: ptr<function, array<f32, MAX_TRACE_CROSSINGS>>,
    packed: ptr<function, array<u32, MAX_TRACE_CROSSINGS>>,
    errs: ptr<function, array<f32, MAX_TRACE_CROSSINGS>>,
    fragile_ends: vec2<f32>,
    counts: ptr<function, array<i32, MAX_TRACE_MEDIA>>,
    lengths: ptr<function, array<f32, MAX_TRACE_MEDIA>>,
) -> u32 {
    let ends_err = open_endpoint_error(a, b);
    let eps4 = 4.0 * TRACE_F32_EPSILON;
    var line: OpenLine;
    line.a = a;
    line.dir = dir;
    // The ends, the direction they give (at most twice their error over the segment) and f32
    // rounding of `a + dir t`.
    line.base = 3.0 * ends_err + eps4 * (max(open_max_abs(a), open_max_abs(b)) + len);
    // `(p - origin) / step` in f32 against f64: the origin's and the step's rounding, the
    // subtraction's and the division's.
    let cells = vec3<f32>(trace.lattice_cells);
    let reach = open_max_abs(trace.lattice_origin) + max(open_max_abs(a), open_max_abs(b));
    line.frame = 2.0 * TRACE_F32_EPSILON
        * (max(max(cells.x, cells.y), cells.z) + reach / trace.lattice_step);
    var t = 0.0;
    var t_err = line.base;
    var before = SENTINEL;
    var before_fragile = false;
    for (var k = 0u; k < n; k++) {
        let tk = (*ts)[k];
        let fk = open_fragile(k, n, ts, packed, errs);
        if tk > t {
            let fragile = before_fragile || fk
                || (fragile_ends.x >= 0.0 && t <= fragile_ends.x)
                || (fragile_ends.y >= 0.0 && tk >= len - fragile_ends.y);
            let status = open_piece(
                line,
                vec2<f32>(t, tk),
                vec2<f32>(t_err, (*errs)[k]),
                vec2<u32>(before, (*packed)[k]),
                fragile,
                counts,
                lengths,
            );
            if status != TRACE_OK {
                return status;
            }
            t = tk;
            t_err = (*errs)[k];
        }
        trace_step(counts, (*packed)[k]);
        before = (*packed)[k];
        before_fragile = fk;
    }
    if len > t {
        let fragile = before_fragile || (fragile_ends.x >= 0.0 && t <= fragile_ends.x)
            || fragile_ends.y >= 0.0;
        return open_piece(
            line,
            vec2<f32>(t, len),
            vec2<f32>(t_err, line.base),
            vec2<u32>(before, SENTINEL),
            fragile,
            counts,
            lengths,
        );
    }
    return TRACE_OK;
}

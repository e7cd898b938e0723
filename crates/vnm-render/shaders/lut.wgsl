// Reading the LUT (DESIGN §3): the tau of a pair of surface voxels from the packed table,
// split over up to LUT_BINDINGS storage bindings, or from a light bake's light-space table. Shared by the gather and ground passes;
// needs scene.wgsl (group 1) and the media uniforms. CPU twin: cpu/lookup.rs.

// Word `w` of the LUT, split over up to LUT_BINDINGS storage bindings of
// `scene.lut.words_per_chunk` words each.
fn lut_word(w: u32) -> u32 {
    if (scene.lut.chunk_count <= 1u) {
        return lut0[w];
    }
    let per = scene.lut.words_per_chunk;
    let chunk = w / per;
    return chunk_word(chunk, w - chunk * per);
}

// Word `i` of LUT binding `chunk`.
fn chunk_word(chunk: u32, i: u32) -> u32 {
    switch chunk {
        case 0u: { return lut0[i]; }
        case 1u: { return lut1[i]; }
        case 2u: { return lut2[i]; }
        case 3u: { return lut3[i]; }
        case 4u: { return lut4[i]; }
        case 5u: { return lut5[i]; }
        case 6u: { return lut6[i]; }
        case 7u: { return lut7[i]; }
        default: { return 0u; }
    }
}

// Word `w` of the light cell table (crates/vnm-render/src/tables/cell_table.rs), bound from LUT
// binding `scene.lut.cell_chunk` on.
fn cell_word(w: u32) -> u32 {
    let per = scene.lut.words_per_chunk;
    let chunk = w / per;
    return chunk_word(scene.lut.cell_chunk + chunk, w - chunk * per);
}

// Row of pair (i, j) in the upper-triangular layout, without overflowing j * (j + 1).
fn pair_row(a: u32, b: u32) -> u32 {
    let i = min(a, b);
    let j = max(a, b);
    var tri: u32;
    if ((j & 1u) == 0u) {
        tri = (j / 2u) * (j + 1u);
    } else {
        tri = j * ((j + 1u) / 2u);
    }
    return tri + i;
}

// Sum over LUT channels of sigma_t times the length in that channel's medium of the segment
// between the stored endpoints of surface voxels a != b. Entries of one row are consecutive: each
// 32-bit word is loaded once (a row of three U16 channels spans two words, not three loads).
// Entries per word as a shift (bits is 8 or 16), no integer division, and the quantization step
// applied once: a CPU adapter is instruction-bound here (docs/PERFORMANCE.md).
fn lut_tau(a: u32, b: u32) -> vec3<f32> {
    let bits = scene.lut.bits;
    let shift = select(1u, 2u, bits == 8u);
    let in_word = (1u << shift) - 1u;
    let mask = (1u << bits) - 1u;
    let first = pair_row(a, b) * scene.lut.channels;
    var index = first >> shift;
    var word = lut_word(index);
    var raw_tau = vec3<f32>(0.0);
    for (var c = 0u; c < scene.lut.channels; c++) {
        let e = first + c;
        let at = e >> shift;
        if (at != index) {
            index = at;
            word = lut_word(index);
        }
        let raw = (word >> ((e & in_word) * bits)) & mask;
        raw_tau += media.channel_sigma_t[c].rgb * f32(raw);
    }
    return raw_tau * scene.lut.scale;
}

// `scene.lut.mode` of a light bake: the LUT words hold the light-space tau table
// (crates/vnm-render/src/tables/tau_table.rs): a directory of two words per row from word 0 (the
// row's first block, and the first s_in id of that block / 32; two closing words), blocks of two
// words from `blocks_base` (a mask of the row's ids among 32 consecutive ones, the pair index of
// the first), 16-bit entries (`channels` per pair) from `entries_base`. `scene.lut.mode` is
// LUT_MODE_LIGHT there (generated, like LUT_MODE_FULL, from vnm_bake::LutMode).

// A read of the light-space table, or a value made from such reads: the value, and whether the
// table held every pair it needed (a pair it lacks reads as zero).
struct TableRead {
    value: vec3<f32>,
    found: bool,
}

// The read of a pair the table lacks.
const TABLE_MISS = TableRead(vec3<f32>(0.0), false);

// tau of pair (row, s_in) from the light-space table: the row's block of s_in, its mask bit and
// the count of the bits below it give the pair, no search; not found (and 0) when the row lacks
// s_in. CPU mirror: `PackedTable::find` (tables/tau_table.rs).
fn table_tau(row: u32, s_in: u32) -> TableRead {
    return table_tau_in(table_row(row), s_in);
}

// Row `row`'s directory entry: (its first block, its first block's id / 32, the next row's
// first block). A gather pixel reads it once per stencil row, not once per tap.
fn table_row(row: u32) -> vec3<u32> {
    return vec3<u32>(lut_word(2u * row), lut_word(2u * row + 1u), lut_word(2u * row + 2u));
}

// `table_tau` in the row whose directory entry is `dir` (`table_row`).
fn table_tau_in(dir: vec3<u32>, s_in: u32) -> TableRead {
    let start = dir.x;
    let first_block = dir.y;
    let end = dir.z;
    let block = s_in >> 5u;
    if (block < first_block || block - first_block >= end - start) {
        return TABLE_MISS;
    }
    let at = scene.lut.blocks_base + 2u * (start + block - first_block);
    let mask = lut_word(at);
    let bit = s_in & 31u;
    if (((mask >> bit) & 1u) == 0u) {
        return TABLE_MISS;
    }
    let pair = lut_word(at + 1u) + countOneBits(mask & ((1u << bit) - 1u));
    var tau = vec3<f32>(0.0);
    let first = pair * scene.lut.channels;
    for (var c = 0u; c < scene.lut.channels; c++) {
        let e = first + c;
        let word = lut_word(scene.lut.entries_base + e / 2u);
        let raw = (word >> ((e % 2u) * 16u)) & 0xffffu;
        tau += media.channel_sigma_t[c].rgb * (f32(raw) * scene.lut.scale);
    }
    return TableRead(tau, true);
}

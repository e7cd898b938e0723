// The light cell table's lookup (part of gather.wgsl, `cs_gather_cells`).

// The light cell table's out-cells of a pixel (`cells_for_pixel`): the cell of the lower-left
// one, and the four rows and bilinear weights in the order (0, 0), (1, 0), (0, 1), (1, 1);
// `found` where the table places the pixel. Layout: crates/vnm-render/src/tables/cell_table.rs.
struct CellPixel {
    base: vec2<i32>,
    rows: array<u32, 4>,
    weights: array<f32, 4>,
    found: bool,
}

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
// points lie within a voxel of x_out (x_out is where those light rays leave the object), with
// the pixel's out-cells. CPU twin: `CellTable::pixel`.
fn cells_for_pixel(p: vec2<f32>, x_out: vec3<f32>) -> CellPixel {
    var cells: CellPixel;
    let g = (p + vec2<f32>(1.0)) / scene.lut.cell_side_ndc - vec2<f32>(0.5);
    let base_f = floor(g);
    let f = g - base_f;
    cells.base = vec2<i32>(base_f);
    for (var k = 0u; k < 4u; k++) {
        let corner = vec2<i32>(i32(k & 1u), i32(k >> 1u));
        let cell = cell_index(cells.base + corner);
        if (cell == SENTINEL) {
            return cells;
        }
        let row = cell_word(cell);
        if (row == SENTINEL || !(distance(cell_point(cell, 1u), x_out) < scene.grid.voxel_size)) {
            return cells;
        }
        let wx = select(1.0 - f.x, f.x, corner.x == 1);
        let wy = select(1.0 - f.y, f.y, corner.y == 1);
        cells.rows[k] = row;
        cells.weights[k] = wx * wy;
    }
    cells.found = true;
    return cells;
}

// The mean extinction along a tap's path from the cell table: the pairs of the in-cell of light
// NDC q_in (where x_in was taken) in the pixel's four rows (`cells`), blended; not found where the
// in-cell's entry is not within a voxel of x_in, the in-cell is out of reach or a pair is
// invalid (the tap then takes the smooth lookup). CPU twin: `CellTable::mean_sigma`.
fn cells_mean_sigma(
    cells: ptr<function, CellPixel>,
    q_in: vec2<f32>,
    x_in: vec3<f32>,
) -> TableRead {
    let in_cell = vec2<i32>(floor((q_in + vec2<f32>(1.0)) / scene.lut.cell_side_ndc));
    let cell = cell_index(in_cell);
    if (cell == SENTINEL || !(distance(cell_point(cell, 0u), x_in) < scene.grid.voxel_size)) {
        return TABLE_MISS;
    }
    let reach = i32(scene.lut.cell_reach);
    let side = 2 * reach + 1;
    let per_row = u32(side * side);
    let channels = scene.lut.channels;
    var sigma = vec3<f32>(0.0);
    for (var k = 0u; k < 4u; k++) {
        let corner = vec2<i32>(i32(k & 1u), i32(k >> 1u));
        let d = in_cell - ((*cells).base + corner);
        if (any(abs(d) > vec2<i32>(reach))) {
            return TABLE_MISS;
        }
        let pair = (*cells).rows[k] * per_row + u32((d.y + reach) * side + d.x + reach);
        var s = vec3<f32>(0.0);
        for (var c = 0u; c < channels; c++) {
            let e = pair * channels + c;
            let word = cell_word(scene.lut.cell_shares_base + e / 2u);
            let raw = (word >> ((e % 2u) * 16u)) & 0xffffu;
            if (raw == 0xffffu) {
                return TABLE_MISS;
            }
            s += media.channel_sigma_t[c].rgb * (f32(raw) / CELL_SHARE_ONE);
        }
        sigma += (*cells).weights[k] * s;
    }
    return TableRead(sigma, true);
}

// `cell_table::SHARE_ONE` (tables/cell_table.rs): the share of a whole chord.
const CELL_SHARE_ONE: f32 = 65534.0;

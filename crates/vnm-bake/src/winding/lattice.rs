//! A lattice of one mesh's winding number for fast inside/outside of points along the `exact`
//! LUT's segments: most points are decided by a lookup, the exact tree answers the rest.

use glam::DVec3;
use rayon::prelude::*;

use super::tree::WindingTree;

/// What a [`WindingLattice`] says about a point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Inside (`true`) or outside: all eight corners of its cell clearly agree, or the cell holds
    /// no surface (where `w` is smooth) and the trilinear interpolation of `|w|` is over or under
    /// 1/2.
    Known(bool),
    /// Its cell holds surface but every corner is clearly inside or clearly outside: the point is
    /// on the side of whatever it is connected to without crossing the surface (its neighbours
    /// along a piece of segment between two crossings, or the triangle it was reached through).
    /// The value is the sign of `w` at the cell's inside corners: `1` when the inside lies
    /// behind the cell's triangles (outward wound), `-1` in front of them, `0` when no corner is
    /// inside (or they disagree).
    Connected(i8),
    /// Its cell holds surface and a corner is near 1/2 (a hole's rim, a gap), or an open
    /// boundary edge passes through it, also in the finer cells it is split into: ask the exact
    /// tree.
    Ask,
}

/// The state of one cell (see [`Side`]); read through [`WindingLattice::cell_states`] by another
/// evaluator of the same rule (the GPU tracer).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cell {
    /// No surface, every corner's `|w|` under 1/4.
    Outside,
    /// No surface, every corner's `|w|` over 3/4.
    Inside,
    /// No surface in the cell, some corner in `[1/4, 3/4]`: interpolate.
    Smooth,
    /// Surface, every corner clear: [`Side::Connected`] with this sign.
    Connected(i8),
    /// Surface and an ambiguous corner, or an open boundary edge (finer cells only; a coarse
    /// cell of either kind is split): ask the exact tree.
    Ask,
    /// An ambiguous cell with surface, split into [`FINE`]³ cells: index into
    /// [`WindingLattice::fine_cells`].
    Fine(u32),
}

/// Cells holding surface whose corners are ambiguous are split into this many cells along each
/// axis, with `w` sampled exactly at their corners.
pub const FINE: usize = 4;

// The finer cells' surface flags of a split cell are one `u64`.
const _: () = assert!(FINE * FINE * FINE == 64);

/// The finer cells of one split cell.
struct FineCells {
    /// `w` at the `(FINE + 1)³` corners, x fastest.
    values: Vec<f32>,
    /// The `FINE³` cells' states (never [`Cell::Fine`]).
    cells: Vec<Cell>,
}

/// `w` of one mesh sampled at the corners of a lattice, for fast classification of points:
/// see [`Side`]. A cell holds surface when the bounding box of a triangle overlaps it (a
/// superset, so that a cell without surface really has a smooth `w`). A cell that holds
/// surface and has a corner near 1/2, or that holds surface next to a cell with a corner near
/// 1/2, is split once into [`FINE`]³ cells with `w` sampled exactly at their corners,
/// classified the same way, so that the exact tree is asked only next to holes' rims.
pub struct WindingLattice {
    origin: DVec3,
    step: f64,
    /// Corner counts along x, y, z.
    dims: [usize; 3],
    values: Vec<f32>,
    /// Per cell (`dims - 1` along each axis), its state.
    cells: Vec<Cell>,
    fine: Vec<FineCells>,
    /// Bounds of the cells where the side can change without crossing the surface: split cells,
    /// and smooth cells whose corners straddle 1/2.
    ambiguous: Option<(DVec3, DVec3)>,
}

/// `i`'s coordinates in a box of `dims`, x fastest.
fn coords(i: usize, dims: [usize; 3]) -> [usize; 3] {
    [
        i % dims[0],
        (i / dims[0]) % dims[1],
        i / (dims[0] * dims[1]),
    ]
}

impl WindingLattice {
    /// A cell whose corners are all below this `|w|` is outside.
    pub const OUTSIDE_BELOW: f32 = 0.25;
    /// A cell whose corners are all above this `|w|` is inside.
    pub const INSIDE_ABOVE: f32 = 0.75;

    /// Samples `tree` at the corners of `cells` cubes of edge `step` from `origin` (rayon).
    pub fn new(tree: &WindingTree, origin: DVec3, step: f64, cells: [u32; 3]) -> Self {
        let dims = cells.map(|c| c as usize + 1);
        let values = sample(tree, origin, step, dims);
        let cell_dims = cells.map(|c| c as usize);
        let surface = surface_cells(&tree.triangles, origin, step, cell_dims);
        // The mesh's open boundary, each edge as a degenerate triangle for the box tests: `w`
        // passes 1/2 there without a crossing (the surface of `w = 1/2` spans each hole from
        // its rim), so a cell it touches is never connected.
        let rim_edges = boundary_edges(&tree.triangles);
        let rim = surface_cells(&rim_edges, origin, step, cell_dims);
        let mut cells: Vec<Cell> = (0..surface.len())
            .map(|i| {
                if rim[i] {
                    return Cell::Ask;
                }
                classify(
                    &corner_values(&values, dims, coords(i, cell_dims)),
                    surface[i],
                )
            })
            .collect();
        // Split the ambiguous cells with surface, and the connected cells next to an ambiguous
        // one: `|w|` can pass 1/2 inside those although their corners are clear.
        let ambiguous = |c: Cell| matches!(c, Cell::Smooth | Cell::Ask);
        let split: Vec<usize> = (0..cells.len())
            .filter(|i| match cells[*i] {
                Cell::Ask => true,
                Cell::Connected(_) => {
                    neighbours(coords(*i, cell_dims), cell_dims).any(|n| ambiguous(cells[n]))
                }
                _ => false,
            })
            .collect();
        let fine_step = step / FINE as f64;
        let fine_surface = fine_surface_masks(&tree.triangles, origin, step, cell_dims, &split);
        let fine_rim = fine_surface_masks(&rim_edges, origin, step, cell_dims, &split);
        let fine: Vec<FineCells> = split
            .par_iter()
            .enumerate()
            .map(|(slot, &i)| {
                let base = coords(i, cell_dims);
                let corner = origin + DVec3::from(base.map(|b| b as f64)) * step;
                let values = sample(tree, corner, fine_step, [FINE + 1; 3]);
                let cells = (0..FINE * FINE * FINE)
                    .map(|k| {
                        let c = coords(k, [FINE; 3]);
                        let has_surface = fine_surface[slot] >> k & 1 == 1;
                        if fine_rim[slot] >> k & 1 == 1 {
                            return Cell::Ask;
                        }
                        classify(&corner_values(&values, [FINE + 1; 3], c), has_surface)
                    })
                    .collect();
                FineCells { values, cells }
            })
            .collect();
        for (slot, i) in split.iter().enumerate() {
            cells[*i] = Cell::Fine(slot as u32);
        }
        // Where the owner of a point can change without a crossing: smooth cells whose
        // corners straddle 1/2 (elsewhere in a smooth cell the interpolation stays on one side)
        // and split cells.
        let straddles = |i: usize| {
            let c = corner_values(&values, dims, coords(i, cell_dims)).map(f32::abs);
            c.iter().any(|v| *v > 0.5) && c.iter().any(|v| *v <= 0.5)
        };
        let ambiguous = (0..cells.len())
            .filter(|i| match cells[*i] {
                Cell::Smooth => straddles(*i),
                Cell::Fine(_) => true,
                _ => false,
            })
            .map(|i| {
                let lo = origin + DVec3::from(coords(i, cell_dims).map(|c| c as f64)) * step;
                (lo, lo + DVec3::splat(step))
            })
            .reduce(|(lo, hi), (l, h)| (lo.min(l), hi.max(h)));
        Self {
            origin,
            step,
            dims,
            values,
            cells,
            fine,
            ambiguous,
        }
    }

    /// The bounds of the cells where the lattice's answer can change along a line without
    /// crossing the surface (split cells, and smooth cells whose corners' `|w|` straddle 1/2);
    /// outside them, points connected without a crossing have one answer. `None` when there
    /// are none.
    pub fn ambiguous_bounds(&self) -> Option<(DVec3, DVec3)> {
        self.ambiguous
    }

    /// The edge of a cell.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// What the lattice says about `p`; [`Side::Ask`] outside the lattice.
    pub fn side(&self, p: DVec3) -> Side {
        let g = (p - self.origin) / self.step;
        let mut base = [0usize; 3];
        for k in 0..3 {
            if !(g[k] >= 0.0 && g[k] < (self.dims[k] - 1) as f64) {
                return Side::Ask;
            }
            base[k] = g[k].floor() as usize;
        }
        let [cx, cy, _] = self.dims.map(|d| d - 1);
        let frac = [0, 1, 2].map(|k| g[k] - base[k] as f64);
        match self.cells[base[0] + cx * (base[1] + cy * base[2])] {
            Cell::Fine(slot) => {
                let fine = &self.fine[slot as usize];
                let f = frac.map(|x| x * FINE as f64);
                let sub = f.map(|x| (x.floor() as usize).min(FINE - 1));
                let cell = fine.cells[sub[0] + FINE * (sub[1] + FINE * sub[2])];
                let within = [0, 1, 2].map(|k| f[k] - sub[k] as f64);
                read(cell, within, || {
                    corner_values(&fine.values, [FINE + 1; 3], sub)
                })
            }
            cell => read(cell, frac, || corner_values(&self.values, self.dims, base)),
        }
    }

    /// How many cells were split into finer ones (for tests and reports).
    pub fn split_cells(&self) -> usize {
        self.fine.len()
    }

    /// The lattice's first corner.
    pub fn origin(&self) -> DVec3 {
        self.origin
    }

    /// Corners along x, y, z (one more than cells).
    pub fn corner_dims(&self) -> [usize; 3] {
        self.dims
    }

    /// `w` at every corner, x fastest.
    pub fn corner_values(&self) -> &[f32] {
        &self.values
    }

    /// Every cell's state, x fastest (`corner_dims - 1` along each axis); a split cell is
    /// [`Cell::Fine`] with its index into [`Self::fine_cells`].
    pub fn cell_states(&self) -> &[Cell] {
        &self.cells
    }

    /// The split cells' finer lattices, by slot: `w` at the `(FINE + 1)³` corners and the
    /// `FINE³` cells' states (never [`Cell::Fine`]), x fastest.
    pub fn fine_cells(&self) -> impl ExactSizeIterator<Item = (&[f32], &[Cell])> {
        self.fine
            .iter()
            .map(|f| (f.values.as_slice(), f.cells.as_slice()))
    }
}

/// Linear indices of the cells sharing a face, an edge or a corner with cell `c` of a box of
/// `dims` cells.
fn neighbours(c: [usize; 3], dims: [usize; 3]) -> impl Iterator<Item = usize> {
    (0..27).filter(|k| *k != 13).filter_map(move |k| {
        let d = [k % 3, (k / 3) % 3, k / 9];
        let n: Option<Vec<usize>> = (0..3)
            .map(|a| (c[a] + d[a]).checked_sub(1).filter(|v| *v < dims[a]))
            .collect();
        n.map(|n| n[0] + dims[0] * (n[1] + dims[1] * n[2]))
    })
}

/// `w` at the corners of a box of `dims` corners spaced `step` from `origin` (rayon).
fn sample(tree: &WindingTree, origin: DVec3, step: f64, dims: [usize; 3]) -> Vec<f32> {
    (0..dims[0] * dims[1] * dims[2])
        .into_par_iter()
        .map(|i| {
            let c = coords(i, dims);
            let p = origin + DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64) * step;
            tree.winding_number(p) as f32
        })
        .collect()
}

/// The state of a cell with corner values `signed` (`w`, x fastest), holding surface or not.
fn classify(signed: &[f32; 8], surface: bool) -> Cell {
    let corners = signed.map(f32::abs);
    let lo = corners.iter().copied().fold(f32::INFINITY, f32::min);
    let hi = corners.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let (out, inside) = (WindingLattice::OUTSIDE_BELOW, WindingLattice::INSIDE_ABOVE);
    let clear = corners.iter().all(|v| *v < out || *v > inside);
    match (surface, clear) {
        (false, _) if hi < out => Cell::Outside,
        (false, _) if lo > inside => Cell::Inside,
        (false, _) => Cell::Smooth,
        (true, true) => Cell::Connected(inside_sign(signed)),
        (true, false) => Cell::Ask,
    }
}

/// What a cell in state `cell` says about the point at `frac` (0..1 per axis) in it;
/// `corners` gives the cell's corner values for interpolation.
fn read(cell: Cell, frac: [f64; 3], corners: impl Fn() -> [f32; 8]) -> Side {
    match cell {
        Cell::Outside => Side::Known(false),
        Cell::Inside => Side::Known(true),
        Cell::Connected(sign) => Side::Connected(sign),
        Cell::Ask | Cell::Fine(_) => Side::Ask,
        Cell::Smooth => {
            let c = corners().map(f32::abs);
            let f = frac.map(|x| x as f32);
            let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
            let x = [0, 2, 4, 6].map(|i| lerp(c[i], c[i + 1], f[0]));
            let y = [lerp(x[0], x[1], f[1]), lerp(x[2], x[3], f[1])];
            Side::Known(lerp(y[0], y[1], f[2]) > 0.5)
        }
    }
}

/// The sign of the corners of `w` that are clearly inside (`|w| > 3/4`), 0 if there are none,
/// they disagree, or no corner is clearly outside: a crossing's side tells inside from outside
/// only where the surface separates the two (where pieces of an open mesh cut into each other,
/// `w` steps from 2 to 1 across a triangle, inside on both sides).
fn inside_sign(corners: &[f32; 8]) -> i8 {
    let inside = || {
        corners
            .iter()
            .filter(|w| w.abs() > WindingLattice::INSIDE_ABOVE)
    };
    let outside = corners
        .iter()
        .any(|w| w.abs() < WindingLattice::OUTSIDE_BELOW);
    if inside().next().is_none() || !outside {
        0
    } else if inside().all(|w| *w > 0.0) {
        1
    } else if inside().all(|w| *w < 0.0) {
        -1
    } else {
        0
    }
}

/// The edges of `triangles` that only one triangle uses (vertices matched by position), each
/// as a degenerate triangle `[a, b, b]`.
fn boundary_edges(triangles: &[[DVec3; 3]]) -> Vec<[DVec3; 3]> {
    /// A vertex position by its bits.
    type Key = [u64; 3];
    let key = |p: DVec3| -> Key { p.to_array().map(f64::to_bits) };
    // Per edge (its two ends' keys in order), how many triangles use it, and its ends.
    let mut uses: std::collections::HashMap<(Key, Key), (u32, [DVec3; 2])> =
        std::collections::HashMap::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let (ka, kb) = (key(a), key(b));
            let edge = if ka <= kb { (ka, kb) } else { (kb, ka) };
            uses.entry(edge).or_insert((0, [a, b])).0 += 1;
        }
    }
    uses.into_values()
        .filter(|(n, _)| *n == 1)
        .map(|(_, [a, b])| [a, b, b])
        .collect()
}

/// The eight corner values of the cell at `base` in a box of `dims` corners, x fastest.
fn corner_values(values: &[f32], dims: [usize; 3], base: [usize; 3]) -> [f32; 8] {
    std::array::from_fn(|corner| {
        let (dx, dy, dz) = (corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
        let (x, y, z) = (base[0] + dx, base[1] + dy, base[2] + dz);
        values[x + dims[0] * (y + dims[1] * z)]
    })
}

/// The range of cells `first..=last` (of `n`) that `lo..hi` (in cells) overlaps, padded by a
/// thousandth of a cell.
fn cell_range(lo: f64, hi: f64, n: usize) -> Option<(usize, usize)> {
    let first = (lo - 1e-3).floor().max(0.0);
    let last = (hi + 1e-3).floor().min(n as f64 - 1.0);
    (first <= last).then_some((first as usize, last as usize))
}

/// The cells of a `cells` lattice of cubes of edge `step` from `origin` that the bounding box of
/// triangle `t` overlaps, as inclusive ranges per axis.
fn overlapped(
    t: &[DVec3; 3],
    origin: DVec3,
    step: f64,
    cells: [usize; 3],
) -> Option<[(usize, usize); 3]> {
    let lo = (t[0].min(t[1]).min(t[2]) - origin) / step;
    let hi = (t[0].max(t[1]).max(t[2]) - origin) / step;
    let [Some(x), Some(y), Some(z)] = [0, 1, 2].map(|k| cell_range(lo[k], hi[k], cells[k])) else {
        return None;
    };
    Some([x, y, z])
}

/// Per cell of a `cells` lattice of cubes of edge `step` from `origin`, whether the bounding box
/// of a triangle overlaps it.
fn surface_cells(
    triangles: &[[DVec3; 3]],
    origin: DVec3,
    step: f64,
    cells: [usize; 3],
) -> Vec<bool> {
    let mut surface = vec![false; cells[0] * cells[1] * cells[2]];
    for t in triangles {
        let Some([x, y, z]) = overlapped(t, origin, step, cells) else {
            continue;
        };
        for iz in z.0..=z.1 {
            for iy in y.0..=y.1 {
                for ix in x.0..=x.1 {
                    surface[ix + cells[0] * (iy + cells[1] * iz)] = true;
                }
            }
        }
    }
    surface
}

/// For each cell of `split` (linear indices into the `cells` lattice), which of its `FINE`³
/// finer cells (bit `x + FINE (y + FINE z)`) the bounding box of a triangle overlaps.
fn fine_surface_masks(
    triangles: &[[DVec3; 3]],
    origin: DVec3,
    step: f64,
    cells: [usize; 3],
    split: &[usize],
) -> Vec<u64> {
    let mut slot_of = vec![u32::MAX; cells[0] * cells[1] * cells[2]];
    for (slot, i) in split.iter().enumerate() {
        slot_of[*i] = slot as u32;
    }
    let mut masks = vec![0u64; split.len()];
    let fine_cells = cells.map(|c| c * FINE);
    for t in triangles {
        let Some([x, y, z]) = overlapped(t, origin, step, cells) else {
            continue;
        };
        let Some(fine) = overlapped(t, origin, step / FINE as f64, fine_cells) else {
            continue;
        };
        for iz in z.0..=z.1 {
            for iy in y.0..=y.1 {
                for ix in x.0..=x.1 {
                    let slot = slot_of[ix + cells[0] * (iy + cells[1] * iz)];
                    if slot == u32::MAX {
                        continue;
                    }
                    // The finer cells of this cell within the triangle's fine range.
                    let base = [ix, iy, iz].map(|b| b * FINE);
                    let range = [0, 1, 2].map(|k| {
                        let lo = fine[k].0.max(base[k]) - base[k];
                        let hi = fine[k].1.min(base[k] + FINE - 1).saturating_sub(base[k]);
                        (lo, hi)
                    });
                    for fz in range[2].0..=range[2].1 {
                        for fy in range[1].0..=range[1].1 {
                            for fx in range[0].0..=range[0].1 {
                                masks[slot as usize] |= 1 << (fx + FINE * (fy + FINE * fz));
                            }
                        }
                    }
                }
            }
        }
    }
    masks
}

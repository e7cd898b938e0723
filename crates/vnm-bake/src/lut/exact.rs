//! Exact per-medium lengths from segment–mesh crossings.

use glam::DVec3;

use crate::trace::{Crossing, MeshTracer};
use crate::winding::WindingLattice;

/// Reusable buffers of one worker.
#[derive(Default)]
pub struct Scratch {
    hits: Vec<Crossing>,
    inside: Vec<bool>,
}

/// Computes per-channel lengths of segments against the meshes, with painter's order.
pub struct ExactTracer<'a> {
    meshes: &'a MeshTracer,
    channel_of_medium: &'a [Option<u32>],
    /// Where a mesh is open its winding number can pass 1/2 between two crossings (through a
    /// hole or a gap): a piece whose ends and midpoint disagree is halved until it is shorter
    /// than this, and each part takes its midpoint's side.
    open_resolution: f64,
    /// Per medium, a lattice of its winding number when its mesh is open (the bake's grid):
    /// most points are decided there, the rest by the exact tree.
    lattices: Vec<Option<WindingLattice>>,
}

impl<'a> ExactTracer<'a> {
    /// A tracer over `meshes`; `channel_of_medium[m]` is medium m's channel (`None` for void).
    pub fn new(meshes: &'a MeshTracer, channel_of_medium: &'a [Option<u32>]) -> Self {
        Self {
            meshes,
            channel_of_medium,
            open_resolution: 0.0,
            lattices: Vec::new(),
        }
    }

    /// Samples every open mesh's winding number at the corners of `grid`'s voxels, so that most
    /// classifications are a trilinear lookup (the bake; a few seconds for a large scan).
    pub fn with_winding_lattices(mut self, grid: &crate::Grid) -> Self {
        let origin = DVec3::from(grid.origin);
        self.lattices = (0..self.meshes.medium_count())
            .map(|m| {
                self.meshes
                    .open_lattice(m, origin, grid.voxel_size, grid.dims)
            })
            .collect();
        self
    }

    /// Sets how finely pieces through open meshes are resolved (the bake and the reference use
    /// an eighth of a voxel); 0, the default, classifies each piece by its midpoint alone.
    pub fn with_open_resolution(mut self, length: f64) -> Self {
        self.open_resolution = length.max(0.0);
        self
    }

    /// Adds to `lengths[c]` the length of `a -> b` inside the medium of channel `c`.
    ///
    /// The whole line through `a` and `b` is intersected with every mesh from outside the scene,
    /// so inside/outside of each closed mesh along the segment follows from the parity of the
    /// crossings before each point, and of each open mesh from its generalized winding number at
    /// the piece's midpoint; each piece between crossings belongs to the last medium containing
    /// it.
    pub fn lengths(&self, a: DVec3, b: DVec3, lengths: &mut [f64], scratch: &mut Scratch) {
        let len = a.distance(b);
        if len == 0.0 {
            return;
        }
        let dir = (b - a) / len;
        scratch.hits.clear();
        self.meshes
            .crossings(a, dir, f64::NEG_INFINITY, len, &mut scratch.hits);
        scratch.hits.sort_by(|x, y| x.t.total_cmp(&y.t));
        scratch.inside.clear();
        scratch.inside.resize(self.meshes.medium_count(), false);
        let mut t = 0.0f64;
        let hits = std::mem::take(&mut scratch.hits);
        for hit in &hits {
            if hit.t > t {
                let end = hit.t.min(len);
                self.add_piece(&scratch.inside, (a, dir), (t, end), lengths);
                t = end;
            }
            scratch.inside[hit.medium as usize] ^= true;
        }
        scratch.hits = hits;
        if len > t {
            self.add_piece(&scratch.inside, (a, dir), (t, len), lengths);
        }
    }

    /// Credits the piece `t0..t1` of the line `a + t dir` to the channel of the last medium
    /// containing it: crossing parity (`parity`) for closed meshes, the winding number at the
    /// piece's midpoint for open ones (see [`Self::add_open_piece`] and docs/DECISIONS.md).
    fn add_piece(
        &self,
        parity: &[bool],
        (a, dir): (DVec3, DVec3),
        (t0, t1): (f64, f64),
        lengths: &mut [f64],
    ) {
        if self.meshes.has_open() {
            self.add_open_piece(parity, (a, dir), (t0, t1), lengths);
        } else {
            self.credit(parity.iter().rposition(|i| *i), t1 - t0, lengths);
        }
    }

    /// The last medium containing `p`: closed media by `parity`, open ones by their winding
    /// number (the lattice where it decides, else the exact tree when `exact`). `None` when an
    /// open medium that matters is undecided and `exact` is off.
    fn owner_at(&self, parity: &[bool], p: DVec3, exact: bool) -> Option<Option<usize>> {
        for m in (0..parity.len()).rev() {
            let contains = if self.meshes.is_open(m) {
                let lattice = self.lattices.get(m).and_then(Option::as_ref);
                match lattice.and_then(|l| l.classify(p)) {
                    Some(v) => v,
                    None if exact => self.meshes.open_contains(m, p).unwrap_or(false),
                    None => return None,
                }
            } else {
                parity[m]
            };
            if contains {
                return Some(Some(m));
            }
        }
        Some(None)
    }

    /// [`Self::add_piece`] for a scene with open meshes: the owner of the piece's midpoint,
    /// unless a probe at a quarter or three quarters of it (decided by the lattices alone: the
    /// exact tree is too slow to ask at every probe) finds another owner; then the piece is
    /// halved, down to `open_resolution`.
    fn add_open_piece(
        &self,
        parity: &[bool],
        (a, dir): (DVec3, DVec3),
        (t0, t1): (f64, f64),
        lengths: &mut [f64],
    ) {
        let len = t1 - t0;
        let at = |f: f64| a + dir * (t0 + f * len);
        let mid = self.owner_at(parity, at(0.5), true).flatten();
        if len > self.open_resolution && self.open_resolution > 0.0 {
            let differs = [0.25, 0.75].iter().any(|f| {
                self.owner_at(parity, at(*f), false)
                    .is_some_and(|o| o != mid)
            });
            if differs {
                let half = t0 + 0.5 * len;
                self.add_open_piece(parity, (a, dir), (t0, half), lengths);
                self.add_open_piece(parity, (a, dir), (half, t1), lengths);
                return;
            }
        }
        self.credit(mid, len, lengths);
    }

    /// Adds `piece` to the channel of medium `owner`, if it has one.
    fn credit(&self, owner: Option<usize>, piece: f64, lengths: &mut [f64]) {
        if let Some(m) = owner {
            if let Some(c) = self.channel_of_medium[m] {
                lengths[c as usize] += piece;
            }
        }
    }
}

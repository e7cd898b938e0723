//! Exact per-medium lengths from segment–mesh crossings.

use std::sync::Arc;

use glam::DVec3;

use crate::grid::Grid;
use crate::inside::counted_inside;
use crate::trace::{Crossing, MeshTracer};
use crate::winding::{Side, WindingLattice};

/// Reusable buffers of one worker.
#[derive(Default)]
pub struct Scratch {
    hits: Vec<Crossing>,
    /// Per medium, the running crossing count of the line ([`MeshTracer::step`]).
    counts: Vec<i32>,
    /// Owners of the samples of one piece through open meshes (`None`: connected to the
    /// neighbours).
    samples: Vec<Option<Owner>>,
}

/// The last medium containing a point, if any.
pub(crate) type Owner = Option<usize>;

/// The crossings at the two ends of a piece of segment (when it ends at one): the one it starts
/// after, and the one it ends before.
type Ends = [Option<Crossing>; 2];

/// How [`ExactTracer::owner_at`] treats a point in a cell the lattice calls connected
/// ([`Side::Connected`]).
#[derive(Clone, Copy)]
enum Connected {
    /// No answer: the point takes its neighbours' owner.
    Defer,
    /// The side of the crossed triangle at an end of the point's piece, where that crossing is
    /// of the medium asked about and the cell knows on which side its inside lies; else no
    /// answer.
    Resolve(Ends),
    /// As `Resolve`, else the exact tree.
    ResolveOrExact(Ends),
    /// The exact tree.
    Exact,
}

/// The open-mesh lattices of an [`ExactTracer`], shared between tracers of the same meshes.
#[derive(Clone)]
pub(crate) struct OpenState {
    lattices: Arc<[Option<WindingLattice>]>,
    sample_spacing: f64,
    ambiguous: Option<(DVec3, DVec3)>,
}

impl OpenState {
    /// Per medium, its winding lattice when its mesh is open.
    pub(crate) fn lattices(&self) -> &[Option<WindingLattice>] {
        &self.lattices
    }
}

/// Computes per-channel lengths of segments against the meshes, with painter's order.
pub struct ExactTracer<'a> {
    meshes: &'a MeshTracer,
    channel_of_medium: &'a [Option<u32>],
    /// Where a mesh is open its winding number can pass 1/2 between two crossings (through a
    /// hole or a gap): a transition found between two samples of a piece is located by
    /// bisection down to this length.
    open_resolution: f64,
    /// Per medium, a lattice of its winding number when its mesh is open (the bake's grid):
    /// pieces through open meshes are sampled on it, the exact tree answers the rest.
    lattices: Arc<[Option<WindingLattice>]>,
    /// Spacing of the samples along a piece through open meshes: half the finest lattice cell.
    sample_spacing: f64,
    /// Bounds of every lattice's ambiguous cells ([`WindingLattice::ambiguous_bounds`]).
    ambiguous: Option<(DVec3, DVec3)>,
}

impl<'a> ExactTracer<'a> {
    /// How finely the bake's rule locates a transition inside a piece through an open mesh, in
    /// voxels ([`Self::with_open_resolution`]): the exact LUT, the light-space table (CPU and
    /// GPU tracers) and the reference all use it.
    pub const OPEN_RESOLUTION_VOXELS: f64 = 1.0 / 8.0;

    /// [`Self::OPEN_RESOLUTION_VOXELS`] on `grid`, world units.
    pub fn open_resolution_on(grid: &Grid) -> f64 {
        grid.voxel_size * Self::OPEN_RESOLUTION_VOXELS
    }

    /// A tracer over `meshes`; `channel_of_medium[m]` is medium m's channel (`None` for void).
    pub fn new(meshes: &'a MeshTracer, channel_of_medium: &'a [Option<u32>]) -> Self {
        Self {
            meshes,
            channel_of_medium,
            open_resolution: 0.0,
            lattices: Arc::from(Vec::new()),
            sample_spacing: f64::INFINITY,
            ambiguous: None,
        }
    }

    /// The bake's exact rule over `meshes` on `grid`, as the exact LUT, the light-space table
    /// and the reference trace: transitions inside open meshes located to an eighth of a voxel,
    /// and the open meshes' winding lattices on `grid` (none are built when every mesh is
    /// closed).
    pub fn bake_rule(
        meshes: &'a MeshTracer,
        channel_of_medium: &'a [Option<u32>],
        grid: &Grid,
    ) -> Self {
        let tracer = Self::new(meshes, channel_of_medium)
            .with_open_resolution(Self::open_resolution_on(grid));
        if meshes.has_open() {
            tracer.with_winding_lattices(grid)
        } else {
            tracer
        }
    }

    /// Samples every open mesh's winding number at the corners of `grid`'s voxels, so that each
    /// piece of segment through an open mesh can be sampled every half voxel, mostly by lookups
    /// (the bake and the reference; a few seconds for a large scan). Without lattices a piece
    /// takes the side of its midpoint.
    pub fn with_winding_lattices(mut self, grid: &Grid) -> Self {
        let origin = DVec3::from(grid.origin);
        self.lattices = (0..self.meshes.medium_count())
            .map(|m| {
                self.meshes
                    .open_lattice(m, origin, grid.voxel_size, grid.dims)
            })
            .collect::<Vec<_>>()
            .into();
        self.sample_spacing = self
            .lattices
            .iter()
            .flatten()
            .map(|l| l.step() / 2.0)
            .fold(f64::INFINITY, f64::min);
        self.ambiguous = self
            .lattices
            .iter()
            .flatten()
            .filter_map(WindingLattice::ambiguous_bounds)
            .reduce(|(lo, hi), (l, h)| (lo.min(l), hi.max(h)));
        self
    }

    /// The open meshes' lattices of [`Self::with_winding_lattices`], to hand to another tracer
    /// over the same meshes without sampling them again.
    pub(crate) fn open_state(&self) -> OpenState {
        OpenState {
            lattices: self.lattices.clone(),
            sample_spacing: self.sample_spacing,
            ambiguous: self.ambiguous,
        }
    }

    /// Uses lattices taken from another tracer over the same meshes ([`Self::open_state`]).
    pub(crate) fn with_open_state(mut self, state: &OpenState) -> Self {
        self.lattices = state.lattices.clone();
        self.sample_spacing = state.sample_spacing;
        self.ambiguous = state.ambiguous;
        self
    }

    /// Sets how finely transitions inside pieces through open meshes are located (the bake and
    /// the reference use an eighth of a voxel); 0, the default, puts them halfway between the
    /// two samples that differ.
    pub fn with_open_resolution(mut self, length: f64) -> Self {
        self.open_resolution = length.max(0.0);
        self
    }

    /// Adds to `lengths[c]` the length of `a -> b` inside the medium of channel `c`.
    ///
    /// The whole line through `a` and `b` is intersected with every mesh from outside the scene,
    /// so inside/outside of each closed mesh along the segment follows from the crossings
    /// before each point (their signed count, or their parity for a mesh with flipped
    /// triangles; `inside`), and of each open mesh from its generalized winding number
    /// along the piece (`Self::add_open_piece`); each piece between crossings belongs to the
    /// last medium containing it.
    pub fn lengths(&self, a: DVec3, b: DVec3, lengths: &mut [f64], scratch: &mut Scratch) {
        self.lengths_between(a, b, [None, None], lengths, scratch);
    }

    /// [`Self::lengths`] between two points whose owners are known (`end_owners`, `None` where
    /// not): the LUT's endpoints, each just on the solid side of an exterior triangle, owned by
    /// the medium there ([`crate::bake::Bake::surface_medium`]). A piece that reaches such an
    /// end without a crossing is connected to it, so where the lattices cannot decide the piece
    /// (every sample in a cell holding surface) it takes that end's owner instead of asking the
    /// exact tree: most short chords along a scan's surface (docs/DECISIONS.md).
    pub fn lengths_between(
        &self,
        a: DVec3,
        b: DVec3,
        end_owners: [Option<Owner>; 2],
        lengths: &mut [f64],
        scratch: &mut Scratch,
    ) {
        let len = a.distance(b);
        if len == 0.0 {
            return;
        }
        let dir = (b - a) / len;
        scratch.hits.clear();
        // Closed media count their crossings from outside the scene; open ones need only the
        // crossings on the segment.
        let from = if self.meshes.all_open() {
            0.0
        } else {
            f64::NEG_INFINITY
        };
        self.meshes.crossings(a, dir, from, len, &mut scratch.hits);
        scratch.hits.sort_by(|x, y| x.t.total_cmp(&y.t));
        scratch.counts.clear();
        scratch.counts.resize(self.meshes.medium_count(), 0);
        let mut t = 0.0f64;
        let hits = std::mem::take(&mut scratch.hits);
        let mut before: Option<Crossing> = None;
        for hit in &hits {
            if hit.t > t {
                let end = hit.t.min(len);
                let ends = [
                    before.filter(|c| c.t == t),
                    Some(*hit).filter(|c| c.t == end),
                ];
                let owner = reached_owner(end_owners, ends, (t == 0.0, end == len));
                self.add_piece((a, dir), (t, end), (ends, owner), lengths, scratch);
                t = end;
            }
            self.meshes.step(hit, &mut scratch.counts);
            before = Some(*hit);
        }
        scratch.hits = hits;
        if len > t {
            let ends = [before.filter(|c| c.t == t), None];
            let owner = reached_owner(end_owners, ends, (t == 0.0, true));
            self.add_piece((a, dir), (t, len), (ends, owner), lengths, scratch);
        }
    }

    /// Credits the piece `t0..t1` of the line `a + t dir` to the channel of the last medium
    /// containing it: by the crossing counts (`scratch.counts`) for closed meshes, the winding
    /// number along the piece for open ones (see [`Self::add_open_piece`] and
    /// docs/DECISIONS.md). `ends` are the crossings it lies between, and the owner of the
    /// segment's end it reaches without a crossing, if known.
    fn add_piece(
        &self,
        line: (DVec3, DVec3),
        (t0, t1): (f64, f64),
        ends: (Ends, Option<Owner>),
        lengths: &mut [f64],
        scratch: &mut Scratch,
    ) {
        if !self.meshes.has_open() {
            let owner = scratch.counts.iter().rposition(|c| counted_inside(*c));
            self.credit(owner, t1 - t0, lengths);
        } else if self.sample_spacing.is_finite() {
            self.add_open_piece(line, (t0, t1), ends, lengths, scratch);
        } else {
            let mid = line.0 + line.1 * (0.5 * (t0 + t1));
            let owner = self
                .owner_at(&scratch.counts, mid, Connected::Exact)
                .flatten();
            self.credit(owner, t1 - t0, lengths);
        }
    }

    /// The last medium containing `p`: closed media by their crossing `counts`, open ones by
    /// their lattice ([`Side`]); where a lattice says [`Side::Ask`] the exact tree answers, and
    /// where it says [`Side::Connected`] as `connected` says (`None`: the point takes its
    /// neighbours' owner).
    fn owner_at(&self, counts: &[i32], p: DVec3, connected: Connected) -> Option<Owner> {
        for m in (0..counts.len()).rev() {
            let contains = if self.meshes.is_open(m) {
                let lattice = self.lattices.get(m).and_then(Option::as_ref);
                let exact = || self.meshes.open_contains(m, p).unwrap_or(false);
                match (lattice.map_or(Side::Ask, |l| l.side(p)), connected) {
                    (Side::Known(v), _) => v,
                    (Side::Connected(_), Connected::Defer) => return None,
                    (Side::Connected(sign), Connected::Resolve(ends)) => {
                        side_of_crossing(m, sign, ends)?
                    }
                    (Side::Connected(sign), Connected::ResolveOrExact(ends)) => {
                        side_of_crossing(m, sign, ends).unwrap_or_else(exact)
                    }
                    (Side::Connected(_), Connected::Exact) | (Side::Ask, _) => exact(),
                }
            } else {
                counted_inside(counts[m])
            };
            if contains {
                return Some(Some(m));
            }
        }
        Some(None)
    }

    /// [`Self::add_piece`] for a scene with open meshes and lattices. Between two crossings the
    /// winding number is smooth, but it can pass 1/2 (a chord through a hole's mouth, or through
    /// the shallow region behind a large hole), so the part of the piece within the bounds of
    /// the lattices' ambiguous cells is sampled every `sample_spacing` (elsewhere a lattice
    /// cell is clearly inside, clearly outside, or connected to its neighbours), each sample
    /// decided by [`Self::owner_at`] without forcing the exact tree. Samples in cells the
    /// lattice calls connected take the owner of the nearest decided sample before them (after
    /// them at the start), and so do the parts of the piece outside those bounds; a piece with
    /// no decided sample takes its midpoint's owner (in a connected cell: the side of the
    /// triangle crossed at an end of the piece, else the owner of the segment's end it reaches,
    /// `reached`, else the exact tree). Each change of owner between two samples is located by
    /// bisection down to `open_resolution`.
    fn add_open_piece(
        &self,
        (a, dir): (DVec3, DVec3),
        (t0, t1): (f64, f64),
        (ends, reached): (Ends, Option<Owner>),
        lengths: &mut [f64],
        scratch: &mut Scratch,
    ) {
        let len = t1 - t0;
        let counts = &scratch.counts;
        // Only where a lattice is ambiguous can the owner change: sample the part of the piece
        // in their bounds.
        let (c0, c1) = self
            .ambiguous
            .and_then(|bounds| clip(a, dir, (t0, t1), bounds))
            .unwrap_or((t0, t0));
        let n = ((c1 - c0) / self.sample_spacing).ceil() as usize;
        let at = |k: f64| c0 + (k + 0.5) / n as f64 * (c1 - c0);
        scratch.samples.clear();
        scratch.samples.extend(
            (0..n).map(|k| self.owner_at(counts, a + dir * at(k as f64), Connected::Defer)),
        );
        let Some(first) = scratch.samples.iter().flatten().next().copied() else {
            // The owner of the segment's end the piece reaches comes first: the side of a
            // crossing tells only where its triangle separates inside from outside, not where
            // pieces of an open mesh cut into each other (`w` from 2 to 1 across it).
            let mid = a + dir * (t0 + 0.5 * len);
            let owner = reached
                .or_else(|| self.owner_at(counts, mid, Connected::Resolve(ends)))
                .unwrap_or_else(|| {
                    self.owner_at(counts, mid, Connected::ResolveOrExact(ends))
                        .flatten()
                });
            self.credit(owner, len, lengths);
            return;
        };
        let mut current = first;
        let mut start = t0;
        // The last decided sample index (for bisection between decided samples).
        let mut last_decided: Option<usize> = None;
        for k in 0..n {
            let Some(owner) = scratch.samples[k] else {
                continue;
            };
            if owner != current {
                // The change lies between the last decided sample (or the start of the sampled
                // part) and this one.
                let lo = last_decided.map_or(c0, |j| at(j as f64));
                let change = self.locate_change((a, dir), counts, (lo, at(k as f64)), current);
                self.credit(current, change - start, lengths);
                start = change;
                current = owner;
            }
            last_decided = Some(k);
        }
        self.credit(current, t1 - start, lengths);
    }

    /// Where, between `lo` (owned by `owner`) and `hi` (not), the owner changes: bisection with
    /// [`Self::owner_at`] down to `open_resolution`; a midpoint in a connected cell ends it.
    fn locate_change(
        &self,
        (a, dir): (DVec3, DVec3),
        counts: &[i32],
        (mut lo, mut hi): (f64, f64),
        owner: Owner,
    ) -> f64 {
        while hi - lo > self.open_resolution && self.open_resolution > 0.0 {
            let mid = 0.5 * (lo + hi);
            match self.owner_at(counts, a + dir * mid, Connected::Defer) {
                Some(o) if o == owner => lo = mid,
                Some(_) => hi = mid,
                None => break,
            }
        }
        0.5 * (lo + hi)
    }

    /// Adds `piece` to the channel of medium `owner`, if it has one.
    fn credit(&self, owner: Owner, piece: f64, lengths: &mut [f64]) {
        if let Some(m) = owner {
            if let Some(c) = self.channel_of_medium[m] {
                lengths[c as usize] += piece;
            }
        }
    }
}

/// The owner of the segment's end that a piece reaches without a crossing (`at_ends`: whether it
/// starts at the segment's start and ends at its end; `ends`: the crossings it lies between),
/// from the known `end_owners`; `None` where it reaches none, its owner is not known, or it
/// reaches both and they disagree.
fn reached_owner(
    end_owners: [Option<Owner>; 2],
    ends: Ends,
    at_ends: (bool, bool),
) -> Option<Owner> {
    let start = end_owners[0].filter(|_| at_ends.0 && ends[0].is_none());
    let end = end_owners[1].filter(|_| at_ends.1 && ends[1].is_none());
    match (start, end) {
        (Some(s), Some(e)) => (s == e).then_some(s),
        (s, e) => s.or(e),
    }
}

/// Whether a piece in a connected cell whose inside corners have the sign `sign` is inside
/// medium `m`, by the side of the triangle crossed at one of its `ends` (a crossing of `m`):
/// `w` is 1 behind an outward-wound surface (`sign` 1) and -1 in front of an inward-wound one
/// (`sign` -1). `None` when neither end is a crossing of `m` or the sign is unknown.
fn side_of_crossing(m: usize, sign: i8, ends: Ends) -> Option<bool> {
    if sign == 0 {
        return None;
    }
    let [before, after] = ends;
    // A crossing with winding +1 runs from behind its triangle to the front.
    let in_front = match (before, after) {
        (Some(c), _) if c.medium as usize == m => c.winding > 0,
        (_, Some(c)) if c.medium as usize == m => c.winding < 0,
        _ => return None,
    };
    Some(in_front == (sign < 0))
}

/// The part of `t0..t1` of the line `a + t dir` inside the box `(lo, hi)`, if any.
fn clip(
    a: DVec3,
    dir: DVec3,
    (t0, t1): (f64, f64),
    (lo, hi): (DVec3, DVec3),
) -> Option<(f64, f64)> {
    let (mut near, mut far) = (t0, t1);
    for k in 0..3 {
        if dir[k] == 0.0 {
            if a[k] < lo[k] || a[k] > hi[k] {
                return None;
            }
            continue;
        }
        let (u, v) = ((lo[k] - a[k]) / dir[k], (hi[k] - a[k]) / dir[k]);
        near = near.max(u.min(v));
        far = far.min(u.max(v));
    }
    (near < far).then_some((near, far))
}

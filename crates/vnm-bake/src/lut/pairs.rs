//! Exact lengths of any list of surface-voxel pairs, by the full LUT's rule: the segment between
//! the two endpoints (each nudged a ten-thousandth of a voxel inwards) against the meshes,
//! quantized as 16-bit LUT entries. A `--lut light` bake's renderer builds its light-space table
//! with it; the full LUT's exact method computes every pair the same way.

use glam::DVec3;
use rayon::prelude::*;

use super::exact::{ExactTracer, OpenState, Scratch};
use super::quantize::quantize_lengths;
use crate::bake::Bake;
use crate::error::Result;
use crate::grid::Grid;
use crate::table::LutFormat;
use crate::trace::{Hit, MeshTracer};
use crate::winding::WindingLattice;

/// The endpoints moved `grid.voxel_size * 1e-4` against their outward normals: a segment between
/// two points of one flat face then runs inside the medium instead of along its boundary, where
/// inside and outside are a tie.
pub(crate) fn inner_points(grid: &Grid, points: &[DVec3], normals: &[DVec3]) -> Vec<DVec3> {
    let nudge = grid.voxel_size * 1e-4;
    points
        .iter()
        .zip(normals)
        .map(|(p, n)| *p - *n * nudge)
        .collect()
}

/// The exact tracer the LUT uses over `meshes`: [`ExactTracer::bake_rule`], or without the
/// winding lattices unless `lattices` (the `dda` LUT, which traces no open pieces).
pub(crate) fn lut_tracer<'a>(
    meshes: &'a MeshTracer,
    channel_of_medium: &'a [Option<u32>],
    grid: &Grid,
    lattices: bool,
) -> ExactTracer<'a> {
    if lattices {
        ExactTracer::bake_rule(meshes, channel_of_medium, grid)
    } else {
        ExactTracer::new(meshes, channel_of_medium)
            .with_open_resolution(ExactTracer::open_resolution_on(grid))
    }
}

/// Traces chosen pairs of a bake's surface voxels against its meshes (the CPU pair tracer).
///
/// Built once per bake (the BVH and, for open meshes, the winding lattices take a few seconds
/// for a large scan), then [`PairTracer::trace`] runs on rayon's pool.
pub struct PairTracer {
    meshes: MeshTracer,
    channel_of_medium: Vec<Option<u32>>,
    open: OpenState,
    open_resolution: f64,
    points: Vec<DVec3>,
    inner: Vec<DVec3>,
    /// The medium on the solid side of each surface point: the owner of its inner point.
    media: Vec<u32>,
    scale: f64,
    channels: usize,
}

impl PairTracer {
    /// A tracer over `bake`'s meshes and surface points; entries use the bake's LUT scale.
    pub fn new(bake: &Bake) -> Result<Self> {
        let meshes = MeshTracer::from_bake(bake)?;
        let channel_of_medium = bake.channel_of_medium();
        let open = lut_tracer(&meshes, &channel_of_medium, &bake.grid, true).open_state();
        let points: Vec<DVec3> = (0..bake.surface_points.len())
            .map(|i| bake.surface_point(i))
            .collect();
        let normals: Vec<DVec3> = bake
            .surface_normals
            .iter()
            .map(|n| glam::Vec3::from(*n).as_dvec3())
            .collect();
        let inner = inner_points(&bake.grid, &points, &normals);
        Ok(Self {
            meshes,
            channels: channel_of_medium.iter().flatten().count(),
            channel_of_medium,
            open,
            open_resolution: ExactTracer::open_resolution_on(&bake.grid),
            points,
            inner,
            media: bake.surface_medium.clone(),
            scale: bake.lut.scale as f64,
        })
    }

    /// The meshes it traces (built from the bake, exterior surface included).
    pub fn meshes(&self) -> &MeshTracer {
        &self.meshes
    }

    /// Channels per pair.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Per medium, the winding lattice this tracer decides its open mesh by (`None` for a
    /// closed mesh; empty when no mesh is open): what another tracer of the same rule (the
    /// GPU's) must read.
    pub fn winding_lattices(&self) -> &[Option<WindingLattice>] {
        self.open.lattices()
    }

    /// Number of surface voxels.
    pub fn surface_count(&self) -> usize {
        self.points.len()
    }

    /// World length of one entry step.
    pub fn scale(&self) -> f32 {
        self.scale as f32
    }

    /// The segment the LUT traces for pair (i, j): from the lower id's nudged endpoint to the
    /// higher's (what another tracer of the same rule, e.g. on the GPU, should trace).
    pub fn segment(&self, i: u32, j: u32) -> (DVec3, DVec3) {
        let (a, b) = (i.min(j) as usize, i.max(j) as usize);
        (self.inner[a], self.inner[b])
    }

    /// Quantizes the per-channel `lengths` of pair (i, j)'s segment into `out` as
    /// [`Self::trace`] does (within one step of each length, never summing past the segment).
    pub fn quantize(&self, i: u32, j: u32, lengths: &[f64], out: &mut [u16]) {
        let segment = self.points[i as usize].distance(self.points[j as usize]);
        quantize_lengths(lengths, segment, self.scale, LutFormat::U16, out);
    }

    /// The exact tracer of the bake's rule over these meshes (the LUT's).
    fn exact(&self) -> ExactTracer<'_> {
        ExactTracer::new(&self.meshes, &self.channel_of_medium)
            .with_open_resolution(self.open_resolution)
            .with_open_state(&self.open)
    }

    /// The nearest crossing of the exterior surface along `origin + t dir` (`dir` unit, `t > 0`;
    /// [`MeshTracer::first_hit`]).
    pub fn first_hit(&self, origin: DVec3, dir: DVec3) -> Option<Hit> {
        self.meshes.first_hit(origin, dir)
    }

    /// The per-channel lengths of each of `segments` by the bake's exact rule (the LUT's),
    /// `channels` per segment in order, written to `out` (`segments.len() * channels` long).
    pub fn segment_lengths(&self, segments: &[[DVec3; 2]], out: &mut [f64]) {
        let c = self.channels.max(1);
        let tracer = self.exact();
        out.par_chunks_mut(c * 256)
            .zip(segments.par_chunks(256))
            .for_each_init(Scratch::default, |scratch, (cells, segments)| {
                for (cell, [a, b]) in cells.chunks_mut(c).zip(segments) {
                    cell.iter_mut().for_each(|l| *l = 0.0);
                    tracer.lengths(*a, *b, cell, scratch);
                }
            });
    }

    /// The 16-bit entries of `pairs` (surface ids below [`Self::surface_count`]), `channels`
    /// per pair in pair order, written to `out` (`pairs.len() * channels` long). Equal ids give
    /// zeros.
    pub fn trace(&self, pairs: &[[u32; 2]], out: &mut [u16]) {
        let c = self.channels.max(1);
        let tracer = self.exact();
        out.par_chunks_mut(c * 256)
            .zip(pairs.par_chunks(256))
            .for_each_init(
                || (vec![0.0f64; self.channels], Scratch::default()),
                |(lengths, scratch), (cells, pairs)| {
                    for (cell, [i, j]) in cells.chunks_mut(c).zip(pairs) {
                        let (i, j) = (*i as usize, *j as usize);
                        lengths.iter_mut().for_each(|l| *l = 0.0);
                        if i != j {
                            // The LUT's orientation: from the lower id to the higher.
                            let (a, b) = (i.min(j), i.max(j));
                            tracer.lengths_between(
                                self.inner[a],
                                self.inner[b],
                                [a, b].map(|k| Some(Some(self.media[k] as usize))),
                                lengths,
                                scratch,
                            );
                        }
                        let segment = self.points[i].distance(self.points[j]);
                        quantize_lengths(lengths, segment, self.scale, LutFormat::U16, cell);
                    }
                },
            );
    }
}

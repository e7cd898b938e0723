//! The CPU half of the GPU mesh tracer (shaders/mesh_trace.wgsl): a BVH over the triangles of
//! every medium of a bake, built with the `bvh` crate (SAH, one triangle per leaf, on rayon)
//! and flattened depth first into [`GpuBvhNode`]s, which the shader walks without a stack; the
//! triangles in the bake's order with their medium ([`GpuTraceTriangle`]); and per medium the
//! inside rule and channel ([`TraceUniforms`]), taken from the CPU tracer
//! ([`vnm_bake::MeshTracer`]) so both resolve media by the same rule.
//!
//! Buffer layouts (std430, the generated structs of [`crate::model::gpu_data`]):
//! - `trace_nodes: array<BvhNode>`, 32 bytes a node, `3 T - 2` nodes for `T` triangles (each
//!   subtree, a leaf too, behind a node with its box);
//! - `trace_triangles: array<TraceTriangle>`, 48 bytes a triangle.
//!
//! Each must fit one storage binding (`max_storage_buffer_binding_size`, 128 MiB on the
//! adapters measured: about 4 M triangles); [`MeshBvh::check_limits`] says so before upload.
//!
//! Open meshes are decided by the CPU's winding lattices ([`vnm_bake::winding::WindingLattice`],
//! all on the bake's grid), uploaded as [`OpenLattices`]:
//! - `trace_lattice: texture_3d<u32>` (`Rg32Uint`), one slab of `cells + 1` corners along each
//!   axis per open medium, stacked along z (slab `GpuTraceMedium::lattice`): texel `(x, y, z)`
//!   holds `w` at that corner (f32 bits) and the state of the cell whose first corner it is
//!   (`LATTICE_*` in [`crate::model::gpu_data`]; 0 past the last cell);
//! - `trace_fine: array<u32>`: [`LATTICE_FINE_WORDS`] words per split cell (its `5³` corner
//!   values, then its `4³` states a byte each), the slots of every lattice in slab order.
//!
//! A texture has no 128 MiB binding cap (only `max_texture_dimension_3d` per side); the fine
//! cells must fit one storage binding. Past either, [`MeshBvh::unsupported`] says so and the
//! callers use the CPU.

use bvh::aabb::{Aabb, Bounded};
use bvh::bounding_hierarchy::BHShape;
use bvh::bvh::Bvh;
use glam::Vec3;
use nalgebra::Point3;

use vnm_bake::winding::{Cell, WindingLattice, FINE};

use crate::error::{Amount, Remedy, RenderError, Result};
use crate::model::gpu_data::{
    GpuBvhNode, GpuTraceMedium, GpuTraceTriangle, TraceUniforms, LATTICE_ASK, LATTICE_CONNECTED,
    LATTICE_FINE, LATTICE_FINE_WORDS, LATTICE_INSIDE, LATTICE_OUTSIDE, LATTICE_SMOOTH,
    MAX_TRACE_MEDIA, TRACE_LEAF, TRACE_TOLERANCE,
};
use crate::model::limits::SENTINEL;

// mesh_trace_open.wgsl splits a cell into 4³ finer cells of 5³ corners.
const _: () = assert!(FINE == 4 && LATTICE_FINE_WORDS as usize == 125 + 64 / 4);

/// One triangle's box, as a leaf of the `bvh` crate's builder.
struct Leaf {
    aabb: Aabb<f32, 3>,
    node_index: usize,
}

impl Bounded<f32, 3> for Leaf {
    fn aabb(&self) -> Aabb<f32, 3> {
        self.aabb
    }
}

impl BHShape<f32, 3> for Leaf {
    fn set_bh_node_index(&mut self, index: usize) {
        self.node_index = index;
    }
    fn bh_node_index(&self) -> usize {
        self.node_index
    }
}

/// The GPU mesh tracer's scene, built on the CPU.
#[derive(Clone, Debug)]
pub struct MeshBvh {
    /// The flattened BVH (empty when the bake has no triangles).
    pub nodes: Vec<GpuBvhNode>,
    /// Every triangle, in the bake's order.
    pub triangles: Vec<GpuTraceTriangle>,
    /// Node count, media (inside rule and channel), channel count and box padding.
    pub uniforms: TraceUniforms,
    /// The open meshes' winding lattices (empty when every mesh is closed).
    pub lattices: OpenLattices,
    /// Why the GPU tracer cannot resolve this scene exactly (too many media), if it cannot:
    /// then its callers use [`vnm_bake::ExactTracer`]. [`crate::trace::gpu_tracer::GpuPairTracer::from_bvh`] adds
    /// lattices past the device's limits.
    pub unsupported: Option<String>,
}

/// The open meshes' winding lattices as the GPU reads them (layouts in the module doc).
#[derive(Clone, Debug, Default)]
pub struct OpenLattices {
    /// Texels of `trace_lattice`, x fastest: `[w bits, cell state]`.
    pub texels: Vec<[u32; 2]>,
    /// Extent of `trace_lattice` (`[0, 0, 0]` without open meshes).
    pub size: [u32; 3],
    /// Words of `trace_fine`.
    pub fine: Vec<u32>,
}

impl OpenLattices {
    /// Packs `lattices` (those of the open media, in slab order; all of one grid).
    fn pack(lattices: &[&WindingLattice]) -> Self {
        let Some(first) = lattices.first() else {
            return Self::default();
        };
        let [cx, cy, cz] = first.corner_dims();
        let mut texels = Vec::with_capacity(cx * cy * cz * lattices.len());
        let mut fine = Vec::new();
        for lattice in lattices {
            let base = fine.len() as u32 / LATTICE_FINE_WORDS;
            let (values, cells) = (lattice.corner_values(), lattice.cell_states());
            for (i, w) in values.iter().enumerate() {
                let (x, y, z) = (i % cx, (i / cx) % cy, i / (cx * cy));
                let state = if x + 1 < cx && y + 1 < cy && z + 1 < cz {
                    cell_code(cells[x + (cx - 1) * (y + (cy - 1) * z)], base)
                } else {
                    0
                };
                texels.push([w.to_bits(), state]);
            }
            for (values, cells) in lattice.fine_cells() {
                fine.extend(values.iter().map(|w| w.to_bits()));
                fine.extend(cells.chunks(4).map(|four| {
                    four.iter()
                        .enumerate()
                        .map(|(k, c)| cell_code(*c, 0) << (8 * k))
                        .sum::<u32>()
                }));
            }
        }
        Self {
            texels,
            size: [cx as u32, cy as u32, (cz * lattices.len()) as u32],
            fine,
        }
    }

    /// Bytes of the texture and of the fine cells.
    pub fn bytes(&self) -> (u64, u64) {
        (
            std::mem::size_of_val(self.texels.as_slice()) as u64,
            std::mem::size_of_val(self.fine.as_slice()) as u64,
        )
    }

    /// Why these lattices cannot be bound on a device of `limits`, if they cannot.
    pub fn exceeds(&self, limits: &wgpu::Limits) -> Option<String> {
        let side = limits.max_texture_dimension_3d;
        if let Some(big) = self.size.iter().find(|s| **s > side) {
            return Some(format!(
                "the open meshes' winding lattices need a 3D texture of {big} texels a side, over                  this device's {side}; a lower bake resolution makes them smaller"
            ));
        }
        let cap = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let (_, fine) = self.bytes();
        (fine > cap).then(|| {
            format!(
                "the open meshes' split lattice cells take {} MiB, more than one storage binding                  ({} MiB); a lower bake resolution makes them smaller",
                fine >> 20,
                cap >> 20
            )
        })
    }
}

/// The `LATTICE_*` code of a cell state; split cells' slots count from `fine_base`.
fn cell_code(cell: Cell, fine_base: u32) -> u32 {
    match cell {
        Cell::Outside => LATTICE_OUTSIDE,
        Cell::Inside => LATTICE_INSIDE,
        Cell::Smooth => LATTICE_SMOOTH,
        Cell::Ask => LATTICE_ASK,
        Cell::Connected(sign) => (LATTICE_CONNECTED as i32 + 1 + i32::from(sign.signum())) as u32,
        Cell::Fine(slot) => LATTICE_FINE + fine_base + slot,
    }
}

impl MeshBvh {
    /// The BVH, triangles and media of `bake`, with the open meshes' winding lattices sampled
    /// on the bake's grid (as [`vnm_bake::ExactTracer::with_winding_lattices`] does; a few
    /// seconds for a large scan). Fails on a bake whose mesh is inconsistent (a vertex index out
    /// of range, a non-finite position, a medium index past the media).
    pub fn build(bake: &vnm_bake::Bake) -> Result<Self> {
        Self::build_with(bake, None)
    }

    /// [`Self::build`] with the media's inside rules and the lattices a CPU tracer of the same
    /// bake already holds ([`vnm_bake::PairTracer::meshes`] and
    /// [`vnm_bake::PairTracer::winding_lattices`]: per medium, `Some` exactly for the open
    /// ones), so both decide by the same lattices without building them twice.
    pub fn with_pair_tracer(bake: &vnm_bake::Bake, tracer: &vnm_bake::PairTracer) -> Result<Self> {
        Self::build_with(bake, Some((tracer.meshes(), tracer.winding_lattices())))
    }

    fn build_with(
        bake: &vnm_bake::Bake,
        given: Option<(&vnm_bake::MeshTracer, &[Option<WindingLattice>])>,
    ) -> Result<Self> {
        let mesh = &bake.mesh;
        let invalid = |what: String| RenderError::InvalidBake(format!("mesh: {what}"));
        if mesh.triangle_medium.len() != mesh.triangles.len() {
            return Err(invalid(format!(
                "{} triangles but {} triangle media",
                mesh.triangles.len(),
                mesh.triangle_medium.len()
            )));
        }
        if mesh.triangles.len() >= TRACE_LEAF as usize {
            return Err(RenderError::too_large(
                "the GPU tracer's triangle index",
                Amount::Count(mesh.triangles.len() as u64, "triangles"),
                Amount::Count(u64::from(TRACE_LEAF), "triangles"),
                &[Remedy::SimplerMeshes],
            ));
        }
        let medium_count = bake.media.len();
        let mut triangles = Vec::with_capacity(mesh.triangles.len());
        let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for (k, (t, m)) in mesh.triangles.iter().zip(&mesh.triangle_medium).enumerate() {
            let mut v = [Vec3::ZERO; 3];
            for (slot, &i) in v.iter_mut().zip(t) {
                let p = mesh.positions.get(i as usize).ok_or_else(|| {
                    invalid(format!(
                        "triangle {k} uses vertex {i} of {}",
                        mesh.positions.len()
                    ))
                })?;
                *slot = Vec3::from(*p);
                if !slot.is_finite() {
                    return Err(invalid(format!("vertex {i} is not finite")));
                }
            }
            if *m as usize >= medium_count {
                return Err(invalid(format!(
                    "triangle {k} has medium {m} of {medium_count}"
                )));
            }
            lo = lo.min(v[0].min(v[1]).min(v[2]));
            hi = hi.max(v[0].max(v[1]).max(v[2]));
            triangles.push(GpuTraceTriangle {
                v0: v[0],
                medium: *m,
                v1: v[1],
                _pad0: 0,
                v2: v[2],
                _pad1: 0,
            });
        }
        let nodes = flatten(&triangles);
        let extent = if triangles.is_empty() {
            1.0
        } else {
            (hi - lo)
                .max_element()
                .max(lo.abs().max(hi.abs()).max_element())
        };

        let own;
        let (tracer, given) = match given {
            Some((tracer, lattices)) => (tracer, Some(lattices)),
            None => {
                own = vnm_bake::MeshTracer::from_bake(bake)
                    .map_err(|e| RenderError::InvalidBake(e.to_string()))?;
                (&own, None)
            }
        };
        let channel_of_medium = bake.channel_of_medium();
        let unsupported = (medium_count > MAX_TRACE_MEDIA).then(|| {
            format!("{medium_count} media (the GPU tracer resolves at most {MAX_TRACE_MEDIA})")
        });
        let grid = &bake.grid;
        let built: Vec<Option<WindingLattice>>;
        let given_or_built: &[Option<WindingLattice>] = match given {
            Some(given) => given,
            None => {
                let origin = glam::DVec3::from(grid.origin);
                built = (0..medium_count)
                    .map(|m| tracer.open_lattice(m, origin, grid.voxel_size, grid.dims))
                    .collect();
                &built
            }
        };
        // Per medium (a tracer without open meshes may hold none at all).
        let lattices: Vec<Option<&WindingLattice>> = (0..medium_count)
            .map(|m| given_or_built.get(m).and_then(Option::as_ref))
            .collect();
        if given_or_built.len() > medium_count
            || (0..medium_count).any(|m| lattices[m].is_some() != tracer.is_open(m))
        {
            return Err(RenderError::InvalidSettings(
                "the winding lattices given do not match the bake's open meshes".into(),
            ));
        }
        let open: Vec<&WindingLattice> = lattices.iter().flatten().copied().collect();
        let ambiguous = open
            .iter()
            .filter_map(|l| l.ambiguous_bounds())
            .reduce(|(lo, hi), (l, h)| (lo.min(l), hi.max(h)));
        let dims = glam::DVec3::from(grid.dims.map(f64::from));
        let (lattice_origin, lattice_step, lattice_cells) =
            open.first()
                .map_or((Vec3::ZERO, 1.0, glam::UVec3::ZERO), |l| {
                    let [x, y, z] = l.corner_dims().map(|d| d as u32 - 1);
                    (
                        l.origin().as_vec3(),
                        l.step() as f32,
                        glam::UVec3::new(x, y, z),
                    )
                });
        if open.iter().any(|l| {
            l.origin() != open[0].origin()
                || l.step() != open[0].step()
                || l.corner_dims() != open[0].corner_dims()
        }) {
            return Err(RenderError::InvalidSettings(
                "the open meshes' winding lattices are not on one grid".into(),
            ));
        }
        let mut uniforms = TraceUniforms {
            node_count: nodes.len() as u32,
            medium_count: medium_count.min(MAX_TRACE_MEDIA) as u32,
            channel_count: bake.channel_count().min(MAX_TRACE_MEDIA) as u32,
            // Far above f32 rounding of the box tests (~1e-7 of the scene's size).
            box_pad: extent * 1e-5,
            tolerance: (TRACE_TOLERANCE * grid.voxel_size * dims.length()) as f32,
            open: u32::from(!open.is_empty()),
            // The CPU pair tracer's (`ExactTracer::bake_rule`), and half a lattice cell.
            open_resolution: vnm_bake::ExactTracer::open_resolution_on(grid) as f32,
            sample_spacing: lattice_step / 2.0,
            lattice_origin,
            lattice_step,
            lattice_cells,
            has_ambiguous: u32::from(ambiguous.is_some()),
            ambiguous_lo: ambiguous.map_or(Vec3::ZERO, |b| b.0.as_vec3()),
            _pad0: 0,
            ambiguous_hi: ambiguous.map_or(Vec3::ZERO, |b| b.1.as_vec3()),
            _pad1: 0,
            media: [GpuTraceMedium {
                parity: 0,
                channel: SENTINEL,
                lattice: SENTINEL,
                _pad1: 0,
            }; MAX_TRACE_MEDIA],
        };
        let mut slab = 0;
        for (m, slot) in uniforms.media.iter_mut().enumerate().take(medium_count) {
            slot.parity = u32::from(tracer.is_parity(m));
            slot.channel = channel_of_medium[m].unwrap_or(SENTINEL);
            if lattices[m].is_some() {
                slot.lattice = slab;
                slab += 1;
            }
        }
        Ok(Self {
            nodes,
            triangles,
            uniforms,
            lattices: OpenLattices::pack(&open),
            unsupported,
        })
    }

    /// Bytes of the node and triangle buffers.
    pub fn bytes(&self) -> (u64, u64) {
        (
            std::mem::size_of_val(self.nodes.as_slice()) as u64,
            std::mem::size_of_val(self.triangles.as_slice()) as u64,
        )
    }

    /// Whether some medium is open (decided by its winding lattice).
    pub fn has_open(&self) -> bool {
        self.uniforms.open != 0
    }

    /// Fails when a buffer exceeds what one storage binding of `limits` may hold.
    pub fn check_limits(&self, limits: &wgpu::Limits) -> Result<()> {
        let cap = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let (nodes, triangles) = self.bytes();
        for (what, bytes) in [("BVH nodes", nodes), ("triangles", triangles)] {
            if bytes > cap {
                return Err(RenderError::too_large(
                    format!("the mesh tracer's {what}"),
                    Amount::Bytes(bytes),
                    Amount::Bytes(cap),
                    &[Remedy::SimplerMeshes],
                ));
            }
        }
        Ok(())
    }
}

/// The `bvh` crate's BVH over `triangles`, flattened into depth-first nodes with skip links.
fn flatten(triangles: &[GpuTraceTriangle]) -> Vec<GpuBvhNode> {
    if triangles.is_empty() {
        return Vec::new();
    }
    let point = |v: Vec3| Point3::new(v.x, v.y, v.z);
    let mut leaves: Vec<Leaf> = triangles
        .iter()
        .map(|t| Leaf {
            aabb: Aabb::with_bounds(
                point(t.v0.min(t.v1).min(t.v2)),
                point(t.v0.max(t.v1).max(t.v2)),
            ),
            node_index: 0,
        })
        .collect();
    let bvh = Bvh::build_with_executor(&mut leaves, bvh::bvh::rayon_executor);
    bvh.flatten_custom(&|aabb: &Aabb<f32, 3>, entry, exit, shape| {
        if entry == u32::MAX {
            GpuBvhNode {
                lo: Vec3::ZERO,
                entry: TRACE_LEAF | shape,
                hi: Vec3::ZERO,
                exit,
            }
        } else {
            GpuBvhNode {
                lo: Vec3::new(aabb.min.x, aabb.min.y, aabb.min.z),
                entry,
                hi: Vec3::new(aabb.max.x, aabb.max.y, aabb.max.z),
                exit,
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Walks the flattened nodes as the shader does, with boxes that contain everything: every
    /// triangle is reached exactly once and the walk ends.
    #[test]
    fn flattened_walk_reaches_every_triangle_once() {
        let triangles: Vec<GpuTraceTriangle> = (0..37)
            .map(|k| {
                let o = Vec3::new(k as f32 * 0.7 % 3.0, (k * 5 % 11) as f32, k as f32);
                GpuTraceTriangle {
                    v0: o,
                    medium: 0,
                    v1: o + Vec3::X,
                    _pad0: 0,
                    v2: o + Vec3::Y,
                    _pad1: 0,
                }
            })
            .collect();
        let nodes = flatten(&triangles);
        // Every subtree, leaves included, has a node with its box before it.
        assert_eq!(nodes.len(), 3 * triangles.len() - 2);
        let mut seen = vec![0; triangles.len()];
        let mut i = 0;
        let mut steps = 0;
        while (i as usize) < nodes.len() {
            let n = nodes[i as usize];
            if n.entry & TRACE_LEAF != 0 {
                seen[(n.entry & !TRACE_LEAF) as usize] += 1;
                i = n.exit;
            } else {
                assert!(n.lo.cmple(n.hi).all());
                i = n.entry;
            }
            steps += 1;
            assert!(steps <= nodes.len());
        }
        assert!(seen.iter().all(|s| *s == 1), "{seen:?}");
    }
}

//! `vnm`'s LUT lookup on the CPU, mirroring `build_stencil` and `tau_vnm` in shaders/gather.wgsl
//! in the same f32 arithmetic (up to the order of a few roundings: the GPU applies the LUT's
//! step once per row and takes `inverseSqrt`): the nearest lookup (the paper's: s_out's own
//! row) and the smooth lookup (the rows of the surface voxels around x_out on its sheet of
//! surface, blended trilinearly on the dual grid).

use glam::{IVec3, Vec3};

use crate::model::choices::Lookup;
use crate::model::gpu_data::{GpuGrid, MediaUniforms};
use crate::model::limits::SENTINEL;

/// Ridge of the smooth stencil's first-order correction, squared voxels (`STENCIL_RIDGE` in
/// shaders/gather.wgsl).
const STENCIL_RIDGE: f32 = 0.01;

/// Most entries of a stencil: the eight corners of a dual-grid cell.
pub const STENCIL_SIZE: usize = 8;

/// The surface voxels whose LUT rows one x_out blends, with weights summing to 1.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stencil {
    /// Surface ids.
    pub ids: [u32; STENCIL_SIZE],
    /// Their stored endpoints.
    pub points: [Vec3; STENCIL_SIZE],
    /// Their weights.
    pub weights: [f32; STENCIL_SIZE],
    /// Entries used.
    pub count: usize,
}

impl Stencil {
    /// The used entries as (id, endpoint, weight).
    pub fn entries(&self) -> impl Iterator<Item = (u32, Vec3, f32)> + '_ {
        (0..self.count).map(|j| (self.ids[j], self.points[j], self.weights[j]))
    }
}

/// A bake's surface as the lookup reads it: the voxel-to-surface-id map, endpoints and normals.
pub struct LutLookup<'a> {
    bake: &'a vnm_bake::Bake,
    grid: GpuGrid,
    voxel_ids: Vec<u32>,
    /// A light bake's light-space tau table, read in place of the LUT.
    table: Option<&'a crate::tables::tau_table::TauTable>,
}

impl<'a> LutLookup<'a> {
    /// The lookup over `bake`.
    pub fn new(bake: &'a vnm_bake::Bake) -> Self {
        Self {
            bake,
            grid: GpuGrid::of(bake),
            voxel_ids: bake.voxel_surface_ids(),
            table: None,
        }
    }

    /// Reads pair lengths from `table` (a light bake's light-space tau table) instead of the
    /// bake's LUT, as the gather does for a light bake.
    pub fn with_table(mut self, table: &'a crate::tables::tau_table::TauTable) -> Self {
        self.table = Some(table);
        self
    }

    fn point(&self, id: u32) -> Vec3 {
        Vec3::from(self.bake.surface_points[id as usize])
    }

    fn normal(&self, id: u32) -> Vec3 {
        Vec3::from(self.bake.surface_normals[id as usize])
    }

    fn voxel_id(&self, v: IVec3) -> u32 {
        let d = self.grid.dims;
        self.voxel_ids[v.x as usize + d.x as usize * (v.y as usize + d.y as usize * v.z as usize)]
    }

    /// Mirrors `sheet_weight`: 1 for a surface voxel whose endpoint faces like `n` (within 60°)
    /// within half a voxel of x's tangent plane, 0 past 75° or a voxel off the plane.
    fn sheet_weight(&self, id: u32, x: Vec3, n: Vec3) -> f32 {
        let facing = self.normal(id).dot(n);
        let offset = (self.point(id) - x).dot(n).abs() / self.grid.voxel_size;
        smoothstep(0.25, 0.5, facing) * (1.0 - smoothstep(0.5, 1.0, offset))
    }

    /// The stencil of x_out (unit normal `n`, surface voxel `s_out`) under `lookup`.
    pub fn stencil(&self, lookup: Lookup, x_out: Vec3, n: Vec3, s_out: u32) -> Stencil {
        match lookup {
            Lookup::Nearest => self.stencil_of_one(s_out),
            // The cell table's pixels and taps that it cannot place read the smooth lookup.
            Lookup::Smooth | Lookup::Cells => self.smooth_stencil(x_out, n, s_out),
        }
    }

    fn stencil_of_one(&self, s_out: u32) -> Stencil {
        let mut s = Stencil {
            count: 1,
            ..Stencil::default()
        };
        s.ids[0] = s_out;
        s.points[0] = self.point(s_out);
        s.weights[0] = 1.0;
        s
    }

    /// Mirrors `build_stencil`.
    fn smooth_stencil(&self, x_out: Vec3, n: Vec3, s_out: u32) -> Stencil {
        let dims = self.grid.dims.as_ivec3();
        let g = (x_out - self.grid.origin) / self.grid.voxel_size - Vec3::splat(0.5);
        let base = g.floor().as_ivec3();
        let f = g - g.floor();
        let mut s = Stencil::default();
        let mut total = 0.0f32;
        for c in 0..8 {
            let corner = IVec3::new(c & 1, (c >> 1) & 1, (c >> 2) & 1);
            let v = base + corner;
            if v.cmplt(IVec3::ZERO).any() || v.cmpge(dims).any() {
                continue;
            }
            let id = self.voxel_id(v);
            if id == SENTINEL {
                continue;
            }
            let t = Vec3::select(corner.cmpeq(IVec3::ONE), f, Vec3::ONE - f);
            let w = t.x * t.y * t.z * self.sheet_weight(id, x_out, n);
            if w.is_nan() || w <= 0.0 {
                continue;
            }
            s.ids[s.count] = id;
            s.points[s.count] = self.point(id);
            s.weights[s.count] = w;
            s.count += 1;
            total += w;
        }
        if total.is_nan() || total <= 1e-6 {
            return self.stencil_of_one(s_out);
        }
        for w in &mut s.weights[..s.count] {
            *w /= total;
        }
        self.correct(&mut s, x_out);
        s
    }

    /// Mirrors `correct_stencil`: re-weights the stencil to `w_j (1 + l . (p_j - m))` so that
    /// its weighted mean endpoint `m` moves to `x_out` (up to [`STENCIL_RIDGE`]).
    fn correct(&self, s: &mut Stencil, x_out: Vec3) {
        if s.count < 2 {
            return;
        }
        let vs = self.grid.voxel_size;
        let mut mean = Vec3::ZERO;
        for (_, p, w) in s.entries() {
            mean += w * p;
        }
        let mut c0 = Vec3::splat(STENCIL_RIDGE);
        let mut c1 = Vec3::ZERO;
        for (_, p, w) in s.entries() {
            let d = (p - mean) / vs;
            c0 += w * d * d;
            c1 += w * Vec3::new(d.x * d.y, d.x * d.z, d.y * d.z);
        }
        let b = (x_out - mean) / vs;
        let a00 = c0.y * c0.z - c1.z * c1.z;
        let a01 = c1.y * c1.z - c1.x * c0.z;
        let a02 = c1.x * c1.z - c1.y * c0.y;
        let a11 = c0.x * c0.z - c1.y * c1.y;
        let a12 = c1.x * c1.y - c0.x * c1.z;
        let a22 = c0.x * c0.y - c1.x * c1.x;
        let det = c0.x * a00 + c1.x * a01 + c1.y * a02;
        if det.is_nan() || det <= 0.0 {
            return;
        }
        let l = Vec3::new(
            a00 * b.x + a01 * b.y + a02 * b.z,
            a01 * b.x + a11 * b.y + a12 * b.z,
            a02 * b.x + a12 * b.y + a22 * b.z,
        ) / det;
        for j in 0..s.count {
            s.weights[j] *= 1.0 + l.dot((s.points[j] - mean) / vs);
        }
    }

    /// Mirrors `tau_vnm`: `|x_out - x_in|` times the stencil's blend of the mean extinction
    /// along the stored chords from s_in's endpoint (the surface medium's within one voxel).
    pub fn tau(
        &self,
        media: &MediaUniforms,
        stencil: &Stencil,
        s_in: u32,
        ends: (Vec3, Vec3),
        surface_sigma: Vec3,
    ) -> Vec3 {
        self.try_tau(media, stencil, s_in, ends, surface_sigma)
            .unwrap_or(Vec3::NAN)
    }

    /// [`Self::tau`], `None` when a pair is missing from the light-space table (a `TableRead` not found
    /// in shaders/gather.wgsl: the gather then takes the ray-march's tau).
    pub fn try_tau(
        &self,
        media: &MediaUniforms,
        stencil: &Stencil,
        s_in: u32,
        (x_in, x_out): (Vec3, Vec3),
        surface_sigma: Vec3,
    ) -> Option<Vec3> {
        let p_in = self.point(s_in);
        let mut sigma_mean = Vec3::ZERO;
        for (s_j, p_j, w) in stencil.entries() {
            let squared = (p_j - p_in).length_squared();
            if s_in == s_j || squared.is_nan() || squared <= 0.0 {
                sigma_mean += w * surface_sigma;
                continue;
            }
            let mut tau = Vec3::ZERO;
            for c in 0..self.bake.lut.channels {
                let len = match self.table {
                    Some(table) => table.length(s_j, s_in, c)?,
                    None => self.bake.lut.length(s_in as usize, s_j as usize, c),
                };
                tau += media.channel_sigma_t[c].truncate() * len;
            }
            sigma_mean += (w / squared.sqrt()) * tau;
        }
        Some(sigma_mean.max(Vec3::ZERO) * x_in.distance(x_out))
    }
}

/// WGSL's `smoothstep`.
fn smoothstep(lo: f32, hi: f32, x: f32) -> f32 {
    let t = ((x - lo) / (hi - lo)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

//! The CPU search of a light bake's table: which surface ids each row's light-space footprint
//! covers in the VNM light map (the twin of [`crate::tables::gpu_search`]).

use glam::{Vec2, Vec3};

use crate::error::{RenderError, Result};
use crate::model::limits::SENTINEL;
use crate::tables::tau_table::{too_many_pairs, TableInputs};

/// A row's light-space footprint: the centre of every row in light-map texels (`None` where it
/// is not finite) and the radius in texels, as [`candidate_rows`] and the GPU search
/// ([`crate::tables::gpu_search`]) both test texels against them.
pub(crate) struct Footprints {
    /// Per row, the voxel centre's light-map coordinates (texels, y down).
    pub(crate) texel: Vec<Option<Vec2>>,
    /// Footprint radius, texels.
    pub(crate) radius: f32,
}

impl Footprints {
    /// The footprints of `bake`'s surface voxels under `inputs`.
    pub(crate) fn new(bake: &vnm_bake::Bake, inputs: &TableInputs) -> Self {
        let size = inputs.light_map as usize;
        let m = inputs.light_from_world;
        // NDC per world unit along light x and y at clip w = 1 (an orthographic light: the same
        // everywhere; a perspective one's is this over w, the largest at the nearest w).
        let ndc_per_world =
            Vec2::new(m.row(0).truncate().length(), m.row(1).truncate().length()).max_element();
        let vs = bake.grid.voxel_size as f32;
        let radius_ndc = (inputs.tap_radius_ndc
            + inputs.margin_voxels.max(0.0) * vs * ndc_per_world)
            / inputs.near_w;
        // In texels: NDC spans 2 over `size` texels.
        let radius = radius_ndc * size as f32 / 2.0;
        let [nx, ny, _] = bake.grid.dims.map(|d| d as usize);
        let origin = Vec3::from(bake.grid.origin.map(|o| o as f32));
        let texel = bake
            .surface_voxels
            .iter()
            .map(|voxel| {
                let v = *voxel as usize;
                let cell = Vec3::new(
                    (v % nx) as f32,
                    ((v / nx) % ny) as f32,
                    (v / (nx * ny)) as f32,
                );
                let centre = origin + (cell + Vec3::splat(0.5)) * vs;
                let c = m * centre.extend(1.0);
                let t = crate::model::view::light_map_coords(
                    c.truncate().truncate() / c.w,
                    size as u32,
                );
                t.is_finite().then_some(t)
            })
            .collect();
        Self { texel, radius }
    }

    /// Row `r`'s sorted distinct ids (below `bake`'s surface count) of the light map `vnm`
    /// (`size` texels a side) into `row` (cleared first).
    pub(crate) fn row(&self, r: usize, vnm: &[u32], size: usize, row: &mut Vec<u32>) {
        row.clear();
        let s = self.texel.len();
        if let Some(t) = self.texel[r] {
            let radius = self.radius;
            let lo = (t - Vec2::splat(radius)).floor().max(Vec2::ZERO);
            let hi = (t + Vec2::splat(radius))
                .floor()
                .min(Vec2::splat(size as f32 - 1.0));
            let r2 = radius * radius;
            let (x0, y0, x1, y1) = (lo.x as i64, lo.y as i64, hi.x as i64, hi.y as i64);
            for ty in y0..=y1 {
                // Distance from t to the texel's square [ty, ty + 1).
                let dy = (ty as f32 - t.y).max(0.0).max(t.y - (ty + 1) as f32);
                for tx in x0..=x1 {
                    let dx = (tx as f32 - t.x).max(0.0).max(t.x - (tx + 1) as f32);
                    if dx * dx + dy * dy > r2 {
                        continue;
                    }
                    let id = vnm[ty as usize * size + tx as usize];
                    if id != SENTINEL && (id as usize) < s {
                        row.push(id);
                    }
                }
            }
        }
        row.sort_unstable();
        row.dedup();
    }
}

/// For every surface voxel of `bake`, the sorted distinct surface ids of `vnm` (the light map,
/// `light_map` texels a side, row-major from the top) within the row's light-space footprint.
/// The CPU twin of the GPU search ([`crate::tables::gpu_search`]).
pub fn candidate_rows(
    bake: &vnm_bake::Bake,
    vnm: &[u32],
    inputs: &TableInputs,
) -> Result<(Vec<u32>, Vec<u32>)> {
    let size = inputs.light_map as usize;
    if vnm.len() != size * size {
        return Err(RenderError::Gpu(format!(
            "light map of {} texels, expected {size}x{size}",
            vnm.len()
        )));
    }
    let footprints = Footprints::new(bake, inputs);
    let s = bake.surface_voxels.len();
    let mut offsets = Vec::with_capacity(s + 1);
    let mut ids = Vec::new();
    let mut row = Vec::new();
    offsets.push(0u32);
    for r in 0..s {
        footprints.row(r, vnm, size, &mut row);
        ids.extend_from_slice(&row);
        let end = u32::try_from(ids.len()).map_err(|_| too_many_pairs())?;
        offsets.push(end);
    }
    Ok((offsets, ids))
}

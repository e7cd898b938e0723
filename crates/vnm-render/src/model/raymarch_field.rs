//! The `raymarch` baseline's volumes as the gather reads them (the gather group 2's `raymarch_cells` and
//! `raymarch_field`; docs/DECISIONS.md, "The ray-march samples per-medium distance fields"):
//!
//! - a cell code per voxel: [`RAYMARCH_MIXED`] where a medium's corners disagree on its side
//!   (its interpolated surface passes through), else the medium every point of it has (`0`
//!   empty, `k` = medium `k - 1`), so that most samples read one texel;
//! - each medium's signed distance at the voxel corners ([`vnm_bake::MediumFields`]), four media
//!   per texel, quantized to 16 bits ([`FIELD_STEPS_PER_VOXEL`]).
//!
//! A point of a mixed voxel has the last medium (painter's order) whose trilinearly
//! interpolated distance is under [`FIELD_INSIDE_BELOW_STEPS`]: the bake's override rule, with
//! each boundary placed to a fraction of a voxel. The sampling itself is `tau_raymarch` in
//! shaders/raymarch.wgsl and its CPU twin `crate::cpu::raymarch_tau`.

use crate::error::{RenderError, Result};

/// Cell code of a voxel that some medium's surface may pass through (labels are at most 255).
pub const RAYMARCH_MIXED: u32 = 0xFFFF;

/// Quantization of the distance fields: steps per voxel (`FIELD_BAND_VOXELS` = 2 voxels is
/// 32,000 steps, within the offset [`FIELD_ZERO`] of a u16).
pub const FIELD_STEPS_PER_VOXEL: f32 = 16000.0;

/// The u16 value of distance 0.
pub const FIELD_ZERO: u32 = 32768;

/// A point counts as inside a medium where its interpolated distance is under this many steps
/// (1e-3 voxel): the medium's own surface is inside it, so that a path along a face (a lit and
/// seen face of a cube) runs in the medium, as the reference's inset paths do.
pub const FIELD_INSIDE_BELOW_STEPS: f32 = 16.0;

/// Midpoint samples of the field per mixed voxel along a segment in the default ray-march
/// (`--raymarch-steps 0`: a DDA over the voxels, exact in the others).
pub const MIXED_VOXEL_SAMPLES: u32 = 8;

/// Media per texel of the field (RGBA).
pub const FIELD_MEDIA_PER_TEXEL: usize = 4;

/// The two volumes of one bake, in the layout the GPU textures have.
#[derive(Clone, Debug, PartialEq)]
pub struct RaymarchVolume {
    /// Voxels along x, y, z (the grid's).
    pub dims: [u32; 3],
    /// Per voxel (x fastest), the label of the medium all of it has, or [`RAYMARCH_MIXED`].
    pub cells: Vec<u16>,
    /// Number of media.
    pub media: u32,
    /// Texel layers of the field: `ceil(media / 4)`.
    pub layers: u32,
    /// The field: `(nx + 1) x (ny + 1) x ((nz + 1) * layers)` texels, x fastest; corner
    /// `(x, y, z)` of media `4 l .. 4 l + 3` at `(x, y, z + l * (nz + 1))`, each the distance in
    /// voxels times [`FIELD_STEPS_PER_VOXEL`] plus [`FIELD_ZERO`].
    pub field: Vec<[u16; 4]>,
}

impl RaymarchVolume {
    /// The volumes of `bake`: its meshes' fields ([`vnm_bake::MediumFields::from_bake`]) and
    /// the cell codes they give. Fails on a bake whose mesh names a vertex or a medium that does
    /// not exist.
    pub fn from_bake(bake: &vnm_bake::Bake) -> Result<Self> {
        let fields = vnm_bake::MediumFields::from_bake(bake)
            .map_err(|e| RenderError::InvalidBake(e.to_string()))?;
        Ok(Self::from_fields(bake, &fields))
    }

    /// The volumes of `bake` from its meshes' `fields` (built on `bake`'s grid) and the cell
    /// codes they give.
    pub fn from_fields(bake: &vnm_bake::Bake, fields: &vnm_bake::MediumFields) -> Self {
        let dims = bake.grid.dims;
        let media = fields.distance.len();
        let layers = media.div_ceil(FIELD_MEDIA_PER_TEXEL).max(1);
        let corners = dims.iter().map(|d| *d as usize + 1).product::<usize>();
        let quantize = |d: f32| {
            (d * FIELD_STEPS_PER_VOXEL + FIELD_ZERO as f32)
                .round()
                .clamp(0.0, f32::from(u16::MAX)) as u16
        };
        let far = quantize(vnm_bake::FIELD_BAND_VOXELS);
        let mut field = vec![[far; 4]; corners * layers];
        for (m, values) in fields.distance.iter().enumerate() {
            let (layer, channel) = (m / FIELD_MEDIA_PER_TEXEL, m % FIELD_MEDIA_PER_TEXEL);
            for (texel, d) in field[layer * corners..].iter_mut().zip(values) {
                texel[channel] = quantize(*d);
            }
        }
        let mut volume = Self {
            dims,
            cells: Vec::new(),
            media: media as u32,
            layers: layers as u32,
            field,
        };
        volume.cells = (0..bake.grid.voxel_count())
            .map(|i| volume.cell_code(bake.grid.coords(i)))
            .collect();
        volume
    }

    /// The code of voxel `v`: [`RAYMARCH_MIXED`] where a medium's corners disagree on its side,
    /// else the label of the last medium all of them are inside (0 for none). Trilinear
    /// interpolation is a convex combination of the corners, so a voxel that is not mixed has
    /// that medium at every point, as sampling the fields would find.
    fn cell_code(&self, v: [u32; 3]) -> u16 {
        let [cx, cy, cz] = self.corner_dims().map(|d| d as usize);
        let mut label = 0;
        for m in 0..self.media as usize {
            let (layer, channel) = (m / FIELD_MEDIA_PER_TEXEL, m % FIELD_MEDIA_PER_TEXEL);
            let mut inside = 0;
            for k in 0..8 {
                let (x, y) = (v[0] as usize + (k & 1), v[1] as usize + (k >> 1 & 1));
                let z = v[2] as usize + (k >> 2) + layer * cz;
                let d = f32::from(self.field[x + cx * (y + cy * z)][channel]) - FIELD_ZERO as f32;
                inside += usize::from(d < FIELD_INSIDE_BELOW_STEPS);
            }
            match inside {
                0 => {}
                8 => label = m as u16 + 1,
                _ => return RAYMARCH_MIXED as u16,
            }
        }
        label
    }

    /// The volumes without fields: every voxel its label (the staircase of the labels), for a
    /// bake whose meshes cannot be sampled.
    pub fn from_labels(bake: &vnm_bake::Bake) -> Self {
        Self {
            dims: bake.grid.dims,
            cells: if bake.labels.len() == bake.grid.voxel_count() {
                bake.labels.iter().map(|l| u16::from(*l)).collect()
            } else {
                vec![0; bake.grid.voxel_count()]
            },
            media: bake.media.len() as u32,
            layers: 0,
            field: Vec::new(),
        }
    }

    /// Corners along x, y, z.
    pub fn corner_dims(&self) -> [u32; 3] {
        self.dims.map(|d| d + 1)
    }

    /// Bytes of both volumes (for size checks and resource listings).
    pub fn byte_len(&self) -> u64 {
        (self.cells.len() * 2 + self.field.len() * 8) as u64
    }

    /// The share of voxels that are mixed (for reports and tests).
    pub fn mixed_share(&self) -> f64 {
        let mixed = self
            .cells
            .iter()
            .filter(|c| u32::from(**c) == RAYMARCH_MIXED)
            .count();
        mixed as f64 / self.cells.len().max(1) as f64
    }
}

//! What the commands, the bench and the viewer report about a bake: its size and where its time
//! went, in one set of definitions.

use vnm_bake::{pair_count, Bake, BakeTimings};

/// Mebibytes in `bytes`.
pub(crate) fn mib(bytes: u64) -> f64 {
    bytes as f64 / (1024.0 * 1024.0)
}

/// Bytes of `bake`'s main tensors: the LUT, the voxel labels, the surface voxels and their
/// endpoints.
pub(crate) fn bake_bytes(bake: &Bake) -> u64 {
    let [x, y, z] = bake.grid.dims;
    bake.lut.byte_len() as u64
        + x as u64 * y as u64 * z as u64
        + bake.surface_voxels.len() as u64 * (4 + 12)
}

/// Bits per LUT entry of `bake`.
pub(crate) fn lut_bits(bake: &Bake) -> usize {
    bake.lut.format().bytes() * 8
}

/// The size and the time of a bake, kept when the bake itself is dropped (the bench's rows).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct BakeStats {
    /// Grid voxels per axis.
    pub(crate) dims: [u32; 3],
    /// Surface voxels `S`.
    pub(crate) surface_voxels: usize,
    /// LUT channels (non-void media).
    pub(crate) channels: usize,
    /// LUT bytes.
    pub(crate) lut_bytes: u64,
    /// Wall-clock seconds of the whole bake.
    pub(crate) bake_s: f64,
    /// Where the time went.
    pub(crate) timings: BakeTimings,
}

impl BakeStats {
    /// The stats of `bake`, which took `bake_s` seconds (its own timings for the stages).
    pub(crate) fn of(bake: &Bake, bake_s: f64) -> Self {
        Self {
            dims: bake.grid.dims,
            surface_voxels: bake.surface_voxels.len(),
            channels: bake.lut.channels,
            lut_bytes: bake.lut.byte_len() as u64,
            bake_s,
            timings: bake.timings,
        }
    }

    /// LUT mebibytes.
    pub(crate) fn lut_mib(&self) -> f64 {
        mib(self.lut_bytes)
    }

    /// Seconds of the voxel labels, the BVH included.
    pub(crate) fn labels_s(&self) -> f64 {
        self.timings.labels_s + self.timings.bvh_s
    }

    /// Million LUT pairs per second of the LUT stage.
    pub(crate) fn mpairs_per_s(&self) -> f64 {
        pair_count(self.surface_voxels) as f64 / self.timings.lut_s.max(1e-9) / 1e6
    }

    /// The grid as `NXxNYxNZ`.
    pub(crate) fn grid(&self) -> String {
        let [x, y, z] = self.dims;
        format!("{x}x{y}x{z}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_numbers() {
        let s = BakeStats {
            dims: [4, 5, 6],
            surface_voxels: 2000,
            lut_bytes: 3 << 20,
            timings: BakeTimings {
                bvh_s: 0.5,
                labels_s: 1.0,
                lut_s: 2.0,
                ..Default::default()
            },
            ..Default::default()
        };
        assert_eq!(s.lut_mib(), 3.0);
        assert_eq!(s.labels_s(), 1.5);
        assert_eq!(s.mpairs_per_s(), 2000.0 * 2001.0 / 2.0 / 2.0 / 1e6);
        assert_eq!(s.grid(), "4x5x6");
    }
}

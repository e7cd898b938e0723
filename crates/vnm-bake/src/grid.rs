//! The voxel grid: cubic voxels over the scene bounds with padding (DESIGN §3.1).

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::error::{BakeError, Result};

/// Smallest `--res` accepted.
pub const MIN_RES: u32 = 4;
/// Largest `--res` accepted: 512³ voxels keep labels and inside votes near a gigabyte.
pub const MAX_RES: u32 = 512;

/// Cubic voxels; voxel `(x, y, z)` spans `origin + voxel_size * [x, x+1] x [y, y+1] x [z, z+1]`,
/// so `origin` is the minimum corner of voxel 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// Minimum corner of voxel (0, 0, 0), world space.
    pub origin: [f64; 3],
    /// Edge length of a voxel, scene units.
    pub voxel_size: f64,
    /// Voxel counts `[nx, ny, nz]`.
    pub dims: [u32; 3],
}

impl Grid {
    /// Fits `res` voxels along the longest axis of `[lo, hi]`. The bounds sit 0.75 voxel inside
    /// the grid on that axis (so surfaces do not lie on voxel faces by construction) and the other
    /// axes are centred with at least as much padding.
    pub fn fit(lo: DVec3, hi: DVec3, res: u32) -> Result<Grid> {
        if !(MIN_RES..=MAX_RES).contains(&res) {
            return Err(BakeError::InvalidOptions(format!(
                "a resolution of {res} is out of range: use {MIN_RES}..={MAX_RES} voxels along the \
                 longest axis"
            )));
        }
        let extent = hi - lo;
        let longest = extent.max_element();
        if longest.is_nan() || longest <= 0.0 || !longest.is_finite() {
            return Err(BakeError::InvalidOptions(format!(
                "the scene has no extent (bounds {lo} .. {hi})"
            )));
        }
        let voxel_size = longest / (res as f64 - 1.5);
        let mut dims = [0u32; 3];
        let mut origin = [0.0; 3];
        let centre = (lo + hi) * 0.5;
        for a in 0..3 {
            dims[a] = if extent[a] == longest {
                res
            } else {
                ((extent[a] / voxel_size + 1.5).ceil() as u32).clamp(2, res)
            };
            origin[a] = centre[a] - dims[a] as f64 * voxel_size * 0.5;
        }
        Ok(Grid {
            origin,
            voxel_size,
            dims,
        })
    }

    /// Number of voxels.
    pub fn voxel_count(&self) -> usize {
        self.dims.iter().map(|d| *d as usize).product()
    }

    /// Linear index `x + nx * (y + ny * z)`.
    pub fn linear(&self, v: [u32; 3]) -> usize {
        let [nx, ny, _] = self.dims.map(|d| d as usize);
        v[0] as usize + nx * (v[1] as usize + ny * v[2] as usize)
    }

    /// Inverse of [`Grid::linear`].
    pub fn coords(&self, linear: usize) -> [u32; 3] {
        let [nx, ny, _] = self.dims.map(|d| d as usize);
        [
            (linear % nx) as u32,
            ((linear / nx) % ny) as u32,
            (linear / (nx * ny)) as u32,
        ]
    }

    /// Minimum corner of the grid as a vector.
    pub fn origin(&self) -> DVec3 {
        DVec3::from(self.origin)
    }

    /// World position of a voxel's centre.
    pub fn centre(&self, v: [u32; 3]) -> DVec3 {
        self.origin() + (DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64) + 0.5) * self.voxel_size
    }

    /// Continuous grid coordinates of a world point (voxel units from the origin).
    pub fn to_grid(&self, p: DVec3) -> DVec3 {
        (p - self.origin()) / self.voxel_size
    }

    /// The voxel containing `p`, clamped to the grid when `p` is within half a voxel outside.
    pub fn voxel_of(&self, p: DVec3) -> Option<[u32; 3]> {
        let g = self.to_grid(p);
        let mut v = [0u32; 3];
        for a in 0..3 {
            let c = g[a].floor();
            if !(c >= -0.5 && c < self.dims[a] as f64 + 0.5) {
                return None;
            }
            v[a] = (c.max(0.0) as u32).min(self.dims[a] - 1);
        }
        Some(v)
    }

    /// Length of the grid's diagonal: an upper bound on any segment inside it.
    pub fn diagonal(&self) -> f64 {
        DVec3::new(
            self.dims[0] as f64,
            self.dims[1] as f64,
            self.dims[2] as f64,
        )
        .length()
            * self.voxel_size
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_pads_and_centres() {
        let g = Grid::fit(DVec3::splat(-1.0), DVec3::new(1.0, 0.5, 1.0), 25).unwrap();
        assert_eq!(g.dims[0], 25);
        assert_eq!(g.dims[2], 25);
        assert!(g.dims[1] < 25);
        let lo = g.to_grid(DVec3::splat(-1.0));
        assert!((lo.x - 0.75).abs() < 1e-12, "{lo}");
        assert_eq!(g.coords(g.linear([3, 4, 5])), [3, 4, 5]);
        assert!(Grid::fit(DVec3::ZERO, DVec3::ONE, 0).is_err());
        assert!(Grid::fit(DVec3::ZERO, DVec3::ONE, 5000).is_err());
        assert!(Grid::fit(DVec3::ZERO, DVec3::ZERO, 10).is_err());
    }
}

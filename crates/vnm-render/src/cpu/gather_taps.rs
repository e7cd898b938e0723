//! The gather's taps on the CPU, as shaders/gather.wgsl takes them: per pixel and tap, the
//! light-map texel it reads (or, for a coverage-weighted tap whose own texel misses, its cell's
//! covered centroid), its weight, Ft at the entry and `x_in`. The twin ([`super::gather_twin`])
//! and `trace`'s tap tracing ([`super::traced_taps`]) both enumerate taps through it.

use glam::{Vec2, Vec3, Vec4};

use crate::model::gpu_data::FrameUniforms;
use crate::model::limits::SENTINEL;
use crate::model::view::light_map_texel as light_texel;

/// One tap that hit the object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Tap {
    /// Its kernel weight (times its cell's share on the object for a coverage-weighted tap).
    pub(crate) weight: f32,
    /// Ft at the entry (the cell's mean for a coverage-weighted tap).
    pub(crate) ft_in: f32,
    /// The entry point `x_in`, from the light map.
    pub(crate) x_in: Vec3,
    /// Where `x_in` was taken, in light NDC.
    pub(crate) q_in: Vec2,
    /// The surface voxel id `s_in` at the entry.
    pub(crate) s_in: u32,
}

/// What the taps read: a frame's light maps (side `size`) and its uniforms.
pub(crate) struct TapInputs<'a> {
    frame: &'a FrameUniforms,
    size: u32,
    light_vnm: &'a [u32],
    light_irradiance: &'a [[f32; 4]],
    light_position: &'a [[f32; 4]],
    /// The coverage map of coverage-weighted taps.
    coverage: Option<Vec<Vec4>>,
}

impl<'a> TapInputs<'a> {
    /// The taps of `frame` over its light maps read back: the VNM, the irradiance map (alpha
    /// Ft) and the positions.
    pub(crate) fn new(
        frame: &'a FrameUniforms,
        size: u32,
        (light_vnm, light_irradiance, light_position): (&'a [u32], &'a [[f32; 4]], &'a [[f32; 4]]),
    ) -> Self {
        let coverage = (frame.tap_coverage != 0).then(|| {
            crate::model::tap_coverage::coverage_map(
                light_vnm,
                light_irradiance,
                size,
                frame.coverage_level,
            )
        });
        Self {
            frame,
            size,
            light_vnm,
            light_irradiance,
            light_position,
            coverage,
        }
    }

    /// How many taps the kernel has.
    pub(crate) fn count(&self) -> usize {
        self.frame.tap_count.min(crate::model::limits::MAX_TAPS) as usize
    }

    /// Tap `k` of the kernel of radius `radius` (light NDC) around light NDC `p`; `None` where
    /// it does not hit the object (the shader's `continue`).
    pub(crate) fn tap(&self, p: Vec2, radius: f32, k: usize) -> Option<Tap> {
        let tap = self.frame.taps[k];
        let size = self.size;
        let q = p + radius * Vec2::new(tap.x, tap.y);
        let vnm_at = |at: Option<(usize, usize)>| {
            at.map_or(SENTINEL, |(x, y)| self.light_vnm[y * size as usize + x])
        };
        let mut at = light_texel(q, size);
        let mut s_in = vnm_at(at);
        let mut weight = tap.z;
        let mut ft_mean = None;
        let mut q_in = q;
        if let Some(map) = &self.coverage {
            // Mirrors the coverage-weighted tap of `gather` (crate::model::tap_coverage).
            let cover = crate::model::tap_coverage::sample(map, size, self.frame.coverage_level, q);
            if cover.x.is_nan() || cover.x <= crate::model::tap_coverage::MIN_SHARE {
                return None;
            }
            weight *= cover.x;
            ft_mean = Some(cover.y / cover.x);
            if s_in == SENTINEL {
                q_in = crate::model::tap_coverage::centroid(cover, size);
                at = light_texel(q_in, size);
                s_in = vnm_at(at);
            }
        }
        let (tx, ty) = at.filter(|_| s_in != SENTINEL)?;
        let texel = ty * size as usize + tx;
        Some(Tap {
            weight,
            ft_in: ft_mean.unwrap_or(self.light_irradiance[texel][3]),
            x_in: Vec3::from_slice(&self.light_position[texel][..3]),
            q_in,
            s_in,
        })
    }
}

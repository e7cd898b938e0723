//! One frame's targets on the CPU, as the renderer reads them back.

use crate::model::params::{FrameParams, RenderSettings};

/// Every target of one frame, row-major, top row first.
#[derive(Clone, Debug)]
pub struct FrameData {
    /// Output width.
    pub width: u32,
    /// Output height.
    pub height: u32,
    /// Light-map side.
    pub light_map: u32,
    /// Linear radiance of the transmission term (the gather), alpha = coverage. The radiance
    /// shown and written is [`FrameData::shaded`].
    pub radiance: Vec<[f32; 4]>,
    /// Surface reflection of the light (the reflect pass), alpha 1 on the object; all zero when
    /// the frame was rendered without reflection (`RenderSettings::reflect` off).
    pub reflect: Vec<[f32; 4]>,
    /// The environment pass: its reflection on object pixels (alpha 1), the background on the
    /// others (alpha 0); all zero when the frame had neither (`RenderSettings::environment`,
    /// `RenderSettings::background` off).
    pub environment: Vec<[f32; 4]>,
    /// The see-through pass: rgb the see-through term `L_see`, alpha its weight over the
    /// transmission term ([`FrameData::transmitted`]); empty when the frame had none
    /// ([`RenderSettings::sees_through`]).
    pub see_through: Vec<[f32; 4]>,
    /// The camera's paths through the media the see-through pass read, one per pixel; empty
    /// when the frame had none.
    pub view_paths: Vec<crate::model::gpu_data::GpuViewPath>,
    /// A `trace` frame's taus as the gather read them: per pixel and tap (`tap_count` a
    /// pixel), rgb tau; empty for the other methods.
    pub traced_tau: Vec<[f32; 4]>,
    /// What lies around the object (the ground pass): the ground plane and the opaque surfaces,
    /// rgb radiance, alpha the weight over the background (1 on an opaque surface), and their
    /// shadow transmittance (rgb, alpha 1 where the plane or an opaque surface is seen); empty
    /// when the frame had neither.
    pub ground: Vec<[f32; 4]>,
    /// See [`FrameData::ground`].
    pub ground_shadow: Vec<[f32; 4]>,
    /// The opaque surfaces' shadow map (side `params.frame.shadow_map_size`): per texel the
    /// height towards the light of the opaque surface nearest it; empty without opaque surfaces.
    pub shadow_height: Vec<f32>,
    /// The opaque surfaces' materials, in surface order (`camera_position` w = -(1 + index)).
    pub opaque_materials: Vec<crate::model::gpu_data::GpuOpaqueMaterial>,
    /// Light-exit map (Ft, surface id, position; empty when the frame had no ground and no
    /// opaque surface).
    pub light_exit_ft: Vec<[f32; 4]>,
    /// See [`FrameData::light_exit_ft`].
    pub light_exit_id: Vec<u32>,
    /// See [`FrameData::light_exit_ft`].
    pub light_exit_position: Vec<[f32; 4]>,
    /// Camera G-buffer: world position, w = 1 + medium on the object, -(1 + surface index) on an
    /// opaque surface, 0 where nothing is seen.
    pub camera_position: Vec<[f32; 4]>,
    /// Camera G-buffer: unit normal.
    pub camera_normal: Vec<[f32; 4]>,
    /// Camera G-buffer: surface id `s_out` ([`crate::model::limits::SENTINEL`] where none).
    pub camera_id: Vec<u32>,
    /// Camera G-buffer: the opaque surface's base-colour texture, an sRGB-encoded RGBA8 word
    /// (`u32::MAX`, white, elsewhere); empty in a frame without opaque surfaces.
    pub camera_texture: Vec<u32>,
    /// Light map: rgb `E`, alpha `Ft`.
    pub light_irradiance: Vec<[f32; 4]>,
    /// Voxel Number Map.
    pub light_vnm: Vec<u32>,
    /// Light map: world position, w = 1 + medium (0 = no surface).
    pub light_position: Vec<[f32; 4]>,
    /// The coverage map the gather's taps read (side
    /// `tap_coverage::coverage_side(light_map, params.frame.coverage_level)`; see
    /// [`crate::model::tap_coverage::coverage_map`]).
    pub light_coverage: Vec<[f32; 4]>,
    /// tau of the centre tap (the light ray through `x_out`), alpha 1 where it hit.
    pub centre_tau: Vec<[f32; 4]>,
    /// Kernel-weighted transmittance `sum_k w_k exp(-tau_k) / sum_k w_k`, alpha 1 where a tap hit.
    pub transmittance: Vec<[f32; 4]>,
    /// The settings of the frame.
    pub settings: RenderSettings,
    /// The parameters of the frame.
    pub params: FrameParams,
}

impl FrameData {
    /// The light transmitted through the object: the VNM term ([`FrameData::radiance`]) and
    /// the see-through term by its weight, `(1 - w) L_vnm + w L_see`; alpha = coverage. Without
    /// The camera G-buffer's base-colour texture at pixel `i` (white where the frame has
    /// none).
    pub fn camera_texture_at(&self, i: usize) -> glam::Vec3 {
        self.camera_texture.get(i).map_or(glam::Vec3::ONE, |code| {
            crate::model::opaque_textures::srgb8_to_linear(*code)
        })
    }

    /// a see-through term (or where its weight is 0) it is [`FrameData::radiance`] exactly.
    pub fn transmitted(&self) -> Vec<[f32; 4]> {
        if self.see_through.is_empty() {
            return self.radiance.clone();
        }
        self.radiance
            .iter()
            .zip(&self.see_through)
            .map(|(t, s)| {
                let w = s[3];
                let mix = |c: usize| t[c] * (1.0 - w) + s[c] * w;
                [mix(0), mix(1), mix(2), t[3]]
            })
            .collect()
    }

    /// The radiance of the frame: reflection of the light + reflection of the environment +
    /// transmission ([`FrameData::transmitted`]) on object pixels (rgb), alpha = the
    /// transmission's coverage. Without reflection, environment and see-through term it is
    /// [`FrameData::radiance`] exactly.
    pub fn shaded(&self) -> Vec<[f32; 4]> {
        self.transmitted()
            .iter()
            .zip(self.reflect.iter().zip(&self.environment))
            .map(|(t, (r, e))| {
                if t[3] > 0.5 {
                    [
                        t[0] + r[0] + e[0],
                        t[1] + r[1] + e[1],
                        t[2] + r[2] + e[2],
                        t[3],
                    ]
                } else {
                    *t
                }
            })
            .collect()
    }

    /// What lies behind the object on every pixel it does not cover, as
    /// [`crate::model::tonemap::to_srgb8_over`] takes it: rgb radiance (the ground and the
    /// opaque surfaces over the environment) and alpha its weight over the flat background (1
    /// with the environment, the ground pass's weight without); 0 on covered pixels. `None`
    /// when the frame shows none of them (`RenderSettings::background`,
    /// `RenderSettings::ground` off, no opaque surface).
    pub fn background(&self) -> Option<Vec<[f32; 4]>> {
        let s = &self.settings;
        if !(s.background || s.ground || !self.opaque_materials.is_empty()) {
            return None;
        }
        let none = [0.0f32; 4];
        Some(
            (0..self.radiance.len())
                .map(|i| {
                    if self.radiance[i][3] > 0.5 {
                        return none;
                    }
                    let g = self.ground.get(i).copied().unwrap_or(none);
                    let e = self.environment[i];
                    if self.camera_position[i][3] < -0.5 && e[3] > 0.5 {
                        // An opaque surface: the ground pass's shading and the environment's
                        // reflection on it.
                        return [g[0] + e[0], g[1] + e[1], g[2] + e[2], 1.0];
                    }
                    if s.background {
                        let mix = |c: usize| e[c] + (g[c] - e[c]) * g[3];
                        [mix(0), mix(1), mix(2), 1.0]
                    } else {
                        g
                    }
                })
                .collect(),
        )
    }
}

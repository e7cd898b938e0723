//! Per-pixel arbitrary output variables (AOVs) of a frame, for every method including the CPU
//! reference: what `vnm render --aov` writes.

use glam::Vec3;

use crate::model::frame_data::FrameData;
use crate::model::limits::SENTINEL;

/// One pixel's AOVs. Every field is 0 where `mask` is 0, except `surface_id` (-1 there) and
/// `object_id`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AovPixel {
    /// Linear radiance (the same numbers as the radiance image): `reflect + transmit`.
    pub radiance: [f32; 3],
    /// The surface reflection: of the light, plus of the environment when the frame reflects
    /// it (0 where the frame has neither).
    pub reflect: [f32; 3],
    /// The transmission term: the light through the object, the VNM gather (or the reference)
    /// and, where the media do not scatter fully, the see-through term by its weight,
    /// `(1 - w) L_vnm + w L_see`.
    pub transmit: [f32; 3],
    /// The see-through term `L_see` before its weight: what the camera sees along its refracted
    /// path through the media; 0 in a frame without one.
    pub see_through: [f32; 3],
    /// Optical thickness along the refracted camera path (every segment of the transmitted
    /// branch); 0 in a frame without a see-through term.
    pub view_tau: [f32; 3],
    /// Unit vector from `x_out` towards the camera (against the camera ray).
    pub view_dir: [f32; 3],
    /// Index (painter's order) of the medium whose surface is seen; `None` off the object.
    pub medium: Option<u32>,
    /// Position of the visible surface point `x_out` in the object's bake frame (the scene's,
    /// less `RenderSettings::object_offset`; `vnm render --aov` writes the scene's).
    pub position: [f32; 3],
    /// Unit shading normal at `x_out`, facing the camera's side of the surface.
    pub normal: [f32; 3],
    /// 1 where the pixel sees the object.
    pub mask: f32,
    /// Surface voxel id used for `x_out`, as a float; -1 where none.
    pub surface_id: f32,
    /// Optical thickness of the centre tap (the light ray through `x_out`), as the method
    /// computed it.
    pub centre_tau: [f32; 3],
    /// Kernel-weighted transmittance `sum_k w_k exp(-tau_k) / sum_k w_k` of the method.
    pub transmittance: [f32; 3],
    /// What the pixel sees, as an index into the scene's objects (`vnm render --stats`'s
    /// `objects`): 0 the translucent object, `1 + i` opaque surface `i`, -1 nothing. In a scene
    /// of `K` translucent objects ([`crate::objects`]): `k` object `k`, `K + i` opaque
    /// surface `i`.
    pub object_id: f32,
}

impl Default for AovPixel {
    fn default() -> Self {
        Self {
            radiance: [0.0; 3],
            reflect: [0.0; 3],
            transmit: [0.0; 3],
            see_through: [0.0; 3],
            view_tau: [0.0; 3],
            view_dir: [0.0; 3],
            medium: None,
            position: [0.0; 3],
            normal: [0.0; 3],
            mask: 0.0,
            surface_id: -1.0,
            centre_tau: [0.0; 3],
            transmittance: [0.0; 3],
            object_id: -1.0,
        }
    }
}

/// The AOVs of a whole image, row-major, top row first.
#[derive(Clone, Debug, PartialEq)]
pub struct Aovs {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` pixels.
    pub pixels: Vec<AovPixel>,
}

/// A scene's image: its AOVs, positions and normals in the scene's frame, `object_id` indexing
/// the translucent objects first and the opaque surfaces after them; and what lies behind the
/// objects ([`FrameData::background`]; `None` when the frame shows nothing there). What
/// [`crate::ObjectsRenderer::read_image`] and [`crate::cpu::reference_scene`] give.
#[derive(Clone, Debug)]
pub struct SceneImage {
    /// The AOVs of every pixel.
    pub aovs: Aovs,
    /// What lies behind the objects, 0 on their pixels.
    pub background: Option<Vec<[f32; 4]>>,
}

/// A normal turned to face the viewer at `camera`.
pub(crate) fn facing(normal: Vec3, point: Vec3, camera: Vec3) -> Vec3 {
    let n = normal.normalize_or(Vec3::Y);
    if n.dot(camera - point) < 0.0 {
        -n
    } else {
        n
    }
}

impl Aovs {
    /// The AOVs of a GPU frame, read back with [`crate::renderer::Renderer::read_frame`]: radiance is
    /// the frame's reflection + transmission ([`FrameData::shaded`]).
    pub fn from_frame(data: &FrameData) -> Self {
        let camera = data.params.frame.camera_position;
        let transmitted = data.transmitted();
        let clip_from_world = data.params.frame.clip_from_world;
        let pixels = (0..data.radiance.len())
            .map(|i| {
                let pos = data.camera_position[i];
                if pos[3] < -0.5 {
                    // An opaque surface: w = -(1 + its index).
                    return AovPixel {
                        object_id: -pos[3],
                        ..AovPixel::default()
                    };
                }
                if pos[3] <= 0.5 {
                    return AovPixel::default();
                }
                let p = Vec3::from_slice(&pos[..3]);
                let n = facing(Vec3::from_slice(&data.camera_normal[i][..3]), p, camera);
                let id = data.camera_id[i];
                let r = transmitted[i];
                let (l, e) = (data.reflect[i], data.environment[i]);
                let (see, view_tau) = match (data.see_through.get(i), data.view_paths.get(i)) {
                    (Some(s), Some(path)) => {
                        ([s[0], s[1], s[2]], path.tau(&data.params.media).to_array())
                    }
                    _ => ([0.0; 3], [0.0; 3]),
                };
                let (x, y) = (i as u32 % data.width, i as u32 / data.width);
                let ray =
                    crate::model::view::camera_ray(clip_from_world, data.width, data.height, x, y);
                let s = [l[0] + e[0], l[1] + e[1], l[2] + e[2]];
                let (tau, t) = (data.centre_tau[i], data.transmittance[i]);
                AovPixel {
                    radiance: [r[0] + s[0], r[1] + s[1], r[2] + s[2]],
                    reflect: [s[0], s[1], s[2]],
                    transmit: [r[0], r[1], r[2]],
                    see_through: see,
                    view_tau,
                    view_dir: (-ray).normalize_or_zero().to_array(),
                    medium: Some((pos[3] - 1.0).round() as u32),
                    position: p.to_array(),
                    normal: n.to_array(),
                    mask: 1.0,
                    surface_id: if id == SENTINEL { -1.0 } else { id as f32 },
                    centre_tau: [tau[0], tau[1], tau[2]],
                    transmittance: [t[0], t[1], t[2]],
                    object_id: 0.0,
                }
            })
            .collect();
        Self {
            width: data.width,
            height: data.height,
            pixels,
        }
    }

    /// Linear radiance with alpha = mask.
    pub fn radiance_rgba(&self) -> Vec<[f32; 4]> {
        self.pixels
            .iter()
            .map(|p| [p.radiance[0], p.radiance[1], p.radiance[2], p.mask])
            .collect()
    }

    /// The transmission term with alpha = mask.
    pub fn transmit_rgba(&self) -> Vec<[f32; 4]> {
        self.pixels
            .iter()
            .map(|p| [p.transmit[0], p.transmit[1], p.transmit[2], p.mask])
            .collect()
    }
}

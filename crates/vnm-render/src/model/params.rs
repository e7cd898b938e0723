//! Frame parameters: settings and bake turned into the exact uniforms the GPU reads, shared by
//! the GPU passes, their CPU twins and the reference.

use bytemuck::Zeroable;
use glam::{UVec2, Vec3, Vec4};

use crate::error::{RenderError, Result};
use crate::model::gpu_data::{FrameUniforms, GpuMedium, MediaUniforms, MAX_MEDIA};
use crate::model::light::Light;
use crate::model::limits::{DEFAULT_LIGHT_MAP, DEFAULT_TAPS, MAX_TAPS};
use crate::model::view::{bounding_sphere, CameraView, LightView};

use crate::model::choices::{Lookup, Method};

/// Largest image or light-map side accepted.
pub const MAX_SIZE: u32 = 16384;

/// Everything that may change from frame to frame; none of it needs a re-bake or a new pipeline.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    /// Output width, pixels.
    pub width: u32,
    /// Output height, pixels.
    pub height: u32,
    /// Unit direction from the scene centre towards the camera.
    pub camera_dir: Vec3,
    /// A camera placed by hand (a scene file's, in the scene's frame) instead of the one that
    /// `camera_dir` and `zoom` place around the object.
    pub camera_pose: Option<crate::model::view::CameraPose>,
    /// The light, in the scene's frame (directional by default).
    pub light: Light,
    /// RGB strength of the light: a directional light's irradiance, a point or spot light's
    /// intensity (its irradiance at unit distance; [`crate::model::light`]).
    pub irradiance: [f32; 3],
    /// The frame's other lights, each with its RGB strength: their terms are added to the first
    /// one's (`light`, `irradiance`). At most [`MAX_LIGHTS`] in all.
    pub extra_lights: Vec<(Light, [f32; 3])>,
    /// The gather method.
    pub method: Method,
    /// How `vnm` reads the LUT (other methods ignore it).
    pub lookup: Lookup,
    /// Gather taps, 1..=64.
    pub taps: u32,
    /// Kernel radius, world units.
    pub radius: f32,
    /// Light-map side, texels.
    pub light_map: u32,
    /// Side of the opaque surfaces' shadow map, texels (unused without opaque surfaces).
    pub shadow_map: u32,
    /// Weigh each gather tap by the share of its kernel cell on the object, from the light maps
    /// box-filtered per frame ([`crate::model::tap_coverage`]; the default); off, point taps (the
    /// paper's), each counting its whole cell as on the object or off it. A single tap is
    /// always a point tap (the delta kernel, as the reference's one-tap rule).
    pub tap_coverage: bool,
    /// sigma_t per medium (painter's order), per scene unit.
    pub sigma_t: Vec<[f32; 3]>,
    /// Index of refraction per medium.
    pub ior: Vec<f32>,
    /// Perceptual surface roughness per medium, in [0, 1].
    pub roughness: Vec<f32>,
    /// How light leaves each medium, in [0, 1]: 1 the VNM term alone (diffuse translucency), 0
    /// the see-through term alone (clear glass), between a mix; a pixel takes the scatter of
    /// the medium whose surface it sees ([`RenderSettings::sees_through`]).
    pub scatter: Vec<f32>,
    /// Follow the camera rays through the media that do not scatter fully (scatter < 1;
    /// [`crate::view_paths`]); off, every medium shows the VNM term alone, the image of vnm
    /// before the see-through term existed.
    pub see_through: bool,
    /// Add the surface reflection of the light (the reflect pass) to the radiance; off, the
    /// radiance is the transmission term alone, exactly as before reflection existed.
    pub reflect: bool,
    /// Add the environment's reflection (the environment pass) to the radiance (off by
    /// default: the image of vnm before the environment existed).
    pub environment: bool,
    /// Show the environment on the pixels the object does not cover (off by default: the flat
    /// [`crate::model::tonemap::BACKGROUND`]).
    pub background: bool,
    /// Add the ground plane under the object with its coloured shadow (off by default).
    pub ground: bool,
    /// Rotation of the environment about +y, degrees (positive turns +z towards +x).
    pub env_rotation: f32,
    /// Linear factor on the environment's radiance.
    pub env_intensity: f32,
    /// Wait for each pass and measure it (wall clock after `device.poll`).
    pub timed: bool,
    /// Camera zoom: 1 frames the scene's bounding sphere, 2 is twice as close.
    pub zoom: f32,
    /// `raymarch` only: `Some(n)` takes `n` equal steps along the segment, each sampling the
    /// media's distance fields at its midpoint ([`crate::model::raymarch_field`]; cost
    /// proportional to `n`, error falling as `n` grows), 1..=[`MAX_RAYMARCH_STEPS`]; `None` (the
    /// default) walks every voxel the segment crosses (a DDA): `sigma_t * length` in the voxels
    /// no surface crosses, 8 midpoint samples of the fields in the others (about what 64 steps
    /// give, at a DDA's cost).
    pub raymarch_steps: Option<u32>,
    /// Where the translucent object is moved to: a translation of its bake, scene units (no
    /// re-bake; everything else is rendered in the bake's frame, moved the other way).
    pub object_offset: Vec3,
    /// The translucent object turned about its bounding sphere's centre: degrees about x, then
    /// y, then z ([`crate::model::turn`]; a positive y turns +z towards +x, as azimuths do),
    /// before `object_offset` moves it; the camera, the light, the environment, the ground
    /// plane and the opaque surfaces are turned the other way.
    pub object_turn: crate::model::turn::Turn,
    /// Per opaque surface (in the renderer's order), a translation, scene units; surfaces past
    /// the end are not moved.
    pub opaque_offsets: Vec<Vec3>,
    /// Per opaque surface, a turn about the centre of its bounds (degrees about x, then y, then
    /// z), before its translation; surfaces past the end are not turned
    /// ([`crate::model::opaque::SurfacePlacement`]).
    pub opaque_turns: Vec<crate::model::turn::Turn>,
    /// Render only this window of a larger image (`width x height` of its pixels, the camera's
    /// aspect that of the whole image); `None` renders the whole image.
    pub crop: Option<crate::model::view::Crop>,
}

/// The default light's strength: irradiance pi, so that a white diffuser facing it has
/// radiance 1.
pub const DEFAULT_IRRADIANCE: [f32; 3] = [std::f32::consts::PI; 3];

pub use crate::model::limits::MAX_LIGHTS;

/// Largest fixed step count of `raymarch`.
pub const MAX_RAYMARCH_STEPS: u32 = 4096;

impl RenderSettings {
    /// Defaults for `bake`: 256², camera 30°/20°, light 200°/30°, irradiance pi (so a lit point
    /// with no attenuation is about 1), 21 taps, radius one voxel, light map 1024, the bake's media,
    /// surface reflection on.
    pub fn new(bake: &vnm_bake::Bake) -> Self {
        Self {
            width: 256,
            height: 256,
            camera_dir: crate::model::view::direction_from_az_el(30.0, 20.0),
            camera_pose: None,
            light: Light::default(),
            irradiance: DEFAULT_IRRADIANCE,
            extra_lights: Vec::new(),
            method: Method::Vnm,
            lookup: Lookup::Smooth,
            taps: DEFAULT_TAPS,
            radius: bake.grid.voxel_size as f32,
            light_map: DEFAULT_LIGHT_MAP,
            shadow_map: DEFAULT_SHADOW_MAP,
            tap_coverage: true,
            sigma_t: bake.media.iter().map(|m| m.sigma_t).collect(),
            ior: bake.media.iter().map(|m| m.ior).collect(),
            roughness: bake.media.iter().map(|m| m.roughness).collect(),
            // A void is never a surface: its scatter says nothing.
            scatter: bake
                .media
                .iter()
                .map(|m| if m.channel.is_some() { m.scatter } else { 1.0 })
                .collect(),
            see_through: true,
            reflect: true,
            environment: false,
            background: false,
            ground: false,
            env_rotation: 0.0,
            env_intensity: 1.0,
            timed: true,
            zoom: 1.0,
            raymarch_steps: None,
            object_offset: Vec3::ZERO,
            object_turn: crate::model::turn::NO_TURN,
            opaque_offsets: Vec::new(),
            opaque_turns: Vec::new(),
            crop: None,
        }
    }

    /// The whole image's width and height: the crop's, else the frame's own.
    pub fn full_size(&self) -> (u32, u32) {
        match self.crop {
            Some(c) => (c.full_width, c.full_height),
            None => (self.width, self.height),
        }
    }

    /// Every light of the frame with its RGB strength, the first one first.
    pub fn lights(&self) -> impl Iterator<Item = (Light, [f32; 3])> + '_ {
        std::iter::once((self.light, self.irradiance)).chain(self.extra_lights.iter().copied())
    }

    /// These settings lit by light `k` of [`Self::lights`] alone (`None` past the last).
    pub fn lit_by(&self, k: usize) -> Option<Self> {
        let (light, irradiance) = self.lights().nth(k)?;
        Some(Self {
            light,
            irradiance,
            extra_lights: Vec::new(),
            ..self.clone()
        })
    }

    /// Where the first `count` opaque surfaces stand: `opaque_offsets` and `opaque_turns`
    /// (none past their ends).
    pub fn surface_placements(&self, count: usize) -> Vec<crate::model::opaque::SurfacePlacement> {
        (0..count)
            .map(|i| {
                crate::model::opaque::SurfacePlacement::nth(
                    &self.opaque_offsets,
                    &self.opaque_turns,
                    i,
                )
            })
            .collect()
    }

    /// `surfaces` around the object of `bake`, each placed as these settings place it, in the
    /// bake frame of the object placed by `object` (what a frame of these settings draws; the
    /// references build theirs with it).
    pub fn placed_opaque(
        &self,
        surfaces: &[vnm_bake::OpaqueSurface],
        bake: &vnm_bake::Bake,
        object: &crate::model::opaque::ObjectPlacement,
    ) -> Result<crate::model::opaque::OpaqueGeometry> {
        crate::model::opaque::OpaqueGeometry::placed(
            surfaces,
            &bake.mesh.positions,
            &self.surface_placements(surfaces.len()),
            object,
        )
    }

    /// These settings lit by the lights of `first` (the first object's, in a scene of several:
    /// every object is lit by the same lights).
    pub fn lit_as(&self, first: &RenderSettings) -> Self {
        Self {
            light: first.light,
            irradiance: first.irradiance,
            extra_lights: first.extra_lights.clone(),
            ..self.clone()
        }
    }

    /// These settings lit by light `k` of `first`'s lights alone (`None` past the last).
    pub fn lit_as_by(&self, first: &RenderSettings, k: usize) -> Option<Self> {
        self.lit_as(first).lit_by(k)
    }

    /// Whether the frame has a see-through term: [`RenderSettings::see_through`] on and some
    /// medium with scatter below 1.
    pub fn sees_through(&self) -> bool {
        self.see_through && self.scatter.iter().any(|s| *s < 1.0)
    }

    /// Checks ranges; every error names the setting.
    pub fn validate(&self, bake: &vnm_bake::Bake) -> Result<()> {
        let bad = |m: String| Err(RenderError::InvalidSettings(m));
        for (what, v) in [
            ("width", self.width),
            ("height", self.height),
            ("light map", self.light_map),
            ("shadow map", self.shadow_map),
        ] {
            if v == 0 || v > MAX_SIZE {
                return bad(format!("{what} {v} is out of range 1..={MAX_SIZE}"));
            }
        }
        if let Some(c) = self.crop {
            let inside =
                c.x.checked_add(self.width)
                    .is_some_and(|r| r <= c.full_width)
                    && c.y
                        .checked_add(self.height)
                        .is_some_and(|b| b <= c.full_height);
            if !inside {
                return bad(format!(
                    "crop {}x{} at ({}, {}) is not inside the {}x{} image",
                    self.width, self.height, c.x, c.y, c.full_width, c.full_height
                ));
            }
        }
        if !(1..=MAX_TAPS).contains(&self.taps) {
            return bad(format!("taps {} is out of range 1..={MAX_TAPS}", self.taps));
        }
        if let Some(n) = self.raymarch_steps {
            if !(1..=MAX_RAYMARCH_STEPS).contains(&n) {
                return bad(format!(
                    "raymarch steps {n} is out of range 1..={MAX_RAYMARCH_STEPS}"
                ));
            }
        }
        if !(self.zoom.is_finite() && self.zoom > 0.0) {
            return bad(format!("zoom {} must be finite and > 0", self.zoom));
        }
        if !self.env_rotation.is_finite() {
            return bad(format!(
                "environment rotation {} must be finite",
                self.env_rotation
            ));
        }
        if !(self.env_intensity.is_finite() && self.env_intensity >= 0.0) {
            return bad(format!(
                "environment intensity {} must be finite and >= 0",
                self.env_intensity
            ));
        }
        if !(self.radius.is_finite() && self.radius >= 0.0) {
            return bad(format!("radius {} must be finite and >= 0", self.radius));
        }
        let d = self.camera_dir;
        if !d.is_finite() || (d.length() - 1.0).abs() > 1e-3 {
            return bad(format!("camera direction {d} is not a unit vector"));
        }
        if let Some(Err(e)) = self.camera_pose.as_ref().map(|p| p.validate()) {
            return bad(e);
        }
        if 1 + self.extra_lights.len() > MAX_LIGHTS {
            return bad(format!(
                "{} lights: at most {MAX_LIGHTS} per frame",
                1 + self.extra_lights.len()
            ));
        }
        for (k, (light, strength)) in self.lights().enumerate() {
            if let Err(e) = light.validate() {
                return bad(format!("{} light {k}: {e}", light.type_name()));
            }
            if strength.iter().any(|c| !c.is_finite() || *c < 0.0) {
                return bad(format!(
                    "{} light {k}: strength {strength:?} must be finite and >= 0",
                    light.type_name()
                ));
            }
        }
        if let Some(t) = std::iter::once(&self.object_turn)
            .chain(&self.opaque_turns)
            .find(|t| !t.iter().all(|d| d.is_finite()))
        {
            return bad(format!("an object's turn {t:?} must be finite"));
        }
        if let Some(o) = std::iter::once(&self.object_offset)
            .chain(&self.opaque_offsets)
            .find(|o| !o.is_finite())
        {
            return bad(format!("an object's translation {o} is not finite"));
        }
        if self.method == Method::Trace && !self.extra_lights.is_empty() {
            return bad(format!(
                "--method trace takes one light ({} given): each light would trace its own taps",
                self.extra_lights.len() + 1
            ));
        }
        if bake.media.len() >= MAX_MEDIA {
            return bad(format!(
                "{} media: at most {} fit the media uniforms",
                bake.media.len(),
                MAX_MEDIA - 1
            ));
        }
        if self.sigma_t.len() != bake.media.len()
            || self.ior.len() != bake.media.len()
            || self.roughness.len() != bake.media.len()
            || self.scatter.len() != bake.media.len()
        {
            return bad(format!(
                "sigma_t, ior, roughness and scatter need one entry per medium ({})",
                bake.media.len()
            ));
        }
        for (m, s) in bake.media.iter().zip(&self.scatter) {
            if !(0.0..=1.0).contains(s) {
                return bad(format!(
                    "scatter {s} of medium \"{}\" must be in [0, 1]",
                    m.name
                ));
            }
        }
        for (m, r) in bake.media.iter().zip(&self.roughness) {
            if !(0.0..=1.0).contains(r) {
                return bad(format!(
                    "roughness {r} of medium \"{}\" must be in [0, 1]",
                    m.name
                ));
            }
        }
        for (m, (s, ior)) in bake.media.iter().zip(self.sigma_t.iter().zip(&self.ior)) {
            if s.iter().any(|c| !c.is_finite() || *c < 0.0) {
                return bad(format!(
                    "sigma_t {s:?} of medium \"{}\" must be finite and >= 0",
                    m.name
                ));
            }
            if !(ior.is_finite() && *ior > 0.0) {
                return bad(format!(
                    "ior {ior} of medium \"{}\" must be finite and > 0",
                    m.name
                ));
            }
        }
        Ok(())
    }
}

/// `settings`' camera as a pose in the object's bake frame (`placement`): its hand-placed
/// one, or, for an object turned off the vertical, its orbit camera around `sphere` (the
/// object's, in its bake frame) set in the scene, whose up is the scene's; `None` for the
/// orbit camera of an upright object (framed in its bake frame, whose up is the scene's).
fn posed_in(
    placement: &crate::model::opaque::ObjectPlacement,
    settings: &RenderSettings,
    (centre, radius): (Vec3, f32),
) -> Option<crate::model::view::CameraPose> {
    let pose = settings.camera_pose.or_else(|| {
        (!crate::model::turn::is_upright(placement.turn())).then(|| {
            crate::model::view::CameraPose::orbit(
                settings.camera_dir,
                (placement.scene_point(centre), radius),
                settings.full_size(),
                settings.zoom,
            )
        })
    })?;
    Some(crate::model::view::CameraPose {
        position: placement.point(pose.position.as_dvec3()).as_vec3(),
        forward: placement.direction(pose.forward),
        up: placement.direction(pose.up),
        ..pose
    })
}

/// The widest half-angle of a spot light's own shadow map (its cone), degrees: a wider spot
/// within the scene's bounding sphere takes a point light's cube map.
pub const MAX_SPOT_SHADOW_DEG: f32 = 80.0;

/// Default side of the opaque surfaces' shadow map, texels.
pub const DEFAULT_SHADOW_MAP: u32 = 1024;

/// The uniforms and views of one frame.
#[derive(Clone, Debug)]
pub struct FrameParams {
    /// The camera.
    pub camera: CameraView,
    /// The light camera.
    pub light: LightView,
    /// The light in the object's bake frame (what the passes are lit by).
    pub lamp: Light,
    /// Exactly what the shaders read as `frame`.
    pub frame: FrameUniforms,
    /// Exactly what the shaders read as `media`.
    pub media: MediaUniforms,
    /// The object's bounding sphere (centre, radius): what the camera and the light frame.
    pub object_sphere: (Vec3, f32),
    /// Where the object stands in the scene (`RenderSettings::object_offset`, `object_yaw`,
    /// turning about the sphere's centre): what maps the scene into its bake frame.
    pub placement: crate::model::opaque::ObjectPlacement,
    /// The environment map's directions from the object's bake frame's:
    /// `RenderSettings::env_rotation` undone after the object's turn (identity for neither).
    pub env_from_object: glam::Mat3,
}

impl FrameParams {
    /// The parameters of `settings` for `bake` (validated).
    pub fn new(bake: &vnm_bake::Bake, settings: &RenderSettings) -> Result<Self> {
        settings.validate(bake)?;
        let (centre, radius) = bounding_sphere(&bake.mesh.positions);
        let placement = crate::model::opaque::ObjectPlacement::new(
            settings.object_offset,
            settings.object_turn,
            centre,
        );
        let full = settings.full_size();
        let camera = match posed_in(&placement, settings, (centre, radius)) {
            Some(pose) => CameraView::posed(&pose, full, &[(centre, radius)]),
            None => CameraView::framing_zoomed(
                placement.direction(settings.camera_dir),
                centre,
                radius,
                full.0,
                full.1,
                settings.zoom,
            ),
        }
        .cropped(settings.crop, (settings.width, settings.height));
        let lamp = placement.light(&settings.light);
        let light = match lamp {
            Light::Directional(dir) => LightView::fitted(dir, centre, radius),
            _ => {
                let at = lamp.position().unwrap_or_default();
                LightView::from_point(at, centre, radius).ok_or_else(|| {
                    RenderError::InvalidSettings(format!(
                        "the {} light at {} lies within {} radii of the translucent object's \
                         centre {} (bounding radius {radius}): a light inside an object or at \
                         its surface is not supported; move it out",
                        lamp.type_name(),
                        placement.scene_point(at),
                        crate::model::view::LIGHT_OUTSIDE_RADII,
                        placement.scene_point(centre),
                    ))
                })?
            }
        };
        let (light_type, light_position, spot_axis, spot_scale, spot_offset, light_range) =
            lamp.uniform_terms();
        let mut taps = [Vec4::ZERO; MAX_TAPS as usize];
        for (t, p) in taps
            .iter_mut()
            .zip(crate::model::taps::tap_pattern(settings.taps))
        {
            *t = Vec4::new(p[0], p[1], p[2], 0.0);
        }
        let tap_radius_ndc = settings.radius / light.half_extent;
        let frame = FrameUniforms {
            clip_from_world: camera.clip_from_world,
            light_from_world: light.light_from_world,
            camera_position: camera.position,
            method: settings.method.index(),
            light_dir: light.dir,
            tap_count: settings.taps,
            irradiance: Vec3::from(settings.irradiance),
            tap_radius_ndc,
            light_map_size: UVec2::splat(settings.light_map),
            output_size: UVec2::new(settings.width, settings.height),
            raymarch_steps: settings.raymarch_steps.unwrap_or(0),
            lookup: settings.lookup.index(),
            // A perspective light's kernel is this wide at the object's centre (its clip w; 1
            // under the orthographic camera).
            coverage_level: crate::model::tap_coverage::coverage_level(
                settings.taps,
                tap_radius_ndc / light.ndc(centre).1,
                settings.light_map,
            ),
            // One tap is the delta kernel (as the reference's `--taps 1`): a point tap.
            tap_coverage: (settings.tap_coverage && settings.taps > 1) as u32,
            // No opaque surfaces until `with_opaque` says otherwise: an empty 1x1 map.
            shadow_from_world: light.light_from_world,
            shadow_map_size: 1,
            shadow_bias: 0.0,
            opaque_count: 0,
            _pad0: 0,
            light_position,
            light_type,
            spot_axis,
            spot_scale,
            spot_offset,
            light_range,
            shadow_cube_near: 0.0,
            shadow_cube_far: 0.0,
            light_index: 0,
            _pad1: 0,
            _pad2: 0,
            _pad3: 0,
            taps,
        };
        let mut media = MediaUniforms::zeroed();
        for (i, m) in bake.media.iter().enumerate() {
            let sigma_t = match m.channel {
                Some(_) => Vec3::from(settings.sigma_t[i]),
                None => Vec3::ZERO,
            };
            media.medium[i] = GpuMedium {
                sigma_t,
                ior: settings.ior[i],
                roughness: settings.roughness[i],
                scatter: settings.scatter[i],
                _pad1: 0,
                _pad2: 0,
            };
            if let Some(c) = m.channel {
                media.channel_sigma_t[c as usize] = sigma_t.extend(0.0);
            }
        }
        Ok(Self {
            camera,
            light,
            lamp,
            frame,
            media,
            object_sphere: (centre, radius),
            placement,
            env_from_object: glam::Mat3::from_rotation_y(-settings.env_rotation.to_radians())
                * placement.rotation(),
        })
    }

    /// These parameters with `opaque`'s surfaces in the scene: the shadow map fitted to the
    /// opaque surfaces and the translucent object together, `shadow_map` texels a side.
    /// The camera's depth range reaches over them too. A point light within the scene's
    /// bounding sphere takes a cube map ([`crate::model::cube_shadow`]), a spot light there the
    /// map of its cone (the cube past [`MAX_SPOT_SHADOW_DEG`]).
    pub fn with_opaque(
        mut self,
        opaque: &crate::model::opaque::OpaqueGeometry,
        settings: &RenderSettings,
    ) -> Result<Self> {
        if opaque.materials.is_empty() {
            return Ok(self);
        }
        let shadow_map = settings.shadow_map;
        let (centre, radius) = opaque.scene_sphere;
        let full = settings.full_size();
        self.camera = match posed_in(&self.placement, settings, self.object_sphere) {
            Some(pose) => {
                CameraView::posed(&pose, full, &[self.object_sphere, opaque.scene_sphere])
            }
            None => CameraView::framing_within(
                self.placement.direction(settings.camera_dir),
                self.object_sphere,
                full,
                settings.zoom,
                opaque.scene_sphere,
            ),
        }
        .cropped(settings.crop, (settings.width, settings.height));
        self.frame.clip_from_world = self.camera.clip_from_world;
        let outside = |at: Vec3| LightView::from_point(at, centre, radius);
        let view = match self.lamp {
            Light::Directional(dir) => Some(LightView::fitted(dir, centre, radius)),
            Light::Point { position, .. } => outside(position),
            Light::Spot {
                position,
                axis,
                outer_deg,
                ..
            } => outside(position).or_else(|| {
                // The cone itself (a degree wider), as deep as the scene reaches.
                let half = (outer_deg + 1.0).to_radians();
                let far = position.distance(centre) + radius;
                (outer_deg + 1.0 <= MAX_SPOT_SHADOW_DEG)
                    .then(|| LightView::perspective(position, -axis, half, (1e-2 * radius, far)))
            }),
        };
        self.frame.shadow_map_size = shadow_map;
        match view {
            Some(view) => {
                self.frame.shadow_from_world = view.light_from_world;
                // Directional: world units; point and spot: per unit distance from the light.
                self.frame.shadow_bias = 3.0 * view.half_extent / shadow_map as f32;
            }
            None => {
                // All around the light: the cube, as deep as the scene reaches.
                let far = self.lamp.position().unwrap_or_default().distance(centre) + radius;
                self.frame.shadow_cube_near = 1e-3 * far;
                self.frame.shadow_cube_far = far;
                self.frame.shadow_bias = crate::model::cube_shadow::bias_per_distance(shadow_map);
            }
        }
        self.frame.opaque_count = opaque.materials.len() as u32;
        Ok(self)
    }
}

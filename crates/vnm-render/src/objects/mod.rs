//! A scene of several translucent objects, each with its own bake on a grid fitted to it
//! ([`ObjectsRenderer`]): one [`Renderer`] per object, all looking through one camera.
//!
//! - **Pixels covered, not objects × screen.** The first object's frame covers the whole image
//!   and shades the opaque surfaces and the background; every other object's frame covers only
//!   the window its bounds project into ([`crate::model::view::Crop`]), so its gather, reflect,
//!   environment and see-through work follows the pixels it can cover.
//! - **Light between objects.** Before the frames, each object draws its caster map for each
//!   light (the transmittance of the light's rays through it, where they leave it) into a layer
//!   of one texture array; every object's frame then takes the others' coloured shadows on its
//!   opaque surfaces and ground, on its highlight, and on the light entering it (the tint the
//!   gather weighs its taps by).
//! - **Depth-correct composition** ([`SceneImage`]): each pixel shows the nearest surface any
//!   frame sees.

mod casters;
mod composite;
mod window;

use std::sync::Arc;

pub use crate::model::aov::SceneImage;

use crate::error::{RenderError, Result};
use crate::model::limits::MAX_OBJECTS;
use crate::model::params::RenderSettings;
use crate::model::view::{bounding_sphere, bounds, CameraPose, CameraView};
use crate::renderer::{FrameTimings, Renderer};

/// One translucent object of the scene.
struct SceneObject {
    name: String,
    renderer: Renderer,
    /// Its latest frame was rendered (false: off screen).
    rendered: bool,
}

/// Renders a scene of translucent objects (each its own bake) among opaque surfaces, or of
/// opaque surfaces alone ([`Self::opaque_only`]).
pub struct ObjectsRenderer {
    device: wgpu::Device,
    objects: Vec<SceneObject>,
    /// The scene has no translucent object: `objects` is one frame over
    /// [`vnm_bake::Bake::empty`], which shades the opaque surfaces and the background.
    opaque_only: bool,
    /// The caster maps of the latest frame, a layer per object and light.
    caster_maps: Option<wgpu::Texture>,
    /// Every object takes the settings' light map ([`Self::fixed_light_maps`]).
    fixed_light_maps: bool,
    /// The depth target [`Self::display`] composes the layers under, and its size.
    layer_depth: Option<(wgpu::TextureView, (u32, u32))>,
}

impl ObjectsRenderer {
    /// Uploads each object's bake (`(name, bake)`, 1 to [`MAX_OBJECTS`] of them).
    pub fn new(
        device: wgpu::Device,
        queue: wgpu::Queue,
        objects: Vec<(String, Arc<vnm_bake::Bake>)>,
    ) -> Result<Self> {
        if objects.is_empty() || objects.len() > MAX_OBJECTS {
            return Err(RenderError::InvalidSettings(format!(
                "{} translucent objects: a scene holds 1 to {MAX_OBJECTS}",
                objects.len()
            )));
        }
        let objects = objects
            .into_iter()
            .map(|(name, bake)| {
                Ok(SceneObject {
                    name,
                    renderer: Renderer::new(device.clone(), queue.clone(), bake)?,
                    rendered: false,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            device,
            objects,
            opaque_only: false,
            caster_maps: None,
            fixed_light_maps: false,
            layer_depth: None,
        })
    }

    /// A scene of no translucent object: one frame over `nothing`, the bake of no object
    /// spanning the opaque surfaces ([`vnm_bake::Bake::around`]), whose every pass runs with
    /// no object pixels; it shades the opaque surfaces ([`Self::set_opaque`]) and the
    /// background as the first object's frame does. The orbit camera frames the bake's bounds;
    /// [`Self::names`] lists no object, and `object_id` indexes the surfaces from 0. Refused
    /// for a bake that holds a medium.
    pub fn opaque_only(
        device: wgpu::Device,
        queue: wgpu::Queue,
        nothing: Arc<vnm_bake::Bake>,
    ) -> Result<Self> {
        if !nothing.is_empty() {
            return Err(RenderError::InvalidSettings(format!(
                "a scene of opaque surfaces only takes the bake of no object, not one of {} media",
                nothing.media.len()
            )));
        }
        Ok(Self {
            objects: vec![SceneObject {
                name: String::new(),
                renderer: Renderer::new(device.clone(), queue, nothing)?,
                rendered: false,
            }],
            device,
            opaque_only: true,
            caster_maps: None,
            fixed_light_maps: false,
            layer_depth: None,
        })
    }

    /// Whether the scene has no translucent object ([`Self::opaque_only`]).
    pub fn is_opaque_only(&self) -> bool {
        self.opaque_only
    }

    /// Whether every object takes the settings' light map (`on`), or one sized to its window
    /// on screen and its grid ([`object_light_map`], the default).
    pub fn fixed_light_maps(&mut self, on: bool) {
        self.fixed_light_maps = on;
    }

    /// The translucent objects' names, in scene order (none for [`Self::opaque_only`]).
    pub fn names(&self) -> impl Iterator<Item = &str> {
        let count = self.translucent_count();
        self.objects.iter().take(count).map(|o| o.name.as_str())
    }

    /// How many translucent objects (0 for [`Self::opaque_only`], whose one frame
    /// [`Self::len`] counts).
    pub fn translucent_count(&self) -> usize {
        if self.opaque_only {
            0
        } else {
            self.objects.len()
        }
    }

    /// Object `k`'s renderer (its bake, its latest frame, its settings).
    pub fn renderer(&self, k: usize) -> Option<&Renderer> {
        self.objects.get(k).map(|o| &o.renderer)
    }

    /// Object `k`'s renderer, to render it alone (a scene of one object renders through its
    /// renderer exactly as without [`ObjectsRenderer`]).
    pub fn renderer_mut(&mut self, k: usize) -> Option<&mut Renderer> {
        self.objects.get_mut(k).map(|o| &mut o.renderer)
    }

    /// How many frames it renders, a renderer each: one per translucent object, or the one
    /// frame of [`Self::opaque_only`].
    pub fn len(&self) -> usize {
        self.objects.len()
    }

    /// Whether there are no frames (never: [`Self::new`] takes at least one object, and
    /// [`Self::opaque_only`] has its one frame).
    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }

    /// Every buffer and texture the objects' renderers hold on the GPU, and the caster maps.
    pub fn gpu_resources(&self) -> Vec<crate::gpu::resources::GpuResource> {
        let mut all: Vec<_> = self
            .objects
            .iter()
            .flat_map(|o| o.renderer.gpu_resources())
            .collect();
        if let Some(maps) = &self.caster_maps {
            all.push(crate::gpu::resources::GpuResource::texture(
                "caster maps",
                maps,
            ));
        }
        all
    }

    /// Every object's renderer, to set what [`Renderer`] sets per object (table builds,
    /// timestamps, light-map reuse).
    pub fn renderers_mut(&mut self) -> impl Iterator<Item = &mut Renderer> {
        self.objects.iter_mut().map(|o| &mut o.renderer)
    }

    /// The opaque surfaces around the objects, for every object's frame.
    pub fn set_opaque(&mut self, surfaces: &[vnm_bake::OpaqueSurface]) -> Result<()> {
        for o in &mut self.objects {
            o.renderer.set_opaque(surfaces)?;
        }
        Ok(())
    }

    /// The environment every frame reflects and shows.
    pub fn set_environment(&mut self, env: &crate::model::env_prefilter::PrefilteredEnv) {
        for o in &mut self.objects {
            o.renderer.set_environment(env);
        }
    }

    /// Renders a frame: `settings[k]` is object `k`'s (its media, placement, method; the
    /// camera, size, lights and switches are the first's for all). Each object casts its
    /// coloured shadow on the others, then each renders its frame, the first over the whole
    /// image and the others over their windows; the pass times are summed over the objects.
    pub fn render(&mut self, settings: &[RenderSettings]) -> Result<FrameTimings> {
        if settings.len() != self.objects.len() {
            return Err(RenderError::InvalidSettings(format!(
                "{} settings for {} objects",
                settings.len(),
                self.objects.len()
            )));
        }
        let bakes: Vec<(&vnm_bake::Bake, &RenderSettings)> = self
            .objects
            .iter()
            .zip(settings)
            .map(|(o, s)| (o.renderer.bake().as_ref(), s))
            .collect();
        let pose = scene_camera(&bakes)
            .ok_or_else(|| RenderError::InvalidSettings("a frame of no object".into()))?;
        let full = settings[0].full_size();
        let clip_from_scene = CameraView::posed(&pose, full, &[]).clip_from_world;
        let framed: Vec<Option<RenderSettings>> = self
            .objects
            .iter()
            .zip(settings)
            .enumerate()
            .map(|(k, (o, s))| {
                // The first's lights light every frame.
                let mut s = RenderSettings {
                    camera_pose: Some(pose),
                    crop: None,
                    ..s.lit_as(&settings[0])
                };
                (s.width, s.height) = full;
                let bake = o.renderer.bake();
                let placement = crate::model::opaque::ObjectPlacement::new(
                    s.object_offset,
                    s.object_turn,
                    bounding_sphere(&bake.mesh.positions).0,
                );
                let window = window::object_window(
                    bounds(&bake.mesh.positions).unwrap_or_default(),
                    placement.scene_from_object(),
                    clip_from_scene,
                    full,
                );
                if !self.fixed_light_maps {
                    let across = window.map_or(0, |(_, w, h)| w.max(h));
                    s.light_map = object_light_map(across, bake, s.light_map);
                }
                if k == 0 {
                    return Some(s);
                }
                let (crop, w, h) = window?;
                (s.width, s.height, s.crop) = (w, h, Some(crop));
                Some(s)
            })
            .collect();
        let mut timings = FrameTimings::default();
        if self.objects.len() > 1 {
            // An object off screen still casts, with the light map of its grid.
            let casting: Vec<RenderSettings> = framed
                .iter()
                .zip(settings)
                .zip(&self.objects)
                .map(|((f, s), o)| {
                    f.clone().unwrap_or_else(|| RenderSettings {
                        light_map: match self.fixed_light_maps {
                            true => s.light_map,
                            false => object_light_map(0, o.renderer.bake(), s.light_map),
                        },
                        ..s.clone()
                    })
                })
                .collect();
            merge_timings(&mut timings, self.cast_shadows(&casting)?);
        }
        // Several objects draw their light maps for their caster maps each frame.
        let mut reused = self.objects.len() == 1;
        for (o, s) in self.objects.iter_mut().zip(&framed) {
            o.rendered = s.is_some();
            if let Some(s) = s {
                let t = o.renderer.render(s)?;
                reused &= t.light_reused;
                merge_timings(&mut timings, t);
            }
        }
        timings.light_reused = reused;
        Ok(timings)
    }

    /// Every object's caster maps for every light (object `k` lit as `settings[k]` says), then
    /// each object's frame set to receive the others'; the passes' times summed over the
    /// objects.
    fn cast_shadows(&mut self, settings: &[RenderSettings]) -> Result<FrameTimings> {
        let objects = self.objects.len();
        let lights = settings[0].lights().count();
        let side = settings
            .iter()
            .map(|s| crate::model::limits::caster_side(s.light_map))
            .max()
            .unwrap_or(1);
        let layers = (objects * lights) as u32;
        let fits = self
            .caster_maps
            .as_ref()
            .is_some_and(|m| m.width() == side && m.depth_or_array_layers() == layers);
        if !fits {
            self.caster_maps = Some(crate::gpu::casters::caster_array(
                &self.device,
                side,
                layers,
            ));
        }
        let maps = self.caster_maps.clone().expect("made above");
        let mut sources = Vec::with_capacity(objects);
        let mut timings = FrameTimings::default();
        for (k, (o, s)) in self.objects.iter_mut().zip(settings).enumerate() {
            let (cast, times) = o
                .renderer
                .render_casters(s, &maps, |light| casters::layer(light, k, objects))?;
            sources.push(cast);
            merge_timings(&mut timings, times);
        }
        for (k, o) in self.objects.iter_mut().enumerate() {
            o.renderer
                .set_casters(&casters::casters_for(k, &sources), &maps);
        }
        Ok(timings)
    }

    /// Draws the latest frames into `target`, a [`crate::DISPLAY_FORMAT`] view of the scene's
    /// `size`, as the display pass draws one object's frame: each object's frame a layer in its
    /// window, under one depth target, so that each pixel shows the nearest surface any frame
    /// sees, as [`Self::read_image`] composes them on the CPU (the first frame's opaque surfaces
    /// and background, the others' objects). The light maps' views and the difference view
    /// show the radiance.
    pub fn display(
        &mut self,
        settings: &crate::model::display::DisplaySettings,
        target: &wgpu::TextureView,
        size: (u32, u32),
    ) -> Result<()> {
        let depth = self.layer_depth(size);
        // Every layer's depth on one scale: past the farthest object, the opaque surfaces
        // farther still clamp (only the base layer holds them).
        let reach = self
            .objects
            .iter()
            .filter_map(|o| o.renderer.last_frame())
            .map(|(_, p)| p.frame.camera_position.distance(p.object_sphere.0) + p.object_sphere.1)
            .fold(0.0f32, f32::max);
        let depth_scale = 1.0 / reach.max(f32::MIN_POSITIVE);
        for (k, o) in self.objects.iter_mut().enumerate() {
            if k > 0 && !o.rendered {
                continue;
            }
            let origin = o
                .renderer
                .last_frame()
                .and_then(|(s, _)| s.crop)
                .map_or((0, 0), |c| (c.x, c.y));
            o.renderer
                .display_layer(settings, target, (k == 0, origin), depth_scale, &depth)?;
        }
        Ok(())
    }

    /// The depth target of [`Self::display`] at `size`, made again when the size changes.
    fn layer_depth(&mut self, size: (u32, u32)) -> wgpu::TextureView {
        if let Some((view, at)) = &self.layer_depth {
            if *at == size {
                return view.clone();
            }
        }
        let view = Renderer::layer_depth_target(&self.device, size);
        self.layer_depth = Some((view.clone(), size));
        view
    }

    /// The latest frame as one image: per pixel the nearest surface of any object's frame.
    pub fn read_image(&self) -> Result<SceneImage> {
        let base = self.objects[0].renderer.read_camera_frame()?;
        let mut others = Vec::new();
        for (k, o) in self.objects.iter().enumerate().skip(1) {
            if !o.rendered {
                continue;
            }
            others.push((k, o.renderer.read_camera_frame()?));
        }
        Ok(composite::composite(
            &base,
            &others,
            self.translucent_count(),
        ))
    }
}

/// The camera of a scene of `objects` (each its bake and settings) in the scene: the first's
/// hand-placed pose, or the orbit camera of the first's settings around every object's
/// bounding sphere as the settings place them (the scene's framing follows its objects, as
/// one object's camera follows it); `None` for no object. The bake of no object
/// ([`vnm_bake::Bake::empty`], alone) is framed as [`Renderer`] frames one object: the orbit
/// camera around its own sphere, so `vnm render` and the viewer frame opaque surfaces alike.
pub fn scene_camera(objects: &[(&vnm_bake::Bake, &RenderSettings)]) -> Option<CameraPose> {
    let first = objects.first()?.1;
    if let Some(pose) = first.camera_pose {
        return Some(pose);
    }
    if let [(bake, s)] = objects {
        if bake.is_empty() {
            let (centre, radius) = bounding_sphere(&bake.mesh.positions);
            return Some(CameraPose::orbit(
                s.camera_dir,
                (centre + s.object_offset, radius),
                s.full_size(),
                s.zoom,
            ));
        }
    }
    let (mut lo, mut hi) = (glam::Vec3::splat(f32::INFINITY), glam::Vec3::NEG_INFINITY);
    for (bake, s) in objects {
        let (centre, radius) = bounding_sphere(&bake.mesh.positions);
        let at = centre + s.object_offset;
        lo = lo.min(at - glam::Vec3::splat(radius));
        hi = hi.max(at + glam::Vec3::splat(radius));
    }
    let sphere = bounding_sphere(&[lo.to_array(), hi.to_array()]);
    Some(CameraPose::orbit(
        first.camera_dir,
        sphere,
        first.full_size(),
        first.zoom,
    ))
}

/// The smallest light map an object in a scene of several takes, texels a side.
pub const MIN_OBJECT_LIGHT_MAP: u32 = 128;

/// The light map of an object `across` pixels wide on screen (0 off screen) in a scene of
/// several: two texels per pixel and per voxel of its grid's longest side, a power of two from
/// [`MIN_OBJECT_LIGHT_MAP`] up to `requested` (the settings' light map): the light passes of a
/// small object cost what it covers (docs/DECISIONS.md, "Scenes of several translucent objects").
pub fn object_light_map(across: u32, bake: &vnm_bake::Bake, requested: u32) -> u32 {
    let grid = bake.grid.dims.into_iter().max().unwrap_or(1);
    (2 * across.max(grid))
        .next_power_of_two()
        .max(MIN_OBJECT_LIGHT_MAP)
        .min(requested)
}

/// Adds `more`'s pass times to `sum`'s (summing a pass of the same name) and keeps the first
/// table builds and traces either reports (`light_reused` is the caller's).
fn merge_timings(sum: &mut FrameTimings, more: FrameTimings) {
    crate::graph::add_times(&mut sum.passes, more.passes);
    sum.timing = more.timing;
    sum.tau_table_build = sum.tau_table_build.or(more.tau_table_build);
    sum.cell_table_build = sum.cell_table_build.or(more.cell_table_build);
    sum.view_paths_trace = sum.view_paths_trace.or(more.view_paths_trace);
    sum.traced_taps = sum.traced_taps.or(more.traced_taps);
}

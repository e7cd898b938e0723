//! Everything the side panel tunes, in the units it shows, and how it becomes the renderer's
//! [`RenderSettings`] and the display's [`DisplaySettings`]. None of it needs a re-bake.

use std::path::PathBuf;

use vnm_render::{DisplayMode, DisplaySettings, Lookup, Method, RenderSettings};

use super::orbit::OrbitCamera;
use crate::args::AzEl;
use crate::method::RenderMethod;

/// Largest render scale: 2 renders 2x2 samples per view pixel, which the view's linear filter
/// averages (supersampling).
pub(crate) const MAX_RENDER_SCALE: f32 = 2.0;

/// Largest density on the slider, per scene unit.
pub(crate) const MAX_DENSITY: f32 = 1e4;
/// Long side of the viewer's CPU reference, pixels (small: it is computed while you wait).
const REFERENCE_SIZE: u32 = 128;
/// Taps of the viewer's CPU reference (fewer than `vnm render`'s, for the same reason).
const REFERENCE_TAPS: u32 = 256;

/// Splits `rgb` into a colour whose largest component is 1 and that component (negative and
/// non-finite components count as 0; all zero gives white and 0).
pub(crate) fn split_colour(rgb: [f32; 3]) -> ([f32; 3], f32) {
    let clean = rgb.map(|c| if c.is_finite() { c.max(0.0) } else { 0.0 });
    let top = clean.iter().copied().fold(0.0f32, f32::max);
    if top > 0.0 {
        (clean.map(|c| c / top), top)
    } else {
        ([1.0; 3], 0.0)
    }
}

/// Where one object of the scene is moved to (no re-bake).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Placement {
    /// The object's name: the scene file's stem for the translucent object, the surface's
    /// name for an opaque one.
    pub(crate) name: String,
    /// Whether it is a translucent object (the scene's translucent objects come first, in
    /// order).
    pub(crate) translucent: bool,
    /// Its translation, scene units.
    pub(crate) offset: [f32; 3],
    /// Its turn about its centre: degrees about x, then y, then z (`vnm_render::model::turn`).
    pub(crate) turn: [f32; 3],
}

/// `p`'s turn, its non-finite degrees (a field being typed) as 0.
fn finite_turn(p: &Placement) -> [f32; 3] {
    p.turn.map(|d| if d.is_finite() { d } else { 0.0 })
}

/// One non-void medium: `sigma_t = colour * density`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct MediumControl {
    /// The translucent object whose bake holds it (0 in a scene of one).
    pub(crate) object: usize,
    /// Index into that bake's media (painter's order).
    pub(crate) index: usize,
    /// Name from the scene.
    pub(crate) name: String,
    /// Relative extinction per channel, largest component 1 (linear RGB).
    pub(crate) colour: [f32; 3],
    /// Extinction of the largest channel, per scene unit.
    pub(crate) density: f32,
    /// Index of refraction.
    pub(crate) ior: f32,
    /// Perceptual surface roughness in [0, 1] (the reflection's GGX lobe).
    pub(crate) roughness: f32,
    /// How light leaves it, in [0, 1]: 1 the VNM term, 0 seen through.
    pub(crate) scatter: f32,
}

impl MediumControl {
    /// Splits `sigma_t` into a colour with largest component 1 and that component.
    pub(crate) fn set_sigma_t(&mut self, sigma_t: [f32; 3]) {
        let (colour, density) = split_colour(sigma_t);
        self.colour = colour;
        self.density = density.min(MAX_DENSITY);
    }

    /// `colour * density`, per scene unit.
    pub(crate) fn sigma_t(&self) -> [f32; 3] {
        self.colour
            .map(|c| (c * self.density).max(0.0))
            .map(|c| if c.is_finite() { c } else { 0.0 })
    }
}

/// What the view compares the frame against.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) enum Compare {
    /// No comparison.
    #[default]
    Off,
    /// The same frame with `raymarch` on the GPU.
    Raymarch,
    /// The converged CPU reference, computed on demand at low resolution.
    Reference,
}

impl Compare {
    /// Every choice, in the panel's order.
    pub(crate) const ALL: [Compare; 3] = [Compare::Off, Compare::Raymarch, Compare::Reference];

    /// The method compared against, if any.
    pub(crate) const fn method(self) -> Option<RenderMethod> {
        match self {
            Compare::Off => None,
            Compare::Raymarch => Some(RenderMethod::Gpu(Method::Raymarch)),
            Compare::Reference => Some(RenderMethod::Reference),
        }
    }

    /// The name a user types: `off`, or the name of the method compared against.
    pub(crate) const fn name(self) -> &'static str {
        match self.method() {
            None => "off",
            Some(m) => m.name(),
        }
    }
}

vnm_bake::spelled_by_name!(pub(crate) Compare: "comparison");

/// The debug views the panel and `--set view=` offer: every [`DisplayMode`] but the
/// difference, which a comparison ([`Compare`]) turns on.
pub(crate) fn debug_views() -> impl Iterator<Item = DisplayMode> {
    DisplayMode::ALL
        .into_iter()
        .filter(|v| *v != DisplayMode::Difference)
}

/// Every tunable value of the app.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Controls {
    /// One entry per non-void medium.
    pub(crate) media: Vec<MediumControl>,
    /// Where each object is moved to: the translucent object first, then the opaque surfaces
    /// in the renderer's order (filled in by the viewer when a scene loads).
    pub(crate) placements: Vec<Placement>,
    /// Directional, point or spot.
    pub(crate) lamp: Lamp,
    /// A scene file's cameras by name ([`Self::camera_choice`] picks one).
    pub(crate) scene_cameras: Vec<(String, vnm_render::CameraPose)>,
    /// The scene camera looked through; `None`: the orbit camera.
    pub(crate) camera_choice: Option<usize>,
    /// The frame's other lights with their RGB strength (a scene file's after its first, and
    /// those kept in the panel), rendered as given with the one the panel edits.
    pub(crate) other_lights: Vec<(vnm_render::Light, [f32; 3])>,
    /// A directional light's direction.
    pub(crate) light: AzEl,
    /// Irradiance (directional) or intensity (point, spot) of the light, times its colour.
    pub(crate) light_intensity: f32,
    /// Light colour (linear RGB), multiplied by the intensity.
    pub(crate) light_colour: [f32; 3],
    /// Add the surface reflection of the light to the transmission.
    pub(crate) reflect: bool,
    /// Follow the camera through the media that do not scatter fully.
    pub(crate) see_through: bool,
    /// Add the environment's reflection.
    pub(crate) environment: bool,
    /// Show the environment behind the object (off: the flat background).
    pub(crate) background: bool,
    /// Rotation of the environment about the vertical axis, degrees.
    pub(crate) env_rotation: f32,
    /// Draw the ground plane with the object's coloured shadow.
    pub(crate) ground: bool,
    /// The environment file wanted (`None`: the built-in studio); the viewer loads it and, when
    /// it cannot, puts back the one it has and reports the error in `env_error`.
    pub(crate) env_file: Option<PathBuf>,
    /// The panel's environment path field.
    pub(crate) env_text: String,
    /// Why the latest environment file could not be loaded (shown in the panel).
    pub(crate) env_error: Option<String>,
    /// Gather method.
    pub(crate) method: Method,
    /// `vnm`'s LUT lookup.
    pub(crate) lookup: Lookup,
    /// Comparison for the difference view.
    pub(crate) compare: Compare,
    /// Gather taps.
    pub(crate) taps: u32,
    /// Weigh each tap by the share of its kernel cell on the object (`RenderSettings::tap_coverage`).
    pub(crate) tap_coverage: bool,
    /// Kernel radius, world units.
    pub(crate) radius: f32,
    /// The first object's voxel edge (what `radius` is measured against for the others).
    pub(crate) first_voxel: f32,
    /// Light-map side, texels.
    pub(crate) light_map: u32,
    /// The display: exposure, the debug view (its `mode`; the difference view is chosen by
    /// `compare`), the difference and heat-map scales.
    pub(crate) display: DisplaySettings,
    /// Render resolution relative to the view's physical pixels (above 1: supersampled).
    pub(crate) render_scale: f32,
    /// Long side of the CPU reference image, pixels.
    pub(crate) reference_size: u32,
    /// Taps of the CPU reference's dense kernel.
    pub(crate) reference_taps: u32,
    /// Measure each pass (waits for the GPU after each).
    pub(crate) timed: bool,
    /// Re-render every frame.
    pub(crate) continuous: bool,
    /// Progressive frames: a cheap preview while anything moves, the full-quality frame once
    /// still (`crate::app::progressive`).
    pub(crate) progressive: bool,
}

/// What kind of light the viewer renders and, for a point or spot light, where.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Lamp {
    /// Its kind.
    pub(crate) kind: LampKind,
    /// A point or spot light's position, scene units.
    pub(crate) position: [f32; 3],
    /// A spot's axis, the direction it shines.
    pub(crate) axis: [f32; 3],
    /// A spot's cone half-angles, degrees: inner (full light), outer (none past it).
    pub(crate) cone_deg: [f32; 2],
    /// Distance past which it gives no light (a scene file's `range`).
    pub(crate) range: Option<f32>,
}

/// The kinds of light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum LampKind {
    /// Parallel light from [`Controls::light`].
    Directional,
    /// Light from [`Lamp::position`].
    Point,
    /// A cone from [`Lamp::position`] along [`Lamp::axis`].
    Spot,
}

impl LampKind {
    /// Every kind, in the order the panel lists them.
    pub(crate) const ALL: [LampKind; 3] = [LampKind::Directional, LampKind::Point, LampKind::Spot];

    /// Its name in the panel and in `--set light.type=`.
    pub(crate) fn name(self) -> &'static str {
        match self {
            LampKind::Directional => "directional",
            LampKind::Point => "point",
            LampKind::Spot => "spot",
        }
    }
}

impl Lamp {
    /// A directional lamp; were it turned into a point or spot light, that light would stand
    /// three radii out from the sphere `(centre, radius)` towards `towards`, aimed at its
    /// centre with a 20°/30° cone.
    pub(crate) fn directional(towards: glam::Vec3, (centre, radius): (glam::Vec3, f32)) -> Self {
        Self {
            kind: LampKind::Directional,
            position: (centre + towards * (3.0 * radius)).to_array(),
            axis: (-towards).to_array(),
            cone_deg: [20.0, 30.0],
            range: None,
        }
    }

    /// The renderer's light for this lamp, `direction` the directional light's.
    pub(crate) fn light(&self, direction: glam::Vec3) -> vnm_render::Light {
        let position = glam::Vec3::from(self.position);
        let [inner, outer] = self.cone_deg;
        match self.kind {
            LampKind::Directional => vnm_render::Light::Directional(direction),
            LampKind::Point => vnm_render::Light::Point {
                position,
                range: self.range,
            },
            LampKind::Spot => vnm_render::Light::Spot {
                position,
                axis: glam::Vec3::from(self.axis).normalize_or(-glam::Vec3::Y),
                inner_deg: inner.clamp(0.0, outer),
                outer_deg: outer,
                range: self.range,
            },
        }
    }
}

impl Controls {
    /// The light the panel edits and its RGB strength.
    pub(crate) fn edited_light(&self) -> (vnm_render::Light, [f32; 3]) {
        let strength = self
            .light_colour
            .map(|c| (c * self.light_intensity).max(0.0));
        (self.lamp.light(self.light.direction()), strength)
    }

    /// Keeps a copy of the edited light among the other lights (the panel's "add"); nothing
    /// past [`vnm_render::MAX_LIGHTS`] in all.
    pub(crate) fn keep_light(&mut self) {
        if 1 + self.other_lights.len() < vnm_render::MAX_LIGHTS {
            self.other_lights.push(self.edited_light());
        }
    }

    /// Edits other light `i` (the edited one takes its place among them).
    pub(crate) fn edit_light(&mut self, i: usize) {
        let Some(&(light, strength)) = self.other_lights.get(i) else {
            return;
        };
        self.other_lights[i] = self.edited_light();
        self.take_light((light, strength));
    }

    /// Removes other light `i`.
    pub(crate) fn remove_light(&mut self, i: usize) {
        if i < self.other_lights.len() {
            self.other_lights.remove(i);
        }
    }

    /// Takes `light` with its RGB strength (a scene file's) as the edited light: its kind,
    /// place, colour and intensity.
    pub(crate) fn take_light(&mut self, (light, strength): (vnm_render::Light, [f32; 3])) {
        (self.light_colour, self.light_intensity) = split_colour(strength);
        self.lamp.kind = LampKind::ALL
            .into_iter()
            .find(|k| k.name() == light.type_name())
            .unwrap_or(LampKind::Directional);
        if let vnm_render::Light::Directional(d) = light {
            self.light = AzEl::from_direction(d);
        }
        if let Some(p) = light.position() {
            self.lamp.position = p.to_array();
        }
        if let Some(a) = light.axis() {
            self.lamp.axis = a.to_array();
        }
        if let Some(cone) = light.cone_deg() {
            self.lamp.cone_deg = cone;
        }
        self.lamp.range = light.range();
    }

    /// Controls for a scene of one translucent object (`bake`; see [`Self::for_bakes`]).
    #[cfg(test)]
    pub(crate) fn for_bake(bake: &vnm_bake::Bake, previous: Option<&Controls>) -> Self {
        Self::for_bakes(&[bake], previous)
    }

    /// Controls for a scene of translucent objects, each its bake (one for most scenes): the
    /// media of all of them, the renderer's defaults ([`RenderSettings::new`] of the first:
    /// light, kernel, light map) and the display's ([`DisplaySettings::default`]); light,
    /// method, view and quality settings carry over from `previous` (the scene loaded before).
    pub(crate) fn for_bakes(bakes: &[&vnm_bake::Bake], previous: Option<&Controls>) -> Self {
        let bake = bakes[0];
        let defaults = RenderSettings::new(bake);
        let light = AzEl::from_direction(defaults.light.towards(glam::Vec3::ZERO));
        let (light_colour, light_intensity) = split_colour(defaults.irradiance);
        let media = bakes
            .iter()
            .enumerate()
            .flat_map(|(object, bake)| {
                bake.media
                    .iter()
                    .enumerate()
                    .map(move |(index, m)| (object, index, m))
            })
            .filter(|(_, _, m)| m.channel.is_some())
            .map(|(object, index, m)| {
                let mut c = MediumControl {
                    object,
                    index,
                    name: m.name.clone(),
                    colour: [1.0; 3],
                    density: 0.0,
                    ior: if m.ior.is_finite() && m.ior > 0.0 {
                        m.ior
                    } else {
                        vnm_bake::DEFAULT_IOR
                    },
                    roughness: if (0.0..=1.0).contains(&m.roughness) {
                        m.roughness
                    } else {
                        vnm_bake::DEFAULT_ROUGHNESS
                    },
                    scatter: if (0.0..=1.0).contains(&m.scatter) {
                        m.scatter
                    } else {
                        vnm_bake::DEFAULT_SCATTER
                    },
                };
                c.set_sigma_t(m.sigma_t);
                c
            })
            .collect();
        let sphere = vnm_render::model::view::bounding_sphere(&bake.mesh.positions);
        let fresh = Self {
            media,
            placements: Vec::new(),
            lamp: Lamp::directional(light.direction(), sphere),
            other_lights: Vec::new(),
            scene_cameras: Vec::new(),
            camera_choice: None,
            light,
            light_intensity,
            light_colour,
            reflect: defaults.reflect,
            see_through: true,
            environment: true,
            background: true,
            env_rotation: 0.0,
            ground: true,
            env_file: None,
            env_text: String::new(),
            env_error: None,
            method: defaults.method,
            // The most accurate lookup; its table is built on a worker thread (the smooth lookup
            // meanwhile), so the light slider does not wait for it.
            lookup: Lookup::Cells,
            compare: Compare::Off,
            taps: defaults.taps,
            tap_coverage: defaults.tap_coverage,
            radius: defaults.radius,
            first_voxel: bake.grid.voxel_size as f32,
            light_map: defaults.light_map,
            display: DisplaySettings::default(),
            render_scale: 1.0,
            reference_size: REFERENCE_SIZE,
            reference_taps: REFERENCE_TAPS,
            timed: defaults.timed,
            continuous: false,
            progressive: true,
        };
        match previous {
            Some(p) => Self {
                media: fresh.media,
                placements: fresh.placements,
                // Where a point or spot light stands depends on the scene.
                lamp: fresh.lamp,
                other_lights: fresh.other_lights,
                scene_cameras: fresh.scene_cameras,
                camera_choice: fresh.camera_choice,
                radius: fresh.radius,
                first_voxel: fresh.first_voxel,
                ..p.clone()
            },
            None => fresh,
        }
    }

    /// The placement of the object named `name`.
    pub(crate) fn placement_mut(&mut self, name: &str) -> Option<&mut Placement> {
        self.placements.iter_mut().find(|p| p.name == name)
    }

    /// The medium named `name`.
    pub(crate) fn medium_mut(&mut self, name: &str) -> Option<&mut MediumControl> {
        self.media.iter_mut().find(|m| m.name == name)
    }

    /// The renderer's settings for a `width x height` frame seen from `camera`.
    pub(crate) fn render_settings(
        &self,
        bake: &vnm_bake::Bake,
        camera: &OrbitCamera,
        width: u32,
        height: u32,
    ) -> RenderSettings {
        self.object_settings(0, bake, camera, (width, height))
    }

    /// [`Self::render_settings`] of translucent object `object` (its `bake`) in a scene of
    /// several: its media and its placement; the kernel radius its bake's voxel where the
    /// first's is not asked for.
    pub(crate) fn object_settings(
        &self,
        object: usize,
        bake: &vnm_bake::Bake,
        camera: &OrbitCamera,
        (width, height): (u32, u32),
    ) -> RenderSettings {
        let mut s = RenderSettings::new(bake);
        s.width = width.max(1);
        s.height = height.max(1);
        s.camera_dir = camera.direction();
        s.zoom = camera.zoom;
        s.camera_pose = self
            .camera_choice
            .and_then(|i| self.scene_cameras.get(i))
            .map(|(_, pose)| *pose);
        (s.light, s.irradiance) = self.edited_light();
        s.extra_lights = self.other_lights.clone();
        s.method = self.method;
        s.reflect = self.reflect;
        s.see_through = self.see_through;
        s.environment = self.environment;
        s.background = self.background;
        s.ground = self.ground;
        s.env_rotation = if self.env_rotation.is_finite() {
            self.env_rotation
        } else {
            0.0
        };
        s.lookup = self.lookup;
        s.taps = self.taps;
        s.tap_coverage = self.tap_coverage;
        s.radius = self.radius.max(0.0);
        s.light_map = self.light_map;
        s.timed = self.timed;
        let offset = |p: &Placement| {
            let v = glam::Vec3::from(p.offset);
            if v.is_finite() {
                v
            } else {
                glam::Vec3::ZERO
            }
        };
        if let Some(placed) = self.placements.iter().filter(|p| p.translucent).nth(object) {
            s.object_offset = offset(placed);
            s.object_turn = finite_turn(placed);
        }
        let opaque: Vec<&Placement> = self.placements.iter().filter(|p| !p.translucent).collect();
        s.opaque_offsets = opaque.iter().map(|p| offset(p)).collect();
        s.opaque_turns = opaque.iter().map(|p| finite_turn(p)).collect();
        if object > 0 {
            // The kernel's radius in voxels: the first object's radius in its voxels, in this
            // one's (a radius of one voxel is one voxel of each).
            let first_voxel = self.first_voxel.max(f32::MIN_POSITIVE);
            s.radius = self.radius.max(0.0) / first_voxel * bake.grid.voxel_size as f32;
        }
        for m in self.media.iter().filter(|m| m.object == object) {
            if let (Some(sigma), Some(ior), Some(roughness), Some(scatter)) = (
                s.sigma_t.get_mut(m.index),
                s.ior.get_mut(m.index),
                s.roughness.get_mut(m.index),
                s.scatter.get_mut(m.index),
            ) {
                *sigma = m.sigma_t();
                *ior = m.ior;
                *roughness = m.roughness.clamp(0.0, 1.0);
                *scatter = m.scatter.clamp(0.0, 1.0);
            }
        }
        s
    }

    /// The display's settings; the difference view whenever a comparison is on.
    pub(crate) fn display_settings(&self) -> DisplaySettings {
        DisplaySettings {
            mode: if self.compare == Compare::Off {
                self.display.mode
            } else {
                DisplayMode::Difference
            },
            ..self.display
        }
    }

    /// Exposure in stops (the display's factor is `2^ev`).
    pub(crate) fn exposure_ev(&self) -> f32 {
        self.display.exposure.log2()
    }

    /// Sets the exposure in stops.
    pub(crate) fn set_exposure_ev(&mut self, ev: f32) {
        self.display.exposure = ev.exp2();
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A small bake of the code-built cube with a cavity.
    pub(crate) fn tiny_bake() -> vnm_bake::Bake {
        let options = vnm_bake::BakeOptions {
            res: 8,
            ..Default::default()
        };
        vnm_bake::bake(&vnm_bake::scenes::cube_cavity(true), &options).expect("bake")
    }

    #[test]
    fn lights_are_added_edited_and_removed_and_all_render() {
        let bake = tiny_bake();
        let mut c = Controls::for_bake(&bake, None);
        let camera = OrbitCamera::default();
        // A point light, kept; then the edited one turned into a spot elsewhere.
        c.lamp.kind = LampKind::Point;
        c.keep_light();
        c.lamp.kind = LampKind::Spot;
        c.lamp.position = [0.0, 0.3, 0.0];
        c.lamp.axis = [0.0, -1.0, 0.0];
        let s = c.render_settings(&bake, &camera, 32, 32);
        assert_eq!(s.light.type_name(), "spot");
        assert_eq!(s.extra_lights.len(), 1);
        assert_eq!(s.extra_lights[0].0.type_name(), "point");
        // The cell table is the first light's, whatever its kind.
        assert_eq!(s.lookup, Lookup::Cells);
        s.validate(&bake).expect("valid settings");
        // Editing the kept one swaps it with the edited spot.
        c.edit_light(0);
        let s = c.render_settings(&bake, &camera, 32, 32);
        assert_eq!(s.light.type_name(), "point");
        assert_eq!(s.extra_lights[0].0.type_name(), "spot");
        c.remove_light(0);
        assert!(c
            .render_settings(&bake, &camera, 32, 32)
            .extra_lights
            .is_empty());
        // No more than the renderer takes.
        for _ in 0..20 {
            c.keep_light();
        }
        assert_eq!(1 + c.other_lights.len(), vnm_render::MAX_LIGHTS);
    }

    #[test]
    fn defaults_are_the_renderers_and_the_displays() {
        let bake = tiny_bake();
        let c = Controls::for_bake(&bake, None);
        let expected = RenderSettings::new(&bake);
        let s = c.render_settings(
            &bake,
            &OrbitCamera::default(),
            expected.width,
            expected.height,
        );
        let towards = |s: &RenderSettings| s.light.towards(glam::Vec3::ZERO);
        assert!(towards(&s).distance(towards(&expected)) < 1e-6, "{s:?}");
        assert_eq!(s.lookup, Lookup::Cells);
        assert_eq!(
            RenderSettings {
                light: expected.light,
                // The app shows the environment, its reflection and the ground by default, and
                // takes the cell table's lookup (the renderer's default is the smooth one).
                environment: false,
                background: false,
                ground: false,
                lookup: expected.lookup,
                ..s
            },
            expected
        );
        assert_eq!(c.display_settings(), DisplaySettings::default());
        assert_eq!(
            Compare::ALL.map(|c| c.to_string().parse::<Compare>()),
            Compare::ALL.map(Ok)
        );
        assert!(debug_views().all(|v| v != DisplayMode::Difference));
    }

    #[test]
    fn sigma_t_round_trips_through_colour_and_density() {
        let mut m = MediumControl {
            object: 0,
            index: 0,
            name: "jelly".into(),
            colour: [1.0; 3],
            density: 0.0,
            ior: 1.4,
            roughness: 0.2,
            scatter: 1.0,
        };
        m.set_sigma_t([18.0, 24.0, 36.0]);
        assert_eq!(m.density, 36.0);
        let s = m.sigma_t();
        assert!(
            (s[0] - 18.0).abs() < 1e-4 && (s[2] - 36.0).abs() < 1e-4,
            "{s:?}"
        );
        m.set_sigma_t([0.0, f32::NAN, -1.0]);
        assert_eq!((m.density, m.colour), (0.0, [1.0; 3]));
    }
}

//! Everything the side panel tunes, in the units it shows, and how it becomes the renderer's
//! [`RenderSettings`] and the display's [`DisplaySettings`]. None of it needs a re-bake.

use vnm_render::{direction_from_az_el, DisplayMode, DisplaySettings, Method, RenderSettings};

use super::orbit::OrbitCamera;

/// Largest density on the slider, per scene unit.
pub(crate) const MAX_DENSITY: f32 = 1e4;

/// One non-void medium: `sigma_t = colour * density`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct MediumControl {
    /// Index into the bake's media (painter's order).
    pub(crate) index: usize,
    /// Name from the scene.
    pub(crate) name: String,
    /// Relative extinction per channel, largest component 1 (linear RGB).
    pub(crate) colour: [f32; 3],
    /// Extinction of the largest channel, per scene unit.
    pub(crate) density: f32,
    /// Index of refraction.
    pub(crate) ior: f32,
}

impl MediumControl {
    /// Splits `sigma_t` into a colour with largest component 1 and that component.
    pub(crate) fn set_sigma_t(&mut self, sigma_t: [f32; 3]) {
        let clean = sigma_t.map(|c| if c.is_finite() { c.max(0.0) } else { 0.0 });
        let density = clean.iter().copied().fold(0.0f32, f32::max);
        if density > 0.0 {
            self.colour = clean.map(|c| c / density);
            self.density = density.min(MAX_DENSITY);
        } else {
            self.colour = [1.0; 3];
            self.density = 0.0;
        }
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

/// Every tunable value of the app.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Controls {
    /// One entry per non-void medium.
    pub(crate) media: Vec<MediumControl>,
    /// Light azimuth, degrees.
    pub(crate) light_azimuth_deg: f32,
    /// Light elevation, degrees.
    pub(crate) light_elevation_deg: f32,
    /// Irradiance scale of the light.
    pub(crate) light_intensity: f32,
    /// Light colour (linear RGB), multiplied by the intensity.
    pub(crate) light_colour: [f32; 3],
    /// Gather method.
    pub(crate) method: Method,
    /// Comparison for the difference view.
    pub(crate) compare: Compare,
    /// Gather taps.
    pub(crate) taps: u32,
    /// Kernel radius, world units.
    pub(crate) radius: f32,
    /// Light-map side, texels.
    pub(crate) light_map: u32,
    /// Exposure in stops (factor `2^ev`).
    pub(crate) exposure_ev: f32,
    /// The debug view (radiance when none).
    pub(crate) view: DisplayMode,
    /// Exposed luminance difference at full colour.
    pub(crate) difference_scale: f32,
    /// Mean tau at the top of the heat map.
    pub(crate) tau_max: f32,
    /// Render resolution relative to the view's physical pixels.
    pub(crate) render_scale: f32,
    /// Long side of the CPU reference image, pixels.
    pub(crate) reference_size: u32,
    /// Taps of the CPU reference's dense kernel.
    pub(crate) reference_taps: u32,
    /// Measure each pass (waits for the GPU after each).
    pub(crate) timed: bool,
    /// Re-render every frame.
    pub(crate) continuous: bool,
}

impl Controls {
    /// Controls for `bake`: its media and the renderer's defaults; light, method, view and
    /// quality settings carry over from `previous` (the scene loaded before).
    pub(crate) fn for_bake(bake: &vnm_bake::Bake, previous: Option<&Controls>) -> Self {
        let defaults = RenderSettings::new(bake);
        let media = bake
            .media
            .iter()
            .enumerate()
            .filter(|(_, m)| m.channel.is_some())
            .map(|(index, m)| {
                let mut c = MediumControl {
                    index,
                    name: m.name.clone(),
                    colour: [1.0; 3],
                    density: 0.0,
                    ior: if m.ior.is_finite() && m.ior > 0.0 {
                        m.ior
                    } else {
                        vnm_bake::DEFAULT_IOR
                    },
                };
                c.set_sigma_t(m.sigma_t);
                c
            })
            .collect();
        let fresh = Self {
            media,
            light_azimuth_deg: 200.0,
            light_elevation_deg: 30.0,
            light_intensity: std::f32::consts::PI,
            light_colour: [1.0; 3],
            method: defaults.method,
            compare: Compare::Off,
            taps: defaults.taps,
            radius: defaults.radius,
            light_map: defaults.light_map,
            exposure_ev: 0.0,
            view: DisplayMode::Radiance,
            difference_scale: 0.1,
            tau_max: 8.0,
            render_scale: 1.0,
            reference_size: 128,
            reference_taps: 256,
            timed: true,
            continuous: false,
        };
        match previous {
            Some(p) => Self {
                media: fresh.media,
                radius: fresh.radius,
                ..p.clone()
            },
            None => fresh,
        }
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
        let mut s = RenderSettings::new(bake);
        s.width = width.max(1);
        s.height = height.max(1);
        s.camera_dir = camera.direction();
        s.zoom = camera.zoom;
        s.light_dir = direction_from_az_el(self.light_azimuth_deg, self.light_elevation_deg);
        s.irradiance = self
            .light_colour
            .map(|c| (c * self.light_intensity).max(0.0));
        s.method = self.method;
        s.taps = self.taps;
        s.radius = self.radius.max(0.0);
        s.light_map = self.light_map;
        s.timed = self.timed;
        for m in &self.media {
            if let (Some(sigma), Some(ior)) = (s.sigma_t.get_mut(m.index), s.ior.get_mut(m.index)) {
                *sigma = m.sigma_t();
                *ior = m.ior;
            }
        }
        s
    }

    /// The display's settings; the difference view whenever a comparison is on.
    pub(crate) fn display_settings(&self) -> DisplaySettings {
        DisplaySettings {
            mode: if self.compare == Compare::Off {
                self.view
            } else {
                DisplayMode::Difference
            },
            exposure: self.exposure_ev.exp2(),
            difference_scale: self.difference_scale,
            tau_max: self.tau_max,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigma_t_round_trips_through_colour_and_density() {
        let mut m = MediumControl {
            index: 0,
            name: "jelly".into(),
            colour: [1.0; 3],
            density: 0.0,
            ior: 1.4,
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

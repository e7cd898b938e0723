//! What the display shows and how: the view (radiance or a debug view), exposure and tone map,
//! and the CPU twins of the display's colour maps, so that a legend drawn by a UI matches the
//! image.

use crate::model::tonemap::ToneMap;

crate::model::names::named_enum! {
    /// What the display pass shows.
    #[derive(Default)]
    pub enum DisplayMode: "view" {
        /// Tone-mapped radiance: reflection + transmission.
        #[default]
        Radiance = (0, "radiance"),
        /// The light pass's irradiance map `E / pi` (light's view, fitted as a square).
        IrradianceMap = (1, "irradiance"),
        /// The Voxel Number Map in false colour (light's view).
        Vnm = (2, "vnm"),
        /// The surface id `s_out` of every visible point in false colour (magenta: none found).
        SurfaceIds = (3, "ids"),
        /// Heat map of the kernel-weighted mean tau (mean of r, g, b), 0 to `tau_max`.
        TauHeatMap = (4, "tau"),
        /// Exposed luminance of the transmission term minus the comparison image's, blue
        /// (darker) to red (brighter).
        Difference = (5, "difference"),
    }
}

/// Per-frame parameters of the display pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplaySettings {
    /// What to show.
    pub mode: DisplayMode,
    /// Linear factor applied to radiance before the tone-mapping curve.
    pub exposure: f32,
    /// The tone-mapping curve of the radiance view.
    pub tone_map: ToneMap,
    /// Exposed luminance difference shown in full colour (difference view).
    pub difference_scale: f32,
    /// Mean tau at the top of the heat map.
    pub tau_max: f32,
}

impl Default for DisplaySettings {
    fn default() -> Self {
        Self {
            mode: DisplayMode::Radiance,
            exposure: 1.0,
            tone_map: ToneMap::default(),
            difference_scale: 0.1,
            tau_max: 8.0,
        }
    }
}

/// CPU twin of `heat_colour` in shaders/display.wgsl: the inferno colour map, sRGB in [0, 1].
pub fn heat_colour(t: f32) -> [f32; 3] {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    const C: [[f32; 3]; 7] = [
        [0.000_218_940_37, 0.001_651_004_6, -0.019_480_898],
        [0.106_513_42, 0.563_956_44, 3.932_712_4],
        [11.602_493, -3.972_854, -15.942_394],
        [-41.703_995, 17.436_4, 44.354_145],
        [77.162_94, -33.402_36, -81.807_31],
        [-71.319_43, 32.626_064, 73.209_52],
        [25.131_126, -12.242_669, -23.070_325],
    ];
    [0, 1, 2].map(|k| {
        C.iter()
            .rev()
            .fold(0.0f32, |acc, c| acc * t + c[k])
            .clamp(0.0, 1.0)
    })
}

/// CPU twin of `diverging_colour` in shaders/display.wgsl: blue (-1) to light grey (0) to red
/// (+1), sRGB in [0, 1].
pub fn diverging_colour(t: f32) -> [f32; 3] {
    let t = if t.is_finite() {
        t.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let mid = [0.866, 0.866, 0.866];
    let (end, f) = if t < 0.0 {
        ([0.231, 0.298, 0.753], -t)
    } else {
        ([0.706, 0.016, 0.149], t)
    };
    [0, 1, 2].map(|k| mid[k] + (end[k] - mid[k]) * f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_maps_span_their_ends() {
        let lo = heat_colour(0.0);
        let hi = heat_colour(1.0);
        assert!(lo.iter().all(|c| *c < 0.05), "{lo:?}");
        assert!(hi[0] > 0.9 && hi[1] > 0.9, "{hi:?}");
        assert_eq!(heat_colour(f32::NAN), heat_colour(0.0));
        assert_eq!(diverging_colour(0.0), [0.866; 3]);
        assert!(diverging_colour(-1.0)[2] > 0.7);
        assert!(diverging_colour(1.0)[0] > 0.7);
    }
}

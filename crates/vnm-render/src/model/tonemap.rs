//! Linear HDR radiance to display values: exposure, a tone-mapping curve ([`ToneMap`]) and the
//! sRGB encoding, for PNG files here and, mirrored in shaders/display.wgsl, for the viewer.

/// Background of pixels the object does not cover (sRGB 8-bit).
pub const BACKGROUND: [u8; 3] = [24, 24, 28];

crate::model::names::named_enum! {
    /// How exposed linear radiance becomes a display value in [0, 1].
    #[derive(Default)]
    pub enum ToneMap: "tone map" {
        /// Khronos PBR Neutral ([`pbr_neutral`]): linear up to 0.76, then a smooth shoulder
        /// towards white that keeps hues.
        #[default]
        Neutral = (0, "neutral"),
        /// `exposure * L` clamped to [0, 1]: no curve, so the linear ratios below white are
        /// kept (for comparisons with images made before the curve existed).
        Clip = (1, "clip"),
    }
}

/// The sRGB transfer function of a linear value in [0, 1].
pub fn srgb_encode(linear: f32) -> f32 {
    let c = if linear.is_finite() {
        linear.clamp(0.0, 1.0)
    } else {
        0.0
    };
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// The Khronos PBR Neutral tone mapper (Khronos 3D Commerce, 2024, reference GLSL
/// `PBRNeutralToneMapping`), of linear RGB >= 0: below a peak of 0.76 it only lifts the darkest
/// channel's toe, above it compresses the peak towards 1 and desaturates a little. The output
/// is in [0, 1]; NaN and negative input count as 0.
pub fn pbr_neutral(rgb: [f32; 3]) -> [f32; 3] {
    const START_COMPRESSION: f32 = 0.8 - 0.04;
    const DESATURATION: f32 = 0.15;
    let mut c = rgb.map(|v| if v.is_nan() { 0.0 } else { v.max(0.0) });
    let x = c[0].min(c[1]).min(c[2]);
    let offset = if x < 0.08 { x - 6.25 * x * x } else { 0.04 };
    c = c.map(|v| v - offset);
    let peak = c[0].max(c[1]).max(c[2]);
    if peak < START_COMPRESSION {
        return c.map(|v| v.clamp(0.0, 1.0));
    }
    if !peak.is_finite() {
        return [1.0; 3];
    }
    let d = 1.0 - START_COMPRESSION;
    let new_peak = 1.0 - d * d / (peak + d - START_COMPRESSION);
    c = c.map(|v| v * (new_peak / peak));
    let g = 1.0 - 1.0 / (DESATURATION * (peak - new_peak) + 1.0);
    c.map(|v| (v + (new_peak - v) * g).clamp(0.0, 1.0))
}

/// `exposure * rgb` through `curve`: a linear display value in [0, 1] per channel (before the
/// sRGB encoding). Mirrors `tone_map` in shaders/display.wgsl.
pub fn tone_map(rgb: [f32; 3], exposure: f32, curve: ToneMap) -> [f32; 3] {
    let exposed = rgb.map(|v| v * exposure);
    match curve {
        ToneMap::Neutral => pbr_neutral(exposed),
        ToneMap::Clip => exposed.map(|v| {
            if v.is_finite() {
                v.clamp(0.0, 1.0)
            } else {
                0.0
            }
        }),
    }
}

/// Tone-maps `radiance` (alpha = coverage) to RGBA8 sRGB with `exposure` and `curve`, over
/// [`BACKGROUND`]. The display pass draws the same numbers (tested to within one 8-bit step).
pub fn to_srgb8(radiance: &[[f32; 4]], exposure: f32, curve: ToneMap) -> Vec<u8> {
    to_srgb8_over(radiance, None, exposure, curve)
}

/// [`to_srgb8`] over a per-pixel `background` when given (see
/// [`crate::model::frame_data::FrameData::background`]): its rgb radiance (the environment and the ground),
/// tone-mapped like the object, over the flat [`BACKGROUND`] with weight alpha.
pub fn to_srgb8_over(
    radiance: &[[f32; 4]],
    background: Option<&[[f32; 4]]>,
    exposure: f32,
    curve: ToneMap,
) -> Vec<u8> {
    let mut out = Vec::with_capacity(radiance.len() * 4);
    let flat = BACKGROUND.map(|c| srgb_decode(c as f32 / 255.0));
    for (i, p) in radiance.iter().enumerate() {
        // Coverage: 0 or 1 for a plain frame, a fraction on the edges of a supersampled one,
        // whose RGB is then the mean over the covered and uncovered samples.
        let coverage = if p[3].is_finite() {
            p[3].clamp(0.0, 1.0)
        } else {
            0.0
        };
        let behind = |out: &mut Vec<u8>, weight: Option<(f32, [f32; 3])>| {
            let b = match background.and_then(|b| b.get(i)) {
                Some(b) => {
                    let t = tone_map([b[0], b[1], b[2]], exposure, curve);
                    let a = b[3].clamp(0.0, 1.0);
                    [0, 1, 2].map(|c| flat[c] + (t[c] - flat[c]) * a)
                }
                None => flat,
            };
            match weight {
                None => {
                    if background.is_some() {
                        out.extend(b.map(|c| (srgb_encode(c) * 255.0 + 0.5) as u8));
                    } else {
                        out.extend_from_slice(&BACKGROUND);
                    }
                }
                Some((c, o)) => {
                    for (o, b) in o.iter().zip(b) {
                        let mixed = c * o + (1.0 - c) * b;
                        out.push((srgb_encode(mixed) * 255.0 + 0.5) as u8);
                    }
                }
            }
        };
        if coverage >= 1.0 - 1e-6 {
            for c in tone_map([p[0], p[1], p[2]], exposure, curve) {
                out.push((srgb_encode(c) * 255.0 + 0.5) as u8);
            }
        } else if coverage <= 1e-6 {
            behind(&mut out, None);
        } else {
            // The covered samples' mean, tone-mapped, over the background in linear light.
            let object = tone_map([p[0], p[1], p[2]].map(|c| c / coverage), exposure, curve);
            behind(&mut out, Some((coverage, object)));
        }
        out.push(255);
    }
    out
}

/// The inverse of [`srgb_encode`], of an sRGB value in [0, 1].
pub fn srgb_decode(encoded: f32) -> f32 {
    if encoded <= 0.040_45 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_encodes_ends_and_nan() {
        let clip = |p: [f32; 4]| to_srgb8(&[p], 1.0, ToneMap::Clip);
        assert_eq!(clip([0.0, 1.0, 2.0, 1.0]), vec![0, 255, 255, 255]);
        assert_eq!(clip([f32::NAN, 0.0, 0.0, 1.0])[0], 0);
        assert_eq!(&clip([1.0, 1.0, 1.0, 0.0])[..3], &BACKGROUND);
        // Half covered (a supersampled edge): white over the background, mixed in linear light.
        let half = clip([0.5, 0.5, 0.5, 0.5]);
        let bg = srgb_decode(BACKGROUND[0] as f32 / 255.0);
        let expected = (srgb_encode(0.5 + 0.5 * bg) * 255.0 + 0.5) as u8;
        assert_eq!(half[0], expected);
        assert!((srgb_decode(srgb_encode(0.3)) - 0.3).abs() < 1e-6);
    }

    #[test]
    fn neutral_matches_the_reference_formula() {
        // Below the shoulder: the identity minus the toe offset (x - 6.25 x^2 for a darkest
        // channel x < 0.08, else 0.04).
        let [r, g, b] = pbr_neutral([0.5, 0.3, 0.02]);
        let offset = 0.02 - 6.25 * 0.02 * 0.02;
        assert!((r - (0.5 - offset)).abs() < 1e-7 && (g - (0.3 - offset)).abs() < 1e-7);
        assert!((b - (0.02 - offset)).abs() < 1e-7);
        assert_eq!(pbr_neutral([0.0; 3]), [0.0; 3]);
        // Grey 1 (offset 0.04, peak 0.96): new peak 1 - 0.24^2 / 0.44, desaturation is moot
        // for grey.
        let expected = 1.0 - 0.24 * 0.24 / (0.96 + 0.24 - 0.76);
        let [r, g, b] = pbr_neutral([1.0; 3]);
        assert!(
            (r - expected).abs() < 1e-6 && r == g && g == b,
            "{r} vs {expected}"
        );
        // Monotonic, bounded, white at infinity, no NaN.
        let mut last = -1.0;
        for i in 0..2000 {
            let v = pbr_neutral([i as f32 * 0.01; 3])[0];
            assert!(v >= last && (0.0..=1.0).contains(&v), "{i}: {v}");
            last = v;
        }
        assert_eq!(pbr_neutral([f32::INFINITY, 1.0, 0.0]), [1.0; 3]);
        assert_eq!(pbr_neutral([f32::NAN, -1.0, 0.0]), [0.0; 3]);
        assert!(pbr_neutral([1e30, 0.0, 0.0]).iter().all(|c| c.is_finite()));
    }

    #[test]
    fn neutral_keeps_the_hue_order_of_bright_colours() {
        let [r, g, b] = tone_map([4.0, 2.0, 1.0], 1.0, ToneMap::Neutral);
        assert!(r > g && g > b && r <= 1.0, "{r} {g} {b}");
    }
}

//! Linear HDR radiance to 8-bit sRGB for PNG.

/// Background of pixels the object does not cover (sRGB 8-bit).
pub const BACKGROUND: [u8; 3] = [24, 24, 28];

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

/// Tone-maps `radiance` (alpha = coverage) to RGBA8 sRGB: `exposure * L` clamped to [0, 1]
/// (no curve, so the PNG keeps the linear ratios below white), over [`BACKGROUND`].
pub fn to_srgb8(radiance: &[[f32; 4]], exposure: f32) -> Vec<u8> {
    let mut out = Vec::with_capacity(radiance.len() * 4);
    for p in radiance {
        if p[3] > 0.5 {
            for c in &p[..3] {
                out.push((srgb_encode(c * exposure) * 255.0 + 0.5) as u8);
            }
        } else {
            out.extend_from_slice(&BACKGROUND);
        }
        out.push(255);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encodes_ends_and_nan() {
        assert_eq!(
            to_srgb8(&[[0.0, 1.0, 2.0, 1.0]], 1.0),
            vec![0, 255, 255, 255]
        );
        assert_eq!(to_srgb8(&[[f32::NAN, 0.0, 0.0, 1.0]], 1.0)[0], 0);
        assert_eq!(&to_srgb8(&[[1.0, 1.0, 1.0, 0.0]], 1.0)[..3], &BACKGROUND);
    }
}

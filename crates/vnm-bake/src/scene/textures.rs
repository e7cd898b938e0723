//! Base-colour textures of opaque surfaces: the decoded image (sRGB-encoded RGBA8, as glTF and
//! MTL files hold them) and, per vertex of the surface's mesh, where it lies on the image.
//!
//! Texture coordinates follow glTF: `(0, 0)` is the image's top-left corner, `u` to the right,
//! `v` down (an OBJ's `vt`, whose `v` runs up, is turned at import). Texels are looked up
//! bilinearly in linear colour ([`TextureImage::sample`]): the CPU reference's side of what the
//! GPU samples, at the finest level.

use std::sync::Arc;

/// How a texture coordinate outside [0, 1] maps into the image (glTF's sampler wrap modes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TextureWrap {
    /// The image tiles (glTF's default).
    #[default]
    Repeat,
    /// The image tiles, every other copy mirrored.
    MirroredRepeat,
    /// The edge texels stretch outwards.
    ClampToEdge,
}

impl TextureWrap {
    /// `t` (a coordinate in image widths) folded into [0, 1].
    pub fn fold(self, t: f32) -> f32 {
        match self {
            TextureWrap::Repeat => t - t.floor(),
            TextureWrap::MirroredRepeat => {
                let m = t - 2.0 * (t * 0.5).floor();
                if m > 1.0 {
                    2.0 - m
                } else {
                    m
                }
            }
            TextureWrap::ClampToEdge => t.clamp(0.0, 1.0),
        }
    }

    /// The number the GPU's shaders know it by (`TEXTURE_WRAP_*` in `opaque_texture.wgsl`).
    pub fn code(self) -> u32 {
        match self {
            TextureWrap::Repeat => 0,
            TextureWrap::MirroredRepeat => 1,
            TextureWrap::ClampToEdge => 2,
        }
    }
}

/// A decoded base-colour image.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureImage {
    /// Where it came from (a file path, or `glTF image N`), for messages.
    pub source: String,
    /// Width in texels, at least 1.
    pub width: u32,
    /// Height in texels, at least 1.
    pub height: u32,
    /// `width * height` texels, rows from the top, 4 bytes each: sRGB-encoded RGB and an alpha
    /// that is not used (opaque surfaces are drawn opaque).
    pub pixels: Vec<u8>,
    /// Wrap along `u` and along `v`.
    pub wrap: [TextureWrap; 2],
}

impl TextureImage {
    /// An image of `width x height` RGBA8 texels; `None` when the sizes do not match.
    pub fn new(
        source: String,
        width: u32,
        height: u32,
        pixels: Vec<u8>,
        wrap: [TextureWrap; 2],
    ) -> Option<Self> {
        let texels = (width as usize).checked_mul(height as usize)?;
        (width > 0 && height > 0 && pixels.len() == texels * 4).then_some(Self {
            source,
            width,
            height,
            pixels,
            wrap,
        })
    }

    /// The linear RGB of texel `(x, y)`.
    pub fn texel(&self, x: u32, y: u32) -> [f32; 3] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        [0, 1, 2].map(|c| srgb_to_linear(self.pixels[i + c]))
    }

    /// The linear RGB at texture coordinate `uv`, bilinear between texel centres after the wrap
    /// (what a GPU sampler gives at the finest level): the neighbours of an edge texel are
    /// across the edge for a repeating image, the edge texel itself otherwise.
    pub fn sample(&self, uv: [f32; 2]) -> [f32; 3] {
        let (w, h) = (self.width as f32, self.height as f32);
        let x = self.wrap[0].fold(uv[0]) * w - 0.5;
        let y = self.wrap[1].fold(uv[1]) * h - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let index = |t: f32, n: u32, wrap: TextureWrap| {
            let t = t as i64;
            if wrap == TextureWrap::Repeat {
                t.rem_euclid(n as i64) as u32
            } else {
                t.clamp(0, n as i64 - 1) as u32
            }
        };
        let at = |x: f32, y: f32| {
            self.texel(
                index(x, self.width, self.wrap[0]),
                index(y, self.height, self.wrap[1]),
            )
        };
        let corners = [
            (at(x0, y0), (1.0 - fx) * (1.0 - fy)),
            (at(x0 + 1.0, y0), fx * (1.0 - fy)),
            (at(x0, y0 + 1.0), (1.0 - fx) * fy),
            (at(x0 + 1.0, y0 + 1.0), fx * fy),
        ];
        let mut out = [0.0f32; 3];
        for (c, weight) in corners {
            for k in 0..3 {
                out[k] += c[k] * weight;
            }
        }
        out
    }
}

/// The sRGB transfer function's inverse for an 8-bit code (IEC 61966-2-1).
pub fn srgb_to_linear(code: u8) -> f32 {
    let c = code as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A base-colour texture laid over an opaque surface: it multiplies the material's base colour.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceTexture {
    /// The image (shared by every surface that uses it).
    pub image: Arc<TextureImage>,
    /// Per vertex of the surface's mesh, its texture coordinate.
    pub uvs: Vec<[f32; 2]>,
}

impl SurfaceTexture {
    /// The texture coordinate at barycentric `(u, v)` of triangle `t` (vertex indices), as
    /// the rasterizer interpolates it.
    pub fn uv_at(&self, t: [u32; 3], [u, v]: [f64; 2]) -> [f32; 2] {
        let [a, b, c] = t.map(|i| self.uvs[i as usize]);
        let w = [1.0 - u - v, u, v].map(|x| x as f32);
        [0, 1].map(|k| a[k] * w[0] + b[k] * w[1] + c[k] * w[2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker() -> TextureImage {
        // 2x2: black, white / white, black.
        let pixels = [0u8, 255, 255, 0]
            .iter()
            .flat_map(|&c| [c, c, c, 255])
            .collect();
        TextureImage::new("checker".into(), 2, 2, pixels, [TextureWrap::Repeat; 2]).unwrap()
    }

    #[test]
    fn samples_texel_centres_exactly_and_blends_between() {
        let t = checker();
        assert_eq!(t.sample([0.25, 0.25]), [0.0; 3]);
        assert_eq!(t.sample([0.75, 0.25]), [1.0; 3]);
        // Halfway between a black and a white centre along u.
        let mid = t.sample([0.5, 0.25]);
        assert!((mid[0] - 0.5).abs() < 1e-6, "{mid:?}");
        // Repeat: one image width over is the same texel.
        assert_eq!(t.sample([1.25, -0.75]), [0.0; 3]);
        // At the edge a repeating image blends with its far side, a clamped one does not.
        let edge = t.sample([0.0, 0.25]);
        assert!((edge[0] - 0.5).abs() < 1e-6, "{edge:?}");
        let mut clamped = t.clone();
        clamped.wrap = [TextureWrap::ClampToEdge; 2];
        assert_eq!(clamped.sample([0.0, 0.25]), [0.0; 3]);
    }

    #[test]
    fn wrap_modes_fold_as_gltf_says() {
        assert!((TextureWrap::Repeat.fold(1.25) - 0.25).abs() < 1e-6);
        assert!((TextureWrap::Repeat.fold(-0.25) - 0.75).abs() < 1e-6);
        assert!((TextureWrap::MirroredRepeat.fold(1.25) - 0.75).abs() < 1e-6);
        assert!((TextureWrap::MirroredRepeat.fold(-0.25) - 0.25).abs() < 1e-6);
        assert_eq!(TextureWrap::ClampToEdge.fold(1.5), 1.0);
        assert_eq!(TextureWrap::ClampToEdge.fold(-0.5), 0.0);
    }

    #[test]
    fn srgb_codes_decode_to_linear() {
        assert_eq!(srgb_to_linear(0), 0.0);
        assert_eq!(srgb_to_linear(255), 1.0);
        assert!((srgb_to_linear(188) - 0.5029).abs() < 1e-3);
    }

    #[test]
    fn mismatched_pixels_are_refused() {
        assert!(
            TextureImage::new("x".into(), 2, 2, vec![0; 15], [TextureWrap::Repeat; 2]).is_none()
        );
        assert!(TextureImage::new("x".into(), 0, 2, vec![], [TextureWrap::Repeat; 2]).is_none());
    }
}

//! The opaque surfaces' base-colour textures as the GPU holds them: every image in a layer of one
//! square texture array (sRGB-encoded RGBA8, a full mip chain averaged in linear colour), and
//! per surface the word the camera pass reads to find its layer and wrap.
//!
//! The side is the largest image's, rounded up to a power of two, at most [`MAX_TEXTURE_SIDE`]
//! and halved while the array would pass [`MAX_TEXTURE_BYTES`]; an image of another size is
//! resampled to it (a triangle filter in linear colour, the image crate's). Texture coordinates
//! need no change: a layer is its image, stretched.

use std::sync::Arc;

use vnm_bake::{srgb_to_linear, TextureImage};

use crate::model::gpu_data::NO_TEXTURE;

/// The largest side of a texture layer.
pub const MAX_TEXTURE_SIDE: u32 = 2048;

/// The most bytes the texture array may take, its mip levels included.
pub const MAX_TEXTURE_BYTES: u64 = 256 << 20;

/// The texture array's contents, ready to upload.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureLayers {
    /// Width and height of level 0.
    pub side: u32,
    /// Number of layers (at least 1: a white texel stands in without any image).
    pub layers: u32,
    /// Per mip level, from the finest, every layer's RGBA8 texels, layer after layer.
    pub levels: Vec<Vec<u8>>,
}

/// The side of the layers for `images` (1 without any).
pub fn layer_side(images: &[Arc<TextureImage>]) -> u32 {
    let Some(largest) = images.iter().map(|i| i.width.max(i.height)).max() else {
        return 1;
    };
    let mut side = largest.next_power_of_two().min(MAX_TEXTURE_SIDE);
    while side > 1 && array_bytes(side, images.len() as u64) > MAX_TEXTURE_BYTES {
        side /= 2;
    }
    side
}

/// Bytes of `layers` layers of side `side` with their mip chains (4/3 of level 0, rounded up).
fn array_bytes(side: u32, layers: u64) -> u64 {
    (side as u64 * side as u64 * 4 * layers * 4).div_ceil(3)
}

/// The number of mip levels of a square texture of side `side`.
pub fn mip_levels(side: u32) -> u32 {
    32 - side.max(1).leading_zeros()
}

/// The layers of `images` (one white texel without any).
pub fn texture_layers(images: &[Arc<TextureImage>]) -> TextureLayers {
    if images.is_empty() {
        return TextureLayers {
            side: 1,
            layers: 1,
            levels: vec![vec![255; 4]],
        };
    }
    let side = layer_side(images);
    let mut levels: Vec<Vec<u8>> = vec![Vec::new(); mip_levels(side) as usize];
    for image in images {
        let mut level = linear_layer(image, side);
        let mut level_side = side;
        for out in &mut levels {
            out.extend(level.iter().flat_map(|c| encode(*c)));
            if level_side > 1 {
                level = halve(&level, level_side);
                level_side /= 2;
            }
        }
    }
    TextureLayers {
        side,
        layers: images.len() as u32,
        levels,
    }
}

/// Per surface, the camera pass's word: `layer | wrap_u << 16 | wrap_v << 24`, or
/// [`NO_TEXTURE`]; one [`NO_TEXTURE`] without any surface (a binding is never empty).
pub fn texture_words(surface_textures: &[Option<usize>], images: &[Arc<TextureImage>]) -> Vec<u32> {
    let words: Vec<u32> = surface_textures
        .iter()
        .map(|t| match t {
            Some(layer) => {
                let [u, v] = images[*layer].wrap.map(|w| w.code());
                *layer as u32 | u << 16 | v << 24
            }
            None => NO_TEXTURE,
        })
        .collect();
    if words.is_empty() {
        vec![NO_TEXTURE]
    } else {
        words
    }
}

/// `image` in linear RGBA at `side x side`.
fn linear_layer(image: &TextureImage, side: u32) -> Vec<[f32; 4]> {
    let linear: Vec<f32> = image
        .pixels
        .chunks_exact(4)
        .flat_map(|t| {
            [
                srgb_to_linear(t[0]),
                srgb_to_linear(t[1]),
                srgb_to_linear(t[2]),
                t[3] as f32 / 255.0,
            ]
        })
        .collect();
    let Some(buffer) = image::ImageBuffer::<image::Rgba<f32>, Vec<f32>>::from_raw(
        image.width,
        image.height,
        linear,
    ) else {
        // `TextureImage::new` checked the size; a white layer if it was built otherwise.
        return vec![[1.0; 4]; (side * side) as usize];
    };
    let buffer = if (image.width, image.height) == (side, side) {
        buffer
    } else {
        image::imageops::resize(&buffer, side, side, image::imageops::FilterType::Triangle)
    };
    buffer.pixels().map(|p| p.0).collect()
}

/// The next mip level of `level` (side `side`, even): the mean of each 2x2 block.
fn halve(level: &[[f32; 4]], side: u32) -> Vec<[f32; 4]> {
    let (side, half) = (side as usize, side as usize / 2);
    (0..half * half)
        .map(|i| {
            let (x, y) = (i % half * 2, i / half * 2);
            let block = [
                level[y * side + x],
                level[y * side + x + 1],
                level[(y + 1) * side + x],
                level[(y + 1) * side + x + 1],
            ];
            [0, 1, 2, 3].map(|c| block.iter().map(|t| t[c]).sum::<f32>() * 0.25)
        })
        .collect()
}

/// The linear colour of an sRGB-encoded RGBA8 word (red lowest; [`srgb8_code`]), as
/// `srgb8_to_linear` in common.wgsl decodes it.
pub fn srgb8_to_linear(code: u32) -> glam::Vec3 {
    let [r, g, b, _] = code.to_le_bytes();
    glam::Vec3::new(srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b))
}

/// Linear `rgb` as one sRGB-encoded RGBA8 word, red in the lowest byte and alpha 255 (as WGSL's
/// `pack4x8unorm` packs; `srgb8_to_linear` in common.wgsl reads it): white is `u32::MAX`.
pub fn srgb8_code(rgb: glam::Vec3) -> u32 {
    u32::from_le_bytes(encode([rgb.x, rgb.y, rgb.z, 1.0]))
}

/// Linear RGBA as sRGB-encoded RGBA8 (alpha linear).
fn encode(c: [f32; 4]) -> [u8; 4] {
    let srgb = |x: f32| {
        let x = x.clamp(0.0, 1.0);
        let e = if x <= 0.003_130_8 {
            x * 12.92
        } else {
            1.055 * x.powf(1.0 / 2.4) - 0.055
        };
        (e * 255.0).round() as u8
    };
    [
        srgb(c[0]),
        srgb(c[1]),
        srgb(c[2]),
        (c[3].clamp(0.0, 1.0) * 255.0).round() as u8,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use vnm_bake::TextureWrap;

    fn image(width: u32, height: u32, code: u8) -> Arc<TextureImage> {
        let pixels = vec![code; (width * height * 4) as usize];
        Arc::new(
            TextureImage::new("t".into(), width, height, pixels, [TextureWrap::Repeat; 2]).unwrap(),
        )
    }

    #[test]
    fn a_power_of_two_image_is_its_own_layer_to_the_bit() {
        let mut pixels = Vec::new();
        for i in 0..16u8 {
            pixels.extend([i * 16, 255 - i * 16, i, 255]);
        }
        let t = Arc::new(
            TextureImage::new("q".into(), 4, 4, pixels.clone(), [TextureWrap::Repeat; 2]).unwrap(),
        );
        let layers = texture_layers(&[t]);
        assert_eq!((layers.side, layers.layers), (4, 1));
        assert_eq!(layers.levels.len(), 3);
        assert_eq!(layers.levels[0], pixels);
        assert_eq!(layers.levels[2].len(), 4);
    }

    #[test]
    fn the_mip_chain_averages_in_linear_colour() {
        // Black and white columns: the mean is linear 0.5, sRGB code 188, not 128.
        let mut pixels = Vec::new();
        for i in 0..4 {
            let c = if i % 2 == 0 { 0 } else { 255 };
            pixels.extend([c, c, c, 255]);
        }
        let t = Arc::new(
            TextureImage::new("s".into(), 2, 2, pixels, [TextureWrap::Repeat; 2]).unwrap(),
        );
        let layers = texture_layers(&[t]);
        assert_eq!(layers.levels[1], vec![188, 188, 188, 255]);
    }

    #[test]
    fn sides_follow_the_largest_image_within_the_budget() {
        assert_eq!(layer_side(&[]), 1);
        assert_eq!(layer_side(&[image(300, 100, 0), image(64, 64, 0)]), 512);
        assert_eq!(layer_side(&[image(5000, 10, 0)]), MAX_TEXTURE_SIDE);
        // 40 layers of 2048^2 would take 853 MiB: 1024^2 takes 213 MiB.
        let many: Vec<_> = (0..40).map(|_| image(2048, 2048, 0)).collect();
        assert_eq!(layer_side(&many), 1024);
        let layers = texture_layers(&[image(3, 5, 77), image(8, 8, 200)]);
        assert_eq!((layers.side, layers.layers), (8, 2));
        assert_eq!(layers.levels[0].len(), 2 * 8 * 8 * 4);
        // A uniform image stays uniform through the resampling.
        assert!(layers.levels[0][..256].chunks(4).all(|t| t[..3] == [77; 3]));
    }

    #[test]
    fn codes_round_trip_through_the_decoder() {
        assert_eq!(srgb8_code(glam::Vec3::ONE), u32::MAX);
        let code = srgb8_code(glam::Vec3::new(0.5, 0.0, 0.2));
        let [r, g, b, a] = code.to_le_bytes();
        assert_eq!((g, a), (0, 255));
        assert!((srgb_to_linear(r) - 0.5).abs() < 3e-3);
        assert!((srgb_to_linear(b) - 0.2).abs() < 3e-3);
    }

    #[test]
    fn words_carry_layer_and_wrap() {
        let images = [image(2, 2, 0)];
        let mut clamped = (*images[0]).clone();
        clamped.wrap = [TextureWrap::ClampToEdge, TextureWrap::MirroredRepeat];
        let images = [images[0].clone(), Arc::new(clamped)];
        let words = texture_words(&[None, Some(1), Some(0)], &images);
        assert_eq!(words, vec![NO_TEXTURE, 1 | 2 << 16 | 1 << 24, 0]);
        assert_eq!(texture_words(&[], &images), vec![NO_TEXTURE]);
    }
}

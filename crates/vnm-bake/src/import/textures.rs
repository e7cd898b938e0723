//! Reading base-colour images: from a file beside an MTL (PNG or JPEG) and from a glTF image
//! (a file, a data URI or a buffer view), decoded to sRGB-encoded RGBA8.
//!
//! An image that cannot be read is not an error of the scene: the importer warns, names the
//! image and the reason, and uses the material's factor alone.

use std::path::Path;

use crate::scene::{TextureImage, TextureWrap};

/// Images wider or taller than this are not read: the renderer resamples every texture to at
/// most 2048 x 2048, and decoding a bigger one costs over a gigabyte.
pub(super) const MAX_SIDE: u32 = 8192;

/// The image file at `path` (PNG or JPEG).
pub(super) fn read_image_file(
    path: &Path,
    wrap: [TextureWrap; 2],
) -> std::result::Result<TextureImage, String> {
    let named = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let mut reader = image::ImageReader::open(path)
        .map_err(|e| named(&e))?
        .with_guessed_format()
        .map_err(|e| named(&e))?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    reader.limits(limits);
    let decoded = reader.decode().map_err(|e| named(&e))?;
    let rgba = decoded.into_rgba8();
    TextureImage::new(
        path.display().to_string(),
        rgba.width(),
        rgba.height(),
        rgba.into_raw(),
        wrap,
    )
    .ok_or_else(|| format!("{}: an empty image", path.display()))
}

/// glTF image `image` of the file at `gltf_path`, with `buffers` (for images in buffer views).
pub(super) fn read_gltf_image(
    gltf_path: &Path,
    image: gltf::image::Image,
    buffers: &[gltf::buffer::Data],
    wrap: [TextureWrap; 2],
) -> std::result::Result<TextureImage, String> {
    let source = match image.source() {
        gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => {
            format!("image {} ({uri})", image.index())
        }
        _ => format!("image {}", image.index()),
    };
    let base = gltf_path.parent().or(Some(Path::new(".")));
    let data = gltf::image::Data::from_source(image.source(), base, buffers)
        .map_err(|e| format!("{source}: {e}"))?;
    check_size(data.width, data.height).map_err(|e| format!("{source}: {e}"))?;
    let pixels = rgba8(&data).ok_or_else(|| format!("{source}: unsupported pixel format"))?;
    TextureImage::new(source.clone(), data.width, data.height, pixels, wrap)
        .ok_or_else(|| format!("{source}: an empty image"))
}

/// glTF's sampler wrap mode as vnm's.
pub(super) fn gltf_wrap(mode: gltf::texture::WrappingMode) -> TextureWrap {
    match mode {
        gltf::texture::WrappingMode::Repeat => TextureWrap::Repeat,
        gltf::texture::WrappingMode::MirroredRepeat => TextureWrap::MirroredRepeat,
        gltf::texture::WrappingMode::ClampToEdge => TextureWrap::ClampToEdge,
    }
}

fn check_size(width: u32, height: u32) -> std::result::Result<(), String> {
    if width.max(height) > MAX_SIDE {
        return Err(format!(
            "{width} x {height} texels, wider or taller than the {MAX_SIDE} read"
        ));
    }
    Ok(())
}

/// The decoded glTF image as RGBA8 (16-bit channels keep their high byte; grey is spread over
/// RGB); `None` for float formats.
fn rgba8(data: &gltf::image::Data) -> Option<Vec<u8>> {
    use gltf::image::Format as F;
    let (channels, bytes) = match data.format {
        F::R8 => (1, 1),
        F::R8G8 => (2, 1),
        F::R8G8B8 => (3, 1),
        F::R8G8B8A8 => (4, 1),
        F::R16 => (1, 2),
        F::R16G16 => (2, 2),
        F::R16G16B16 => (3, 2),
        F::R16G16B16A16 => (4, 2),
        F::R32G32B32FLOAT | F::R32G32B32A32FLOAT => return None,
    };
    let stride = channels * bytes;
    // Little-endian 16-bit values: the high byte is the second.
    let at = |texel: &[u8], c: usize| texel[c * bytes + bytes - 1];
    Some(
        data.pixels
            .chunks_exact(stride)
            .flat_map(|t| match channels {
                1 | 2 => [at(t, 0), at(t, 0), at(t, 0), 255],
                3 => [at(t, 0), at(t, 1), at(t, 2), 255],
                _ => [at(t, 0), at(t, 1), at(t, 2), at(t, 3)],
            })
            .collect(),
    )
}

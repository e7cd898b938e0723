//! Equirectangular environment maps: linear RGB radiance over the sphere of directions, read
//! from an `.hdr` (Radiance RGBE, the `image` crate) or `.exr` (OpenEXR, the `exr` crate) file,
//! or the built-in procedural studio ([`EnvMap::studio`]).
//!
//! Layout (docs/DECISIONS.md, "Environment"): texel `(i, j)` of a `width x height` map has its centre at
//! `u = (i + 0.5) / width`, `v = (j + 0.5) / height`; `v = 0` is straight up (+y), `v = 1` straight
//! down, and the azimuth `phi = 2 pi (u - 1/2)` is measured from +z towards +x, the convention
//! of [`crate::model::view::direction_from_az_el`]. [`EnvMap::sample`] filters bilinearly, wrapping in `u` and
//! clamping in `v`, as the GPU sampler does (shaders/env_lookup.wgsl).

use std::f32::consts::PI;
use std::path::Path;

use glam::Vec3;

use crate::error::{RenderError, Result};

/// Largest side of an environment file accepted (a 16k x 8k panorama).
pub const MAX_ENV_SIDE: u32 = 16384;

/// An equirectangular map of linear RGB radiance, top row (+y) first.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvMap {
    /// Width in texels (azimuth).
    pub width: u32,
    /// Height in texels (polar angle).
    pub height: u32,
    /// `width * height` texels of radiance, each channel finite and >= 0.
    pub texels: Vec<[f32; 3]>,
}

/// The unit direction of equirectangular coordinates `(u, v)` in [0, 1]^2.
pub fn direction_of_uv(u: f32, v: f32) -> Vec3 {
    let phi = 2.0 * PI * (u - 0.5);
    let theta = PI * v;
    Vec3::new(
        theta.sin() * phi.sin(),
        theta.cos(),
        theta.sin() * phi.cos(),
    )
}

/// The equirectangular coordinates `(u, v)` of direction `d` (any length; zero counts as +y).
pub fn uv_of_direction(d: Vec3) -> (f32, f32) {
    let d = d.normalize_or(Vec3::Y);
    let u = d.x.atan2(d.z) / (2.0 * PI) + 0.5;
    let v = d.y.clamp(-1.0, 1.0).acos() / PI;
    (u, v)
}

/// `d` turned by `degrees` about +y (positive turns +z towards +x): a world direction becomes
/// the environment's direction under an environment rotated by `-degrees`.
pub fn rotate_y(d: Vec3, degrees: f32) -> Vec3 {
    let (s, c) = degrees.to_radians().sin_cos();
    Vec3::new(c * d.x + s * d.z, d.y, c * d.z - s * d.x)
}

impl EnvMap {
    /// A map of `width x height` texels of `radiance(direction of the texel centre)`.
    pub fn from_fn(width: u32, height: u32, radiance: impl Fn(Vec3) -> [f32; 3]) -> Self {
        let mut texels = Vec::with_capacity(width as usize * height as usize);
        for j in 0..height {
            for i in 0..width {
                let d = direction_of_uv(
                    (i as f32 + 0.5) / width as f32,
                    (j as f32 + 0.5) / height as f32,
                );
                texels.push(radiance(d));
            }
        }
        Self {
            width,
            height,
            texels,
        }
    }

    /// A map of one radiance everywhere.
    pub fn constant(width: u32, height: u32, radiance: [f32; 3]) -> Self {
        Self::from_fn(width, height, |_| radiance)
    }

    /// The built-in studio: a soft grey sky brightening towards the horizon, a darker floor
    /// below it, and three soft-edged rectangular area lights (a key strip, a fill strip and a
    /// long overhead bar), 512 x 256.
    pub fn studio() -> Self {
        Self::from_fn(512, 256, studio_radiance)
    }

    /// Reads an equirectangular `.hdr` or `.exr` file. Errors name the file: missing,
    /// unreadable, truncated, not an HDR format (by extension and content), a size out of range
    /// or an aspect other than 2:1 within a texel, non-finite or negative radiance.
    pub fn load(path: &Path) -> Result<Self> {
        let fail = |message: String| RenderError::Environment {
            path: path.display().to_string(),
            message,
        };
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        if !path.is_file() {
            return Err(fail("no such file".into()));
        }
        let map = match ext.as_str() {
            "hdr" => read_hdr(path).map_err(fail)?,
            "exr" => read_exr(path).map_err(fail)?,
            _ => {
                return Err(fail(
                    "not an HDR environment: expected an equirectangular .hdr or .exr file".into(),
                ))
            }
        };
        map.check().map_err(fail)?;
        Ok(map)
    }

    /// Checks the size and the texels (see [`EnvMap::load`]).
    fn check(&self) -> std::result::Result<(), String> {
        let (w, h) = (self.width, self.height);
        if w < 2 || h < 1 || w > MAX_ENV_SIDE || h > MAX_ENV_SIDE {
            return Err(format!(
                "{w}x{h} texels is out of range 2x1..={MAX_ENV_SIDE}"
            ));
        }
        if w.abs_diff(2 * h) > 2 {
            return Err(format!(
                "{w}x{h} texels is not an equirectangular (2:1) panorama"
            ));
        }
        if self.texels.len() != w as usize * h as usize {
            return Err(format!("{} texels for {w}x{h}", self.texels.len()));
        }
        if let Some(t) = self
            .texels
            .iter()
            .find(|t| t.iter().any(|c| !c.is_finite() || *c < 0.0))
        {
            return Err(format!(
                "radiance {t:?} is not finite and >= 0 (the file is corrupt)"
            ));
        }
        Ok(())
    }

    /// The texel at column `i` (wrapped) and row `j` (clamped).
    fn texel(&self, i: i64, j: i64) -> Vec3 {
        let i = i.rem_euclid(self.width as i64) as usize;
        let j = j.clamp(0, self.height as i64 - 1) as usize;
        Vec3::from(self.texels[j * self.width as usize + i])
    }

    /// Bilinear sample at `(u, v)`: wraps in `u`, clamps in `v` (the GPU sampler's modes).
    pub fn sample_uv(&self, u: f32, v: f32) -> Vec3 {
        let x = u * self.width as f32 - 0.5;
        let y = v * self.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (i, j) = (x0 as i64, y0 as i64);
        let top = self.texel(i, j).lerp(self.texel(i + 1, j), fx);
        let bottom = self.texel(i, j + 1).lerp(self.texel(i + 1, j + 1), fx);
        top.lerp(bottom, fy)
    }

    /// Bilinear sample in direction `d`.
    pub fn sample(&self, d: Vec3) -> Vec3 {
        let (u, v) = uv_of_direction(d);
        self.sample_uv(u, v)
    }

    /// The map resampled to `width x height`: the mean of the texels whose centres fall in
    /// each new texel when shrinking (a box filter), a bilinear sample at its centre otherwise.
    pub fn resampled(&self, width: u32, height: u32) -> Self {
        if width > self.width || height > self.height {
            return Self::from_fn(width, height, |d| self.sample(d).to_array());
        }
        let (sw, sh) = (self.width as usize, self.height as usize);
        let (w, h) = (width as usize, height as usize);
        let mut texels = Vec::with_capacity(w * h);
        for j in 0..h {
            let (y0, y1) = (j * sh / h, ((j + 1) * sh / h).max(j * sh / h + 1));
            for i in 0..w {
                let (x0, x1) = (i * sw / w, ((i + 1) * sw / w).max(i * sw / w + 1));
                let mut sum = Vec3::ZERO;
                for y in y0..y1 {
                    for x in x0..x1 {
                        sum += Vec3::from(self.texels[y * sw + x]);
                    }
                }
                texels.push((sum / ((y1 - y0) * (x1 - x0)) as f32).to_array());
            }
        }
        Self {
            width,
            height,
            texels,
        }
    }

    /// The map with every channel clamped to what a 16-bit float holds (the GPU copy's format).
    pub fn clamped_to_half(&self) -> Self {
        let max = half::f16::MAX.to_f32();
        Self {
            width: self.width,
            height: self.height,
            texels: self.texels.iter().map(|t| t.map(|c| c.min(max))).collect(),
        }
    }
}

/// `0` below `e0`, `1` above `e1`, a smooth step between.
fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// A soft-edged rectangle of the sphere: azimuth `phi0 ± half_w` (degrees) and elevation
/// `el0..el1` (degrees), edges `soft` degrees wide.
fn strip(d: Vec3, phi0: f32, half_w: f32, el0: f32, el1: f32, soft: f32) -> f32 {
    let phi = d.x.atan2(d.z).to_degrees();
    let dphi = (phi - phi0 + 540.0).rem_euclid(360.0) - 180.0;
    let el = d.y.clamp(-1.0, 1.0).asin().to_degrees();
    let across = 1.0 - smoothstep(half_w - soft, half_w + soft, dphi.abs());
    let along =
        smoothstep(el0 - soft, el0 + soft, el) * (1.0 - smoothstep(el1 - soft, el1 + soft, el));
    across * along
}

/// The procedural studio's radiance in direction `d` (unit).
fn studio_radiance(d: Vec3) -> [f32; 3] {
    let y = d.y;
    let sky_top = Vec3::new(0.10, 0.11, 0.13);
    let horizon = Vec3::new(0.30, 0.30, 0.31);
    let floor = Vec3::new(0.05, 0.05, 0.055);
    let sky = horizon.lerp(sky_top, y.max(0.0).powf(0.6));
    let mut l = floor.lerp(sky, smoothstep(-0.08, 0.04, y));
    // Key strip (front left, tall), fill strip (right, dimmer), overhead bar (long, behind).
    l += Vec3::splat(7.0) * strip(d, -60.0, 9.0, 10.0, 60.0, 3.0);
    l += Vec3::new(2.6, 2.7, 3.0) * strip(d, 75.0, 6.0, 5.0, 45.0, 3.0);
    l += Vec3::splat(4.0) * strip(d, 180.0, 50.0, 62.0, 74.0, 3.0);
    l.to_array()
}

/// Reads a Radiance `.hdr` file.
fn read_hdr(path: &Path) -> std::result::Result<EnvMap, String> {
    let reader = image::ImageReader::open(path)
        .map_err(|e| e.to_string())?
        .with_guessed_format()
        .map_err(|e| e.to_string())?;
    if reader.format() != Some(image::ImageFormat::Hdr) {
        return Err("not a Radiance HDR (RGBE) file".into());
    }
    let (w, h) = reader
        .into_dimensions()
        .map_err(|e| format!("not a readable Radiance HDR file: {e}"))?;
    if w > MAX_ENV_SIDE || h > MAX_ENV_SIDE {
        return Err(format!(
            "{w}x{h} texels is out of range (at most {MAX_ENV_SIDE} a side)"
        ));
    }
    let image = image::ImageReader::open(path)
        .map_err(|e| e.to_string())?
        .with_guessed_format()
        .map_err(|e| e.to_string())?
        .decode()
        .map_err(|e| format!("corrupt or truncated Radiance HDR: {e}"))?
        .into_rgb32f();
    let (width, height) = image.dimensions();
    let texels = image.pixels().map(|p| p.0).collect();
    Ok(EnvMap {
        width,
        height,
        texels,
    })
}

/// Reads the first RGBA layer of an OpenEXR file (alpha ignored).
fn read_exr(path: &Path) -> std::result::Result<EnvMap, String> {
    use exr::prelude::*;
    let image = read_first_rgba_layer_from_file(
        path,
        |resolution, _| {
            let (w, h) = (resolution.width(), resolution.height());
            let fits = w <= MAX_ENV_SIDE as usize && h <= MAX_ENV_SIDE as usize;
            (
                w,
                if fits {
                    vec![[0.0f32; 3]; w * h]
                } else {
                    Vec::new()
                },
            )
        },
        |(width, texels), position, (r, g, b, _a): (f32, f32, f32, f32)| {
            if let Some(t) = texels.get_mut(position.y() * *width + position.x()) {
                *t = [r, g, b];
            }
        },
    )
    .map_err(|e| format!("not a readable RGB(A) OpenEXR image: {e}"))?;
    let size = image.layer_data.size;
    let (_, texels) = image.layer_data.channel_data.pixels;
    if texels.is_empty() {
        return Err(format!(
            "{}x{} texels is out of range (at most {MAX_ENV_SIDE} a side)",
            size.width(),
            size.height()
        ));
    }
    Ok(EnvMap {
        width: size.width() as u32,
        height: size.height() as u32,
        texels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_and_coordinates_round_trip() {
        for (u, v) in [(0.1, 0.2), (0.5, 0.5), (0.9, 0.95), (0.26, 0.01)] {
            let (u2, v2) = uv_of_direction(direction_of_uv(u, v));
            assert!((u - u2).abs() < 1e-5 && (v - v2).abs() < 1e-5, "{u} {v}");
        }
        // +z is the middle column, +x a quarter to the right, up the top row.
        assert!((uv_of_direction(Vec3::Z).0 - 0.5).abs() < 1e-6);
        assert!((uv_of_direction(Vec3::X).0 - 0.75).abs() < 1e-6);
        assert!(uv_of_direction(Vec3::Y).1.abs() < 1e-6);
        assert!((rotate_y(Vec3::Z, 90.0) - Vec3::X).length() < 1e-6);
        assert_eq!(uv_of_direction(Vec3::ZERO), uv_of_direction(Vec3::Y));
    }

    #[test]
    fn sampling_reproduces_texels_and_wraps() {
        let map = EnvMap::from_fn(8, 4, |d| [d.x.max(0.0), d.y.max(0.0), 1.0]);
        let at = |i: u32, j: u32| map.sample_uv((i as f32 + 0.5) / 8.0, (j as f32 + 0.5) / 4.0);
        assert_eq!(at(3, 1), Vec3::from(map.texels[8 + 3]));
        // Across the seam, halfway between the last and the first column.
        let seam = map.sample_uv(0.0, 0.375);
        let expected = (Vec3::from(map.texels[8 + 7]) + Vec3::from(map.texels[8])) * 0.5;
        assert!((seam - expected).length() < 1e-6);
        let half = map.resampled(4, 2);
        let mean = (0..2)
            .flat_map(|y| (0..2).map(move |x| (x, y)))
            .map(|(x, y)| Vec3::from(map.texels[y * 8 + x]))
            .sum::<Vec3>()
            / 4.0;
        assert!((Vec3::from(half.texels[0]) - mean).length() < 1e-6);
    }

    #[test]
    fn studio_is_finite_bright_in_its_strips_and_darker_below() {
        let s = EnvMap::studio();
        assert!(s.check().is_ok());
        let key = s.sample(crate::model::view::direction_from_az_el(-60.0, 35.0));
        let floor = s.sample(-Vec3::Y);
        let sky = s.sample(crate::model::view::direction_from_az_el(0.0, 30.0));
        assert!(
            key.x > 5.0 && floor.x < 0.2 && sky.x > floor.x,
            "{key} {floor} {sky}"
        );
    }

    #[test]
    fn bad_files_are_refused_with_their_name() {
        let dir = std::env::temp_dir().join(format!("vnm-env-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = dir.join("flat.png");
        image::save_buffer(&png, &[0u8; 4 * 8], 4, 2, image::ColorType::Rgba8).unwrap();
        let cut = dir.join("cut.hdr");
        std::fs::write(
            &cut,
            b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 8 +X 16\n\x02\x02",
        )
        .unwrap();
        let fake = dir.join("fake.hdr");
        std::fs::write(&fake, b"not an image at all").unwrap();
        let bad_exr = dir.join("bad.exr");
        std::fs::write(&bad_exr, b"v/1\x01 truncated").unwrap();
        for (path, says) in [
            (dir.join("missing.hdr"), "no such file"),
            (png.clone(), "not an HDR"),
            (cut, "truncated"),
            (fake, "not a readable Radiance"),
            (bad_exr, "OpenEXR"),
        ] {
            let e = EnvMap::load(&path).unwrap_err().to_string();
            assert!(
                e.contains(&path.display().to_string()) && e.contains(says),
                "{}: {e}",
                path.display()
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn hdr_and_exr_files_read_back() {
        let dir = std::env::temp_dir().join(format!("vnm-env-ok-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let map = EnvMap::from_fn(16, 8, |d| [d.y.max(0.0) * 4.0, 0.5, 0.25]);
        let exr_path = dir.join("sky.exr");
        exr::prelude::write_rgb_file(&exr_path, 16, 8, |x, y| {
            let t = map.texels[y * 16 + x];
            (t[0], t[1], t[2])
        })
        .unwrap();
        assert_eq!(EnvMap::load(&exr_path).unwrap(), map);
        let hdr_path = dir.join("sky.hdr");
        let buffer = image::Rgb32FImage::from_fn(16, 8, |x, y| {
            image::Rgb(map.texels[(y * 16 + x) as usize])
        });
        image::DynamicImage::ImageRgb32F(buffer)
            .save_with_format(&hdr_path, image::ImageFormat::Hdr)
            .unwrap();
        let read = EnvMap::load(&hdr_path).unwrap();
        // RGBE keeps 8 bits of mantissa per texel: within 1 % of the largest channel.
        for (a, b) in read.texels.iter().zip(&map.texels) {
            let top = b.iter().cloned().fold(0.0f32, f32::max);
            assert!(
                a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 0.01 * top),
                "{a:?} {b:?}"
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

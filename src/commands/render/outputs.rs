//! The files of `vnm render`: the PNG, the EXR, the AOV EXR and the error map, each written to a
//! temporary sibling and renamed into place.

use std::path::Path;

use anyhow::Context;

use super::args::RenderArgs;
use crate::atomic_file::temp_path;

/// Writes the PNG (and EXR) to temporary files, then renames them into place; on any error no
/// temporary or partial output is left behind.
pub(super) fn write_outputs(
    args: &RenderArgs,
    (width, height): (u32, u32),
    aovs: &vnm_render::Aovs,
    (radiance, background): (&[[f32; 4]], Option<&[[f32; 4]]>),
    error_map: Option<&[u8]>,
) -> anyhow::Result<()> {
    let png_tmp = temp_path(&args.output);
    let exr_tmp = args.exr.as_deref().map(temp_path);
    let aov_tmp = args.aov.as_deref().map(temp_path);
    let map_out = args.error_map.as_ref().zip(error_map);
    let map_tmp = map_out.map(|(path, _)| temp_path(path));
    let result = (|| -> anyhow::Result<()> {
        let png = |path: &Path, rgba: &[u8], shown: &Path| {
            image::save_buffer_with_format(
                path,
                rgba,
                width,
                height,
                image::ColorType::Rgba8,
                image::ImageFormat::Png,
            )
            .with_context(|| format!("writing {}", shown.display()))
        };
        let rgba = vnm_render::model::tonemap::to_srgb8_over(
            radiance,
            background,
            args.exposure,
            args.tone_map,
        );
        png(&png_tmp, &rgba, &args.output)?;
        if let (Some((path, map)), Some(tmp)) = (map_out, &map_tmp) {
            png(tmp, map, path)?;
        }
        if let (Some(exr), Some(tmp)) = (&args.exr, &exr_tmp) {
            exr::prelude::write_rgba_file(tmp, width as usize, height as usize, |x, y| {
                let p = radiance[y * width as usize + x];
                (p[0], p[1], p[2], p[3])
            })
            .with_context(|| format!("writing {}", exr.display()))?;
        }
        if let Some(tmp) = &aov_tmp {
            crate::aov_exr::write_aov_exr(tmp, aovs)?;
        }
        std::fs::rename(&png_tmp, &args.output)
            .with_context(|| format!("writing {}", args.output.display()))?;
        if let (Some(exr), Some(tmp)) = (&args.exr, &exr_tmp) {
            std::fs::rename(tmp, exr).with_context(|| format!("writing {}", exr.display()))?;
        }
        if let (Some(aov), Some(tmp)) = (&args.aov, &aov_tmp) {
            std::fs::rename(tmp, aov).with_context(|| format!("writing {}", aov.display()))?;
        }
        if let (Some((path, _)), Some(tmp)) = (map_out, &map_tmp) {
            std::fs::rename(tmp, path).with_context(|| format!("writing {}", path.display()))?;
        }
        Ok(())
    })();
    if result.is_err() {
        for tmp in std::iter::once(&png_tmp)
            .chain(&exr_tmp)
            .chain(&aov_tmp)
            .chain(&map_tmp)
        {
            let _ = std::fs::remove_file(tmp);
        }
    }
    result?;
    eprintln!("wrote {}", args.output.display());
    for extra in args.exr.iter().chain(&args.aov).chain(map_out.map(|m| m.0)) {
        eprintln!("wrote {}", extra.display());
    }
    Ok(())
}

//! Helpers of the GPU tests: the test device, small bakes (each made once per test binary) and
//! image error statistics.
#![allow(dead_code, unreachable_pub)]

#[path = "../../../../vnm-bake/tests/bake/common/bake_once.rs"]
pub mod bake_once;

use std::path::Path;
use std::sync::Arc;

// Each test binary uses some of the helpers.
#[allow(unused_imports)]
pub use bake_once::{bake_bundled, bake_once, bundled_path};
use vnm_render::{FrameData, RenderSettings, Renderer};

/// The test device; fails loudly (with how to get an adapter) unless VNM_SKIP_GPU_TESTS=1.
pub fn device() -> Option<vnm_render::HeadlessDevice> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        let dir = std::env::temp_dir().join(format!("vnm-xdg-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&dir);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
        }
        // SAFETY-free in 2021 edition: set before any thread reads it in this test process.
        std::env::set_var("XDG_RUNTIME_DIR", dir);
    }
    match vnm_render::headless_device() {
        Ok(d) => Some(d),
        Err(e) if std::env::var("VNM_SKIP_GPU_TESTS").is_ok_and(|v| v == "1") => {
            eprintln!("skipping GPU test (VNM_SKIP_GPU_TESTS=1): {e}");
            None
        }
        Err(e) => panic!("GPU test needs an adapter: {e} (or set VNM_SKIP_GPU_TESTS=1 to skip)"),
    }
}

/// The default bake options (exact LUT) at `res`.
pub fn options(res: u32) -> vnm_bake::BakeOptions {
    vnm_bake::BakeOptions {
        res,
        ..Default::default()
    }
}

/// `scene` baked at `res` (the default, exact LUT), once per test binary.
pub fn bake(scene: vnm_bake::Scene, res: u32) -> Arc<vnm_bake::Bake> {
    let scene = scene
        .validate(Path::new("test scene"))
        .expect("valid test scene");
    bake_once::bake_once(&scene, &options(res))
}

/// A renderer of `bake` on the test device.
pub fn renderer(bake: &vnm_bake::Bake) -> Option<Renderer> {
    let d = device()?;
    Some(Renderer::new(d.device, d.queue, Arc::new(bake.clone())).expect("renderer"))
}

/// Small settings: `size`² image, `light_map`² light map.
pub fn settings(bake: &vnm_bake::Bake, size: u32, light_map: u32) -> RenderSettings {
    let mut s = RenderSettings::new(bake);
    s.width = size;
    s.height = size;
    s.light_map = light_map;
    s
}

/// Renders and reads back.
pub fn render(r: &mut Renderer, s: &RenderSettings) -> FrameData {
    r.render(s).expect("render");
    r.read_frame().expect("read back")
}

/// Relative error of `actual` against `expected` over pixels both cover: per pixel the largest
/// channel error divided by max(expected channel, floor), floor = 1e-3 x the brightest expected
/// channel. Returns (mean, 99th percentile, pixel count).
pub fn relative_error(actual: &[[f32; 4]], expected: &[[f32; 4]]) -> (f64, f64, usize) {
    let peak = expected
        .iter()
        .flat_map(|p| p[..3].iter().copied())
        .fold(0.0f32, f32::max) as f64;
    let floor = (peak * 1e-3).max(1e-12);
    let mut errs: Vec<f64> = actual
        .iter()
        .zip(expected)
        .filter(|(a, e)| a[3] > 0.5 && e[3] > 0.5)
        .map(|(a, e)| {
            (0..3)
                .map(|c| (a[c] as f64 - e[c] as f64).abs() / (e[c] as f64).abs().max(floor))
                .fold(0.0, f64::max)
        })
        .collect();
    if errs.is_empty() {
        return (f64::INFINITY, f64::INFINITY, 0);
    }
    errs.sort_by(f64::total_cmp);
    let mean = errs.iter().sum::<f64>() / errs.len() as f64;
    let p99 = errs[((errs.len() - 1) as f64 * 0.99) as usize];
    (mean, p99, errs.len())
}

/// Mean luminance-ish (mean of rgb) over covered pixels, optionally only in a centred box of
/// `fraction` of the image side.
pub fn mean_radiance(img: &[[f32; 4]], size: u32, fraction: f32) -> f64 {
    let lo = ((1.0 - fraction) * 0.5 * size as f32) as u32;
    let hi = size - lo;
    let mut sum = 0.0;
    let mut n = 0usize;
    for y in lo..hi {
        for x in lo..hi {
            let p = img[(y * size + x) as usize];
            if p[3] > 0.5 {
                sum += (p[0] + p[1] + p[2]) as f64 / 3.0;
                n += 1;
            }
        }
    }
    assert!(n > 0, "no covered pixel in the box");
    sum / n as f64
}

/// Writes actual and diff PNGs under target/test-output for a failed comparison.
pub fn write_failure(name: &str, actual: &[[f32; 4]], expected: &[[f32; 4]], size: u32) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/test-output");
    let _ = std::fs::create_dir_all(&dir);
    let peak = expected
        .iter()
        .flat_map(|p| p[..3].iter().copied())
        .fold(1e-12f32, f32::max);
    let diff: Vec<[f32; 4]> = actual
        .iter()
        .zip(expected)
        .map(|(a, e)| {
            let d = (0..3).map(|c| (a[c] - e[c]).abs()).fold(0.0, f32::max) / peak * 10.0;
            [d, d, d, 1.0]
        })
        .collect();
    for (suffix, img, exposure) in [
        ("actual", actual, 1.0 / peak),
        ("expected", expected, 1.0 / peak),
        ("diff", &diff[..], 1.0),
    ] {
        let bytes = vnm_render::model::tonemap::to_srgb8(
            img,
            exposure,
            vnm_render::model::tonemap::ToneMap::Clip,
        );
        let path = dir.join(format!("{name}-{suffix}.png"));
        let _ = write_png(&path, &bytes, size);
    }
    eprintln!(
        "wrote {}/{name}-{{actual,expected,diff}}.png",
        dir.display()
    );
}

fn write_png(path: &Path, rgba: &[u8], size: u32) -> image::ImageResult<()> {
    image::save_buffer(path, rgba, size, size, image::ColorType::Rgba8)
}

/// The GPU `frame` of a `cells` lookup against its CPU twin reading the same light cell table
/// (`table`, the renderer's): the twins' usual tolerance (mean 1e-3, p99 1e-2) over more than
/// 300 pixels; `what` names the case in the log and the failure.
pub fn assert_cells_match_twin(
    bake: &vnm_bake::Bake,
    frame: &FrameData,
    table: &vnm_render::tables::cell_table::CellTable,
    what: &str,
) {
    let (twin, _) = vnm_render::cpu::gather_twin_with_cells(bake, frame, None, Some(table));
    let twin: Vec<[f32; 4]> = twin.into_iter().map(|p| p.radiance).collect();
    let (mean, p99, n) = relative_error(&frame.radiance, &twin);
    eprintln!(
        "{what}: {} rows, grid {}, reach {}; GPU vs twin over {n} px: mean {mean:.2e}, p99 {p99:.2e}",
        table.row_count(),
        table.grid,
        table.reach
    );
    assert!(
        n > 300 && mean < 1e-3 && p99 < 1e-2,
        "{what}: mean {mean} p99 {p99} n {n}"
    );
}

/// The RGBA8 sRGB pixels `draw` draws into a [`vnm_render::DISPLAY_FORMAT`] view of `size`
/// (rows from the top, no padding).
pub fn read_display(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    (width, height): (u32, u32),
    draw: impl FnOnce(&wgpu::TextureView),
) -> Vec<u8> {
    let texture = device.create_texture(&vnm_render::texture_2d(
        "display test",
        (width, height),
        vnm_render::DISPLAY_FORMAT,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        &[],
    ));
    draw(&texture.create_view(&wgpu::TextureViewDescriptor::default()));
    let row = (width * 4).div_ceil(256) * 256;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("display readback"),
        size: (row * height) as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(height),
            },
        },
        texture.size(),
    );
    queue.submit([encoder.finish()]);
    buffer.map_async(wgpu::MapMode::Read, .., |r| r.expect("map"));
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("poll");
    let padded = buffer.get_mapped_range(..).expect("mapped").to_vec();
    buffer.unmap();
    padded
        .chunks_exact(row as usize)
        .flat_map(|r| r[..(width * 4) as usize].to_vec())
        .collect()
}

/// The largest relative difference of any channel of `actual` against `expected`, each
/// divided by max(|expected|, 1e-3): what a pass against its CPU twin is held to.
pub fn max_relative_difference(actual: &[[f32; 4]], expected: &[[f32; 4]]) -> f32 {
    actual
        .iter()
        .zip(expected)
        .flat_map(|(a, e)| (0..4).map(move |c| (a[c] - e[c]).abs() / e[c].abs().max(1e-3)))
        .fold(0.0, f32::max)
}

//! `vnm render`: one headless frame of a scene or bake with any method, to PNG (+ linear EXR).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context};
use vnm_render::tonemap::ToneMap;
use vnm_render::{cpu, DisplaySettings, Lookup, Method, RenderSettings, Renderer};

use crate::args::{parse_size, AzEl};
use crate::method::{lookup_parser, render_method_parser, RenderMethod};

/// Render one frame headless.
#[derive(clap::Args, Debug)]
pub(crate) struct RenderArgs {
    /// Scene (.glb, .gltf, .obj, .toml) or bake (.vnm); the bundled cube_cavity when omitted.
    pub(crate) scene: Option<PathBuf>,
    /// Gather method.
    #[arg(long, value_parser = render_method_parser(), default_value_t = RenderMethod::Gpu(Method::Vnm))]
    pub(crate) method: RenderMethod,
    /// `vnm`'s LUT lookup: `smooth` (the rows of the surface voxels around each point, blended;
    /// the default) or `nearest` (the paper's: the point's own voxel).
    #[arg(long, value_parser = lookup_parser())]
    pub(crate) lookup: Option<Lookup>,
    /// Image size WxH, pixels.
    #[arg(long, default_value = "512x512", value_parser = parse_image_size)]
    pub(crate) size: (u32, u32),
    /// Light direction AZ,EL in degrees (azimuth from +z towards +x, elevation above xz);
    /// the renderer's default light when omitted (200,30).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) light: Option<AzEl>,
    /// Camera direction AZ,EL in degrees, looking at the scene centre; the renderer's default
    /// camera when omitted (30,20).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) camera: Option<AzEl>,
    /// Extinction of a medium per scene unit: NAME=R,G,B (or NAME=S); repeatable.
    #[arg(long = "sigma-t", value_name = "NAME=R,G,B")]
    pub(crate) sigma_t: Vec<String>,
    /// Surface roughness of a medium's reflection, 0..=1: NAME=R; repeatable.
    #[arg(long, value_name = "NAME=R")]
    pub(crate) roughness: Vec<String>,
    /// Voxels along the longest axis when baking a scene.
    #[arg(long, default_value_t = vnm_bake::BakeOptions::default().res)]
    pub(crate) res: u32,
    /// Gather taps (1..=64).
    #[arg(long, default_value_t = vnm_render::DEFAULT_TAPS)]
    pub(crate) taps: u32,
    /// Kernel radius in world units (default: one voxel of the bake).
    #[arg(long)]
    pub(crate) radius: Option<f32>,
    /// Light-map side, texels.
    #[arg(long, default_value_t = vnm_render::DEFAULT_LIGHT_MAP)]
    pub(crate) light_map: u32,
    /// Point taps (the paper's gather): each tap counts its whole kernel cell as on the object
    /// or off it. By default each tap is weighted by the share of its cell on the object, from
    /// the light maps box-filtered per frame (closer to the reference on outlines).
    #[arg(long)]
    pub(crate) point_taps: bool,
    /// Taps of the dense kernel of `--method reference` (with `--taps 1` the reference uses the
    /// centre tap alone: a one-tap kernel is a delta, its own converged limit).
    #[arg(long, default_value_t = cpu::DEFAULT_REFERENCE_TAPS)]
    pub(crate) reference_taps: u32,
    /// Exposure applied before the tone map of the PNG.
    #[arg(long, default_value_t = DisplaySettings::default().exposure)]
    pub(crate) exposure: f32,
    /// Tone-mapping curve of the PNG: `neutral` (Khronos PBR Neutral) or `clip` (exposure, then
    /// clamp to [0, 1], as before the curve existed). The EXRs stay linear.
    #[arg(long, default_value_t = ToneMap::default(), value_parser = parse_tone_map)]
    pub(crate) tone_map: ToneMap,
    /// Leave out the surface reflection of the light and of the environment: the radiance is
    /// the transmission term alone (with --no-background, the image of vnm before reflection
    /// existed).
    #[arg(long)]
    pub(crate) no_reflect: bool,
    /// Equirectangular environment (.hdr or .exr) the surface reflects and the background
    /// shows; the built-in procedural studio when omitted.
    #[arg(long, value_name = "FILE")]
    pub(crate) env: Option<PathBuf>,
    /// Rotation of the environment about the vertical axis, degrees.
    #[arg(
        long,
        default_value_t = 0.0,
        allow_hyphen_values = true,
        value_name = "DEG"
    )]
    pub(crate) env_rotation: f32,
    /// Show the flat background instead of the environment behind the object.
    #[arg(long)]
    pub(crate) no_background: bool,
    /// Add a ground plane under the object receiving its coloured shadow (GPU methods; off by
    /// default, so the image of earlier versions stays the default).
    #[arg(long, overrides_with = "no_ground")]
    pub(crate) ground: bool,
    /// No ground plane (the default).
    #[arg(long, overrides_with = "ground")]
    pub(crate) no_ground: bool,
    /// Output PNG (tone-mapped sRGB).
    #[arg(short, long)]
    pub(crate) output: PathBuf,
    /// Also write the linear HDR radiance as OpenEXR (RGBA f32, alpha = coverage).
    #[arg(long)]
    pub(crate) exr: Option<PathBuf>,
    /// Render N x N samples per pixel and average them (a box filter against aliased edges and
    /// highlights), 1..=4; for the PNG, the EXR and --compare, not with --aov.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub(crate) supersample: u32,
    /// Compare with a reference image (an RGBA OpenEXR of the same size, e.g. from `vnm render
    /// --method reference --exr REF.exr`): prints the relative RMSE over the pixels both cover.
    #[arg(long, value_name = "REF.exr")]
    pub(crate) compare: Option<PathBuf>,
    /// With --compare: also write a heat map of the per-pixel error (PNG).
    #[arg(long, requires = "compare", value_name = "FILE.png")]
    pub(crate) error_map: Option<PathBuf>,
    /// The relative error at the top of the --error-map scale (0.1 = 10 % of the reference's RMS).
    #[arg(long, default_value_t = 0.1)]
    pub(crate) error_scale: f64,
    /// Also write what the GPU frame cost and holds as JSON: adapter, ms per pass, bytes of
    /// every GPU resource, `gpu_bytes` and `tau_table_bytes` (GPU methods only).
    #[arg(long, value_name = "FILE.json")]
    pub(crate) stats: Option<PathBuf>,
    /// A light bake: where the tau table's pairs are searched: `gpu` (a compute pass over the
    /// light map), `cpu` (the light map read back; the twin) or `auto` (the GPU unless the
    /// adapter is a CPU such as llvmpipe, where the CPU is faster). The table is the same.
    #[arg(long, default_value = "auto", value_parser = ["auto", "gpu", "cpu"])]
    pub(crate) table_search: String,
    /// A light bake: where the tau table's pairs are traced: `gpu` (the WGSL tracer where it
    /// supports the scene, the pairs it flags on the CPU), `cpu` (the exact tracer on every
    /// core) or `auto` (the GPU unless the adapter is a CPU, where the CPU was 1.6 to 7 times
    /// as fast). Entries agree within two quantization steps.
    #[arg(long, default_value = "auto", value_parser = ["auto", "gpu", "cpu"])]
    pub(crate) table_trace: String,
    /// Also write per-pixel AOVs as one multi-channel f32 OpenEXR: R G B, P.X P.Y P.Z,
    /// N.X N.Y N.Z, mask, surface_id, tau.R tau.G tau.B (centre tap), T.R T.G T.B (kernel),
    /// reflect.R reflect.G reflect.B, transmit.R transmit.G transmit.B (docs/AOV.md).
    #[arg(long)]
    pub(crate) aov: Option<PathBuf>,
}

fn parse_tone_map(s: &str) -> Result<ToneMap, String> {
    s.parse()
        .map_err(|e: vnm_render::UnknownName| e.to_string())
}

fn parse_image_size(s: &str) -> Result<(u32, u32), String> {
    let sides = 1..=vnm_render::MAX_SIZE;
    parse_size("--size ", s, sides.clone(), sides)
}

/// Splits a `flag` value `NAME=VALUE` (`form` names the VALUE in the message) into the index of
/// the medium NAME of `bake` and VALUE; an error names the flag and lists the media.
fn medium_spec<'a>(
    bake: &vnm_bake::Bake,
    flag: &str,
    form: &str,
    spec: &'a str,
) -> anyhow::Result<(usize, &'a str)> {
    let (name, value) = spec
        .split_once('=')
        .with_context(|| format!("{flag} {spec}: expected NAME={form}"))?;
    let index = bake
        .media
        .iter()
        .position(|m| m.name == name)
        .with_context(|| {
            let names: Vec<_> = bake.media.iter().map(|m| m.name.as_str()).collect();
            format!(
                "{flag} {spec}: no medium named \"{name}\" (media: {})",
                names.join(", ")
            )
        })?;
    Ok((index, value))
}

/// Applies `--roughness NAME=R` overrides.
fn apply_roughness(
    settings: &mut RenderSettings,
    bake: &vnm_bake::Bake,
    specs: &[String],
) -> anyhow::Result<()> {
    for spec in specs {
        let (index, value) = medium_spec(bake, "--roughness", "R", spec)?;
        let r: f32 = value
            .trim()
            .parse()
            .ok()
            .filter(|r| (0.0..=1.0).contains(r))
            .with_context(|| format!("--roughness {spec}: R must be a number in 0..=1"))?;
        settings.roughness[index] = r;
    }
    Ok(())
}

/// Applies `--sigma-t NAME=R,G,B` overrides.
fn apply_sigma_t(
    settings: &mut RenderSettings,
    bake: &vnm_bake::Bake,
    specs: &[String],
) -> anyhow::Result<()> {
    for spec in specs {
        let (index, value) = medium_spec(bake, "--sigma-t", "R,G,B", spec)?;
        let parts: Vec<f32> = value
            .split(',')
            .map(|v| v.trim().parse::<f32>())
            .collect::<Result<_, _>>()
            .with_context(|| format!("--sigma-t {spec}: not a number"))?;
        let rgb = match parts[..] {
            [s] => [s; 3],
            [r, g, b] => [r, g, b],
            _ => bail!("--sigma-t {spec}: give one value or R,G,B"),
        };
        if rgb.iter().any(|c| !c.is_finite() || *c < 0.0) {
            bail!("--sigma-t {spec}: values must be finite and >= 0");
        }
        if bake.media[index].channel.is_none() {
            eprintln!(
                "note: --sigma-t {spec}: \"{}\" is void (empty space); its sigma_t is ignored",
                bake.media[index].name
            );
        }
        settings.sigma_t[index] = rgb;
    }
    Ok(())
}

/// Runs `vnm render`.
pub(crate) fn run(args: &RenderArgs) -> anyhow::Result<()> {
    let path = args
        .scene
        .clone()
        .unwrap_or_else(crate::scene_cache::default_scene_path);
    let options = vnm_bake::BakeOptions {
        res: args.res,
        progress: true,
        ..Default::default()
    };
    let clock = Instant::now();
    let bake = std::sync::Arc::new(
        crate::scene_cache::load_bake(&path, &options)
            .with_context(|| format!("loading {}", path.display()))?,
    );
    eprintln!(
        "scene {}: {} media, {} surface voxels, LUT {:.1} MiB ({:.2} s)",
        path.display(),
        bake.media.len(),
        bake.surface_voxels.len(),
        crate::bake_stats::mib(bake.lut.byte_len() as u64),
        clock.elapsed().as_secs_f64()
    );
    let mut settings = RenderSettings::new(&bake);
    if !(1..=4).contains(&args.supersample) {
        bail!("--supersample {}: must be in 1..=4", args.supersample);
    }
    if args.supersample > 1 && args.aov.is_some() {
        bail!("--aov writes per-sample values: use it without --supersample");
    }
    let (width, height) = args.size;
    let factor = args.supersample;
    if width.max(height) * factor > vnm_render::MAX_SIZE {
        bail!(
            "--size {width}x{height} with --supersample {factor} exceeds {} samples a side",
            vnm_render::MAX_SIZE
        );
    }
    (settings.width, settings.height) = (width * factor, height * factor);
    if let Some(light) = args.light {
        settings.light_dir = light.direction();
    }
    if let Some(camera) = args.camera {
        settings.camera_dir = camera.direction();
    }
    if let Some(lookup) = args.lookup {
        settings.lookup = lookup;
    }
    settings.taps = args.taps;
    if let Some(r) = args.radius {
        if !(r.is_finite() && r >= 0.0) {
            bail!("--radius {r}: must be finite and >= 0");
        }
        settings.radius = r;
    }
    settings.light_map = args.light_map;
    settings.tap_coverage = !args.point_taps;
    if !(1..=vnm_render::MAX_TAPS).contains(&args.taps) {
        bail!(
            "--taps {}: must be in 1..={}",
            args.taps,
            vnm_render::MAX_TAPS
        );
    }
    if args.light_map == 0 || args.light_map > vnm_render::MAX_SIZE {
        bail!(
            "--light-map {}: must be in 1..={}",
            args.light_map,
            vnm_render::MAX_SIZE
        );
    }
    if !(args.exposure.is_finite() && args.exposure > 0.0) {
        bail!("--exposure {}: must be finite and > 0", args.exposure);
    }
    apply_sigma_t(&mut settings, &bake, &args.sigma_t)?;
    apply_roughness(&mut settings, &bake, &args.roughness)?;
    settings.reflect = !args.no_reflect;
    settings.environment = !args.no_reflect;
    settings.background = !args.no_background;
    settings.ground = args.ground && !args.no_ground;
    if settings.ground && args.method == RenderMethod::Reference {
        bail!("--ground is drawn by the GPU passes: use it with a GPU method, not the reference");
    }
    if !args.env_rotation.is_finite() {
        bail!("--env-rotation {}: must be finite", args.env_rotation);
    }
    settings.env_rotation = args.env_rotation;
    // Read the environment before any work: a bad file fails before any output.
    let env = if settings.environment || settings.background || settings.ground {
        let clock = Instant::now();
        let map = match &args.env {
            Some(path) => vnm_render::EnvMap::load(path)?,
            None => vnm_render::EnvMap::studio(),
        };
        let env = vnm_render::PrefilteredEnv::new(&map);
        eprintln!(
            "environment {} ({}x{}): read and prefiltered in {:.1} ms",
            args.env
                .as_deref()
                .map_or("studio (built in)".to_string(), |p| p.display().to_string()),
            map.width,
            map.height,
            clock.elapsed().as_secs_f64() * 1e3
        );
        Some(env)
    } else {
        None
    };
    if !(args.error_scale.is_finite() && args.error_scale > 0.0) {
        bail!("--error-scale {}: must be finite and > 0", args.error_scale);
    }
    // Read the reference first: a bad one fails before any work or output.
    let reference = match &args.compare {
        Some(path) => {
            let image = crate::compare::read_exr(path)?;
            if (image.width, image.height) != (width as usize, height as usize) {
                bail!(
                    "{}: {}x{} pixels, but this render is {}x{}",
                    path.display(),
                    image.width,
                    image.height,
                    width,
                    height
                );
            }
            Some(image)
        }
        None => None,
    };

    if args.stats.is_some() && args.method == RenderMethod::Reference {
        bail!("--stats measures the GPU passes: use it with a GPU method, not the reference");
    }
    let mut stats = None;
    let mut background: Option<Vec<[f32; 4]>> = None;
    let aovs = match args.method {
        RenderMethod::Reference => {
            let clock = Instant::now();
            // One tap is a delta kernel, which is its own converged limit.
            let taps = if settings.taps == 1 {
                1
            } else {
                args.reference_taps
            };
            let (mut img, convergence) = cpu::reference_with_convergence(&bake, &settings, taps)?;
            let params = vnm_render::FrameParams::new(&bake, &settings)?;
            if settings.reflect {
                cpu::add_reflection(&mut img, &bake, &params)?;
            }
            if let Some(env) = &env {
                if settings.environment {
                    cpu::add_environment(&mut img, env, &settings, &params);
                }
                if settings.background {
                    let behind = cpu::background(env, &settings, &params);
                    background = Some(behind.iter().map(|b| b.extend(1.0).to_array()).collect());
                }
            }
            eprintln!(
                "reference (CPU, {taps} taps): {:.1} ms",
                clock.elapsed().as_secs_f64() * 1e3
            );
            if let Some(c) = convergence {
                eprintln!(
                    "reference convergence: {} taps vs {}: rel RMS difference {:.2e}",
                    c.taps, c.coarse_taps, c.rel_rms_difference
                );
            }
            img
        }
        RenderMethod::Gpu(method) => {
            settings.method = method;
            let d = vnm_render::headless_device()?;
            eprintln!(
                "adapter: {} ({:?}, {:?})",
                d.adapter.name, d.adapter.backend, d.adapter.device_type
            );
            let mut renderer = Renderer::new(d.device, d.queue, bake.clone())?;
            renderer.use_gpu_timestamps(d.timestamps)?;
            if let Some(env) = &env {
                renderer.set_environment(env);
            }
            // The timed frame is a whole frame: its light pass runs too.
            renderer.reuse_light_maps(false);
            match args.table_search.as_str() {
                "gpu" => renderer.gpu_table_search(true),
                "cpu" => renderer.gpu_table_search(false),
                _ => {}
            }
            match args.table_trace.as_str() {
                "gpu" => renderer.gpu_table_trace(true),
                "cpu" => renderer.gpu_table_trace(false),
                _ => {}
            }
            eprintln!("LUT in {} storage binding(s)", renderer.lut_bindings());
            // The first frame builds pipelines and targets; time the second.
            // A light bake's first frame builds its tau table, which the second reuses.
            let first = renderer.render(&settings)?;
            let mut timings = renderer.render(&settings)?;
            timings.tau_table_build = timings.tau_table_build.or(first.tau_table_build);
            if let (Some(t), Some(cells)) = (first.cell_table_build, renderer.cell_table()) {
                eprintln!(
                    "  light cells {:.2} ms (first frame: {} rows of {} pairs, {} cells a side, \
                     {:.2} MiB)",
                    t.as_secs_f64() * 1e3,
                    cells.row_count(),
                    cells.offsets_per_row(),
                    cells.grid,
                    crate::bake_stats::mib(cells.byte_len())
                );
            }
            let clock = crate::render_stats::timing_name(timings.timing);
            for (pass, t) in &timings.passes {
                eprintln!("  {pass:<7} {:8.2} ms ({clock})", t.as_secs_f64() * 1e3);
            }
            if let (Some(t), Some(table)) = (timings.tau_table_build, renderer.tau_table()) {
                let b = &table.build;
                let on = |gpu: bool| if gpu { "GPU" } else { "CPU" };
                eprintln!(
                    "  tau table {:.2} ms (first frame: search {:.2} ms on the {}, trace {:.2} ms \
                     on the {}, read-back {:.2} ms; {} pairs, {:.2} MiB, {} row(s) and {} \
                     pair(s) left to the CPU), {} tap(s) fell back to the ray-march",
                    t.as_secs_f64() * 1e3,
                    b.search.as_secs_f64() * 1e3,
                    on(b.gpu_search),
                    b.trace.as_secs_f64() * 1e3,
                    on(b.gpu_trace),
                    b.readback.as_secs_f64() * 1e3,
                    table.pair_count(),
                    crate::bake_stats::mib(table.byte_len()),
                    b.flagged_rows,
                    b.flagged_pairs,
                    renderer.tau_fallbacks()?
                );
            }
            if args.stats.is_some() {
                stats = Some(crate::render_stats::stats_json(
                    &d.adapter, &settings, &renderer, &timings,
                )?);
            }
            let frame = renderer.read_frame()?;
            background = frame.background();
            vnm_render::Aovs::from_frame(&frame)
        }
    };
    let radiance = crate::supersample::box_downsample(
        &aovs.radiance_rgba(),
        aovs.width as usize,
        factor as usize,
    );
    if let Some(p) = radiance.iter().find(|p| p.iter().any(|c| !c.is_finite())) {
        bail!("internal error: non-finite pixel {p:?}");
    }
    let background = background.map(|b| {
        crate::supersample::box_downsample_behind(
            &b,
            &aovs.radiance_rgba(),
            aovs.width as usize,
            factor as usize,
        )
    });
    let error_map = match (&reference, &args.compare) {
        (Some(reference), Some(path)) => {
            let c = crate::compare::compare(&radiance, &reference.pixels)
                .with_context(|| format!("comparing with {}", path.display()))?;
            println!(
                "compared with {}: {} px, rel RMSE {:.4}, mean ratio {:.4}",
                path.display(),
                c.pixels,
                c.rel_rmse,
                c.mean_ratio
            );
            args.error_map
                .is_some()
                .then(|| crate::compare::error_map(&radiance, &reference.pixels, args.error_scale))
        }
        _ => None,
    };
    write_outputs(
        args,
        (width, height),
        &aovs,
        (&radiance, background.as_deref()),
        error_map.as_deref(),
    )?;
    if let (Some(path), Some(json)) = (&args.stats, &stats) {
        crate::render_stats::write_atomically(path, json)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

/// A temporary sibling of `path` (same directory, so the final rename is atomic).
pub(crate) fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Writes the PNG (and EXR) to temporary files, then renames them into place; on any error no
/// temporary or partial output is left behind.
fn write_outputs(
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
        let rgba =
            vnm_render::tonemap::to_srgb8_over(radiance, background, args.exposure, args.tone_map);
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

//! `vnm render`: one headless frame of a scene or bake with any method, to PNG (+ linear EXR).
//! Its arguments ([`args`]), the per-medium overrides ([`media`]), the files it writes
//! ([`outputs`]) and the `--stats` JSON ([`stats`]).

mod args;
mod media;
mod objects;
mod outputs;
mod stats;

use std::time::Instant;

use anyhow::{bail, Context};
use vnm_render::{cpu, Lookup, Processor, RenderSettings, Renderer};

pub(crate) use args::RenderArgs;
use media::{apply_roughness, apply_scatter, apply_sigma_t, apply_translate, apply_turn};
use outputs::write_outputs;
use stats::{stats_json, timing_name};

use crate::atomic_file::write_atomically;
use crate::lights;
use crate::method::RenderMethod;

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
    let mut loaded = crate::scene_cache::load_scene_objects(&path, &options)
        .with_context(|| format!("loading {}", path.display()))?;
    let flagged = lights::from_flags(args.light, &args.point_light, &args.spot_light)?;
    let lit_by = if flagged.is_empty() {
        loaded.lights.iter().map(lights::from_scene).collect()
    } else {
        flagged
    };
    if loaded.objects.is_empty() {
        eprintln!(
            "note: {} has no translucent object: rendering its opaque surfaces only",
            path.display()
        );
    }
    if loaded.objects.len() != 1 {
        return objects::run(args, &path, loaded, &lit_by, clock);
    }
    let opaque = std::mem::take(&mut loaded.opaque);
    let (object_name, bake) = loaded
        .objects
        .pop()
        .context("internal error: a scene without a translucent object")?;
    let bake = std::sync::Arc::new(bake);
    eprintln!(
        "scene {}: {} media, {} opaque surfaces, {} surface voxels, LUT {:.1} MiB ({:.2} s)",
        path.display(),
        bake.media.len(),
        opaque.len(),
        bake.surface_voxels.len(),
        crate::bake_stats::mib(bake.lut.byte_len() as u64),
        clock.elapsed().as_secs_f64()
    );
    let mut settings = look(args, &bake, &lit_by, (&path, &loaded.cameras))?;
    apply_sigma_t(&mut settings, &bake, &args.sigma_t)?;
    apply_roughness(&mut settings, &bake, &args.roughness)?;
    apply_scatter(&mut settings, &bake, &args.scatter)?;
    apply_translate(&mut settings, (&object_name, &opaque), &args.translate)?;
    apply_turn(&mut settings, (&object_name, &opaque), &args.turn)?;
    if settings.ground && args.method == RenderMethod::Reference {
        bail!("--ground is drawn by the GPU passes: use it with a GPU method, not the reference");
    }
    let env = read_environment(args, &settings)?;
    let reference = read_reference(args)?;
    if args.stats.is_some() && args.method == RenderMethod::Reference {
        bail!("--stats measures the GPU passes: use it with a GPU method, not the reference");
    }
    let mut stats = None;
    let mut background: Option<Vec<[f32; 4]>> = None;
    let mut aovs = match args.method {
        RenderMethod::Reference => {
            let clock = Instant::now();
            // One tap is a delta kernel, which is its own converged limit.
            let taps = if settings.taps == 1 {
                1
            } else {
                args.reference_taps
            };
            let (mut img, convergence) =
                cpu::reference_with_opaque(&bake, &opaque, &settings, taps)?;
            let params = vnm_render::FrameParams::new(&bake, &settings)?;
            if settings.reflect {
                // Summed over the lights.
                for k in 0..settings.lights().count() {
                    let lit = settings.lit_by(k).expect("k < the light count");
                    let params = vnm_render::FrameParams::new(&bake, &lit)?;
                    cpu::add_reflection(&mut img, &bake, &params)?;
                }
            }
            if let Some(env) = &env {
                if settings.environment {
                    cpu::add_environment(&mut img, env, &settings, &params);
                }
            }
            if settings.background || !opaque.is_empty() {
                // The opaque surfaces lit exactly, and the environment behind.
                background = Some(cpu::reference_surroundings(
                    &bake,
                    &opaque,
                    &settings,
                    env.as_ref(),
                )?);
            }
            // After the reflections: it blends the transmission and sums the radiance anew.
            cpu::add_see_through(&mut img, &bake, &settings, &opaque, env.as_ref())?;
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
        RenderMethod::Gpu(_) => {
            let d = vnm_render::headless_device()?;
            eprintln!(
                "adapter: {} ({:?}, {:?})",
                d.adapter.name, d.adapter.backend, d.adapter.device_type
            );
            let mut renderer = Renderer::new(d.device, d.queue, bake.clone())?;
            renderer.set_opaque(&opaque)?;
            if let Some(env) = &env {
                renderer.set_environment(env);
            }
            configure(&mut renderer, args, d.timestamps)?;
            eprintln!("LUT in {} storage binding(s)", renderer.lut_bindings());
            // The first frame builds pipelines and targets; time the second.
            // A light bake's first frame builds its tau table, which the second reuses.
            let first = renderer.render(&settings)?;
            let mut timings = renderer.render(&settings)?;
            timings.tau_table_build = timings.tau_table_build.or(first.tau_table_build);
            timings.view_paths_trace = timings.view_paths_trace.or(first.view_paths_trace);
            if let Some(t) = first.view_paths_trace {
                eprintln!(
                    "  view paths {:.2} ms (first frame: the camera's paths through the media, \
                     traced on the CPU for the see-through term)",
                    t.as_secs_f64() * 1e3
                );
            }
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
            let clock = timing_name(timings.timing);
            for (pass, t) in &timings.passes {
                eprintln!("  {pass:<7} {:8.2} ms ({clock})", t.as_secs_f64() * 1e3);
            }
            if let (Some(t), Some(table)) = (timings.tau_table_build, renderer.tau_table()) {
                let b = &table.build;
                let on = |gpu: bool| if gpu { "GPU" } else { "CPU" };
                eprintln!(
                    "  tau table {:.2} ms (first frame: search {:.2} ms on the {}, trace {:.2} ms \
                     on the {}, read-back {:.2} ms; {} pairs, {} of them mirrored, {:.2} MiB, {} \
                     row(s) and {} pair(s) left to the CPU), {} tap(s) fell back to the ray-march",
                    t.as_secs_f64() * 1e3,
                    b.search.as_secs_f64() * 1e3,
                    on(b.gpu_search),
                    b.trace.as_secs_f64() * 1e3,
                    on(b.gpu_trace),
                    b.readback.as_secs_f64() * 1e3,
                    table.pair_count(),
                    b.mirrored_pairs,
                    crate::bake_stats::mib(table.byte_len()),
                    b.flagged_rows,
                    b.flagged_pairs,
                    renderer.tau_fallbacks()?
                );
            }
            if args.stats.is_some() {
                stats = Some(stats_json(
                    &object_name,
                    &d.adapter,
                    &settings,
                    &renderer,
                    &timings,
                )?);
            }
            let frame = renderer.read_frame()?;
            background = frame.background();
            vnm_render::Aovs::from_frame(&frame)
        }
    };
    // The renderers work in the object's bake frame: its positions and normals in the scene's
    // are turned and moved as the object is.
    let placement = vnm_render::model::opaque::ObjectPlacement::new(
        settings.object_offset,
        settings.object_turn,
        vnm_render::model::view::bounding_sphere(&bake.mesh.positions).0,
    );
    for p in aovs.pixels.iter_mut().filter(|p| p.mask > 0.5) {
        p.position = placement
            .scene_point(glam::Vec3::from(p.position))
            .to_array();
        p.normal = placement
            .scene_direction(glam::Vec3::from(p.normal))
            .to_array();
    }
    finish(
        args,
        &aovs,
        background,
        reference.as_ref(),
        stats.as_deref(),
    )
}

/// What the arguments set on a renderer (each object's in a scene of several): timestamps where
/// the device has them, every frame whole (the timed frame's light passes run too), the cell
/// table's fallback, where the tables are searched and traced.
fn configure(renderer: &mut Renderer, args: &RenderArgs, timestamps: bool) -> anyhow::Result<()> {
    renderer.use_gpu_timestamps(timestamps)?;
    renderer.reuse_light_maps(false);
    renderer.set_cell_fallback(args.lookup.is_none());
    match args.table_search.as_str() {
        "gpu" => renderer.set_table_search(Processor::Gpu),
        "cpu" => renderer.set_table_search(Processor::Cpu),
        _ => {}
    }
    match args.table_trace.as_str() {
        "gpu" => renderer.set_table_trace(Processor::Gpu),
        "cpu" => renderer.set_table_trace(Processor::Cpu),
        _ => {}
    }
    Ok(())
}

/// The settings every object of the scene shares, from the arguments: size (times the
/// supersampling), lights, camera, lookup, taps, light map, the switches; the media are
/// `bake`'s, not yet overridden. Fails on a bad argument, naming it.
fn look(
    args: &RenderArgs,
    bake: &vnm_bake::Bake,
    lit_by: &[lights::NamedLight],
    (path, cameras): (&std::path::Path, &[vnm_bake::SceneCamera]),
) -> anyhow::Result<RenderSettings> {
    let mut settings = RenderSettings::new(bake);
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
    lights::light(&mut settings, lit_by);
    for light in lit_by {
        eprintln!(
            "light \"{}\": {} (strength {:?})",
            light.name,
            light.light.type_name(),
            light.strength
        );
    }
    if let Some(camera) = args.camera {
        settings.camera_dir = camera.direction();
    }
    if let Some(name) = &args.scene_camera {
        let camera = cameras.iter().find(|c| c.name == *name).with_context(|| {
            let names: Vec<_> = cameras.iter().map(|c| format!("\"{}\"", c.name)).collect();
            format!(
                "--scene-camera {name}: {} has no camera of that name (cameras: {})",
                path.display(),
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            )
        })?;
        settings.camera_pose = Some(crate::lights::camera_pose(camera));
    }
    // The most accurate lookup by default (docs/DECISIONS.md): the light cell table, or the
    // smooth lookup where that table would be too large.
    settings.lookup = args.lookup.unwrap_or(Lookup::Cells);
    settings.taps = args.taps;
    if let Some(r) = args.radius {
        if !(r.is_finite() && r >= 0.0) {
            bail!("--radius {r}: must be finite and >= 0");
        }
        settings.radius = r;
    }
    settings.light_map = args.light_map;
    settings.tap_coverage = !args.point_taps;
    settings.raymarch_steps = (args.raymarch_steps > 0).then_some(args.raymarch_steps);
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
    settings.see_through = !args.no_see_through;
    settings.reflect = !args.no_reflect;
    settings.environment = !args.no_reflect;
    settings.background = !args.no_background;
    settings.ground = args.ground && !args.no_ground;
    if !args.env_rotation.is_finite() {
        bail!("--env-rotation {}: must be finite", args.env_rotation);
    }
    settings.env_rotation = args.env_rotation;
    if !(args.error_scale.is_finite() && args.error_scale > 0.0) {
        bail!("--error-scale {}: must be finite and > 0", args.error_scale);
    }
    if let RenderMethod::Gpu(method) = args.method {
        settings.method = method;
    }
    Ok(settings)
}

/// The environment the frame reflects and shows, read and prefiltered before any work (a bad
/// file fails before any output); `None` when the frame needs none.
fn read_environment(
    args: &RenderArgs,
    settings: &RenderSettings,
) -> anyhow::Result<Option<vnm_render::PrefilteredEnv>> {
    if !(settings.environment || settings.background || settings.ground) {
        return Ok(None);
    }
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
    Ok(Some(env))
}

/// The `--compare` image, read first: a bad one fails before any work or output.
fn read_reference(args: &RenderArgs) -> anyhow::Result<Option<crate::compare::LinearImage>> {
    let Some(path) = &args.compare else {
        return Ok(None);
    };
    let (width, height) = args.size;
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
    Ok(Some(image))
}

/// Downsamples the frame's AOVs (positions in the scene's frame) and what lies behind the
/// objects, compares them with the `--compare` image, and writes every output and the stats.
fn finish(
    args: &RenderArgs,
    aovs: &vnm_render::Aovs,
    background: Option<Vec<[f32; 4]>>,
    reference: Option<&crate::compare::LinearImage>,
    stats: Option<&str>,
) -> anyhow::Result<()> {
    let factor = args.supersample;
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
    let error_map = match (reference, &args.compare) {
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
        args.size,
        aovs,
        (&radiance, background.as_deref()),
        error_map.as_deref(),
    )?;
    if let (Some(path), Some(json)) = (&args.stats, stats) {
        write_atomically(path, json)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

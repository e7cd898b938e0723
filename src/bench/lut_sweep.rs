//! `vnm bench lut`: `--lut full` against `--lut light` over voxel resolution. Per scene, one CPU
//! reference (the kernel radius of one voxel at the base resolution, kept for every point), then
//! for each resolution and mode: bake seconds, file MiB, GPU MiB (the tau table among them),
//! the light table's build ms, the gather's median ms and the relative RMSE of the transmission
//! term against the reference. Writes lut.md, lut.csv and one chart per scene.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use vnm_bake::{BakeOptions, LutMode};
use vnm_render::{cpu, RenderSettings, Renderer};

use super::charts::lut_mode_chart;
use super::metrics;
use super::results::LutRow;
use crate::bake_stats::mib;

/// What `vnm bench lut` measures.
#[derive(Clone, Debug, clap::Args)]
pub(crate) struct LutSweepArgs {
    /// Scenes (default: the bundled cube_cavity); repeatable.
    #[arg(long = "scene")]
    pub(crate) scenes: Vec<PathBuf>,
    /// Voxel resolutions.
    #[arg(long, value_delimiter = ',', default_values_t = [16, 25, 40, 60, 80, 128])]
    pub(crate) res: Vec<u32>,
    /// The kernel radius is one voxel at this resolution, for every point and the reference.
    #[arg(long, default_value_t = 25)]
    pub(crate) base_res: u32,
    /// Side of the images (and the reference), pixels.
    #[arg(long, default_value_t = 128)]
    pub(crate) size: u32,
    /// Light-map side, texels.
    #[arg(long, default_value_t = 1024)]
    pub(crate) light_map: u32,
    /// Timed frames per point (the median gather is reported).
    #[arg(long, default_value_t = 5)]
    pub(crate) frames: u32,
    /// Taps of the reference's dense kernel.
    #[arg(long, default_value_t = cpu::DEFAULT_REFERENCE_TAPS)]
    pub(crate) reference_taps: u32,
    /// Full bakes whose LUT would exceed this many MiB are skipped (and reported as such).
    #[arg(long, default_value_t = 256)]
    pub(crate) max_lut_mib: u64,
    /// Output directory.
    #[arg(long, default_value = "bench-lut")]
    pub(crate) out: PathBuf,
}

fn short(e: &anyhow::Error) -> String {
    format!("{e:#}")
        .lines()
        .next()
        .unwrap_or_default()
        .replace(['|', ','], ";")
}

/// Runs the sweep and writes its outputs.
pub(crate) fn bench_lut(args: &LutSweepArgs) -> anyhow::Result<()> {
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let scenes = if args.scenes.is_empty() {
        vec![crate::scene_cache::BUNDLED_SCENES[0].path()]
    } else {
        args.scenes.clone()
    };
    let gpu = vnm_render::headless_device()?;
    let mut rows = Vec::new();
    let mut per_scene = Vec::new();
    for path in &scenes {
        let name = path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_else(|| path.display().to_string());
        let scene_rows = measure_scene(&gpu, path, &name, args)?;
        rows.extend(scene_rows.iter().cloned());
        per_scene.push((name, scene_rows));
    }
    let adapter = &gpu.adapter;
    let mut md = format!(
        "Adapter: {} ({:?}); {}x{} px, {}² light map, kernel radius one voxel at res {}; \
         table ms = build of the light-space table (first frame: VNM read-back, pair search, tracing, upload); gather ms = median of {} \
         frames; rel RMSE of the transmission term against the CPU reference ({} taps).\n\n\
         | scene | res | lut | S | bake s | file MiB | GPU MiB | table MiB | table ms | gather ms | rel RMSE | fallbacks | note |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        adapter.name,
        adapter.backend,
        args.size,
        args.size,
        args.light_map,
        args.base_res,
        args.frames,
        args.reference_taps
    );
    let mut csv = String::from(
        "scene,res,lut,surface_voxels,bake_s,file_mib,gpu_mib,table_mib,table_ms,gather_ms,rel_rmse,fallbacks,note\n",
    );
    let opt = |v: Option<f64>, digits: usize| v.map_or(String::new(), |v| format!("{v:.digits$}"));
    for r in &rows {
        md.push_str(&format!(
            "| {} | {} | {} | {} | {:.2} | {:.2} | {:.1} | {:.2} | {} | {} | {} | {} | {} |\n",
            r.scene,
            r.res,
            r.mode,
            r.surface_voxels,
            r.bake_s,
            r.file_mib,
            r.gpu_mib,
            r.table_mib,
            opt(r.table_ms, 0),
            opt(r.gather_ms, 1),
            opt(r.rel_rmse, 4),
            r.fallbacks,
            r.note
        ));
        csv.push_str(&format!(
            "{},{},{},{},{:.3},{:.3},{:.3},{:.3},{},{},{},{},{}\n",
            r.scene,
            r.res,
            r.mode,
            r.surface_voxels,
            r.bake_s,
            r.file_mib,
            r.gpu_mib,
            r.table_mib,
            opt(r.table_ms, 1),
            opt(r.gather_ms, 2),
            opt(r.rel_rmse, 5),
            r.fallbacks,
            r.note
        ));
    }
    for (file, text) in [("lut.md", &md), ("lut.csv", &csv)] {
        let p = args.out.join(file);
        std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
    }
    println!("{md}");
    for (name, scene_rows) in &per_scene {
        let chart = args.out.join(format!(
            "lut-{}.png",
            name.rsplit_once('.').map_or(name.as_str(), |(s, _)| s)
        ));
        lut_mode_chart(name, scene_rows, &chart)?;
        println!("wrote {}", chart.display());
    }
    Ok(())
}

fn measure_scene(
    gpu: &vnm_render::HeadlessDevice,
    path: &Path,
    name: &str,
    args: &LutSweepArgs,
) -> anyhow::Result<Vec<LutRow>> {
    let scene =
        vnm_bake::load_scene(path).with_context(|| format!("loading {}", path.display()))?;
    let bake_at = |res: u32, lut: LutMode| {
        vnm_bake::bake(
            &scene,
            &BakeOptions {
                res,
                lut,
                max_lut_bytes: args.max_lut_mib.saturating_mul(1 << 20),
                ..BakeOptions::default()
            },
        )
    };
    // The reference and the settings every point shares, from a light bake at the base res.
    let base = bake_at(args.base_res, LutMode::Light)
        .with_context(|| format!("{name}: baking at --res {}", args.base_res))?;
    let mut settings = RenderSettings::new(&base);
    settings.width = args.size;
    settings.height = args.size;
    settings.light_map = args.light_map;
    settings.reflect = false;
    eprintln!("{name}: reference {0}x{0} (CPU)", args.size);
    let reference = cpu::reference(&base, &settings, args.reference_taps)
        .with_context(|| format!("{name}: the reference"))?;
    let mut mask: Option<Vec<bool>> = None;
    // Each bake is written here to measure its file, then removed.
    let file = args.out.join(".lut-sweep-bake.vnm");
    let mut rows = Vec::new();
    for &res in &args.res {
        for mode in [LutMode::Full, LutMode::Light] {
            eprintln!("{name}: res {res}, {mode}");
            let clock = Instant::now();
            let bake = match bake_at(res, mode) {
                Ok(b) => std::sync::Arc::new(b),
                Err(e) => {
                    let note = format!("not baked: {}", short(&e.into()));
                    rows.push(LutRow::empty(name, res, mode, note));
                    continue;
                }
            };
            let bake_s = clock.elapsed().as_secs_f64();
            vnm_bake::write_bake(&bake, &file)?;
            let file_mib = mib(std::fs::metadata(&file)?.len());
            std::fs::remove_file(&file)?;
            let mut row = LutRow {
                surface_voxels: bake.surface_voxels.len(),
                bake_s,
                file_mib,
                ..LutRow::empty(name, res, mode, String::new())
            };
            match measure_point(gpu, &bake, &settings, &reference, &mut mask, args, &mut row) {
                Ok(()) => {}
                Err(e) => row.note = format!("not rendered: {}", short(&e)),
            }
            rows.push(row);
        }
    }
    Ok(rows)
}

fn measure_point(
    gpu: &vnm_render::HeadlessDevice,
    bake: &std::sync::Arc<vnm_bake::Bake>,
    settings: &RenderSettings,
    reference: &[[f32; 4]],
    mask: &mut Option<Vec<bool>>,
    args: &LutSweepArgs,
    row: &mut LutRow,
) -> anyhow::Result<()> {
    let mut renderer = Renderer::new(gpu.device.clone(), gpu.queue.clone(), bake.clone())?;
    let mut s = settings.clone();
    let first = renderer.render(&s)?;
    row.table_ms = first.tau_table_build.map(|t| t.as_secs_f64() * 1e3);
    row.fallbacks = renderer.tau_fallbacks()?;
    let frame = renderer.read_frame()?;
    let mask = mask.get_or_insert_with(|| metrics::object_mask(reference, &frame.radiance));
    row.rel_rmse = metrics::error_stats(&frame.radiance, reference, mask).map(|e| e.rel_rmse);
    let resources = renderer.gpu_resources();
    row.gpu_mib = mib(resources.iter().map(|r| r.bytes).sum());
    row.table_mib = mib(resources
        .iter()
        .filter(|r| r.tau_table)
        .map(|r| r.bytes)
        .sum());
    s.timed = true;
    let mut gather = Vec::new();
    for _ in 0..args.frames.max(1) {
        let t = renderer.render(&s)?;
        gather.extend(
            t.passes
                .iter()
                .filter(|(p, _)| *p == "gather")
                .map(|(_, d)| d.as_secs_f64() * 1e3),
        );
    }
    row.gather_ms = metrics::median(&gather);
    Ok(())
}

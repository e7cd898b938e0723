//! Measures the points of a scene: bake once per (resolution, LUT method), render every point at
//! the error size and compare with the cached reference over the object mask, then time it at
//! the timing size (median of many frames after warm-up, interleaved across the points of a
//! bake and light-map size so that changes in machine load hit every point alike).

use std::collections::HashMap;
use std::path::Path;
use std::time::Instant;

use anyhow::Context;
use indicatif::ProgressBar;
use vnm_bake::BakeOptions;
use vnm_render::{cpu, RenderSettings, Renderer};

use super::metrics::{self, ErrorStats};
use super::plan::{BakeKey, Point};
use super::results::{method_label, MeasureConfig, PassMs, Row, SceneResult};
use crate::bake_stats::BakeStats;

/// `settings` for `point` at `size`² (the baseline's radius, media and views).
fn point_settings(base: &RenderSettings, point: &Point, size: u32, timed: bool) -> RenderSettings {
    let mut s = base.clone();
    s.width = size;
    s.height = size;
    s.method = point.method;
    s.lookup = point.lookup;
    s.taps = point.taps;
    s.light_map = point.light_map;
    s.raymarch_steps = point.steps;
    // The bench measures the transmission term (what the methods differ in): the reflect pass,
    // the same for every method, is left out of its frame times.
    s.reflect = false;
    s.timed = timed;
    s
}

/// The error of `point` against `reference`: one frame at the error size. The first frame of a
/// scene fixes the object mask (the camera pass is the same for every point of a scene).
fn error_of(
    renderer: &mut Renderer,
    base: &RenderSettings,
    point: &Point,
    (reference, regions): (&[[f32; 4]], &[metrics::Region]),
    mask: &mut Option<Vec<bool>>,
    config: &MeasureConfig,
) -> anyhow::Result<ErrorStats> {
    let s = point_settings(base, point, config.error_size, false);
    renderer.render(&s)?;
    let frame = renderer.read_frame()?;
    let mask = mask.get_or_insert_with(|| metrics::object_mask(reference, &frame.radiance));
    metrics::error_stats_by_region(&frame.radiance, reference, mask, regions)
        .context("no object pixel is covered in both the reference and the image")
}

/// Per-pass samples (ms) of one point's timed frames.
#[derive(Default)]
struct Samples {
    per_pass: HashMap<&'static str, Vec<f64>>,
    totals: Vec<f64>,
}

impl Samples {
    fn medians(&self) -> PassMs {
        let pass = |name: &str| {
            self.per_pass
                .get(name)
                .and_then(|v| metrics::median(v))
                .unwrap_or(0.0)
        };
        PassMs {
            light: pass("light"),
            camera: pass("camera"),
            gather: pass("gather"),
            frame: metrics::median(&self.totals).unwrap_or(0.0),
        }
    }
}

/// Times `points` (same bake, same light-map size, so no target changes between them) at the
/// timing size: `warmup` untimed frames each, then `frames` rounds of one timed frame per point,
/// interleaved so that a change in machine load affects every point alike.
fn time_points(
    renderer: &mut Renderer,
    base: &RenderSettings,
    points: &[Point],
    config: &MeasureConfig,
) -> anyhow::Result<Vec<PassMs>> {
    let settings: Vec<RenderSettings> = points
        .iter()
        .map(|p| point_settings(base, p, config.timing_size, true))
        .collect();
    for s in &settings {
        for _ in 0..config.warmup {
            renderer.render(s)?;
        }
    }
    let mut samples: Vec<Samples> = points.iter().map(|_| Samples::default()).collect();
    for _ in 0..config.frames.max(1) {
        for (s, acc) in settings.iter().zip(&mut samples) {
            let t = renderer.render(s)?;
            let mut total = 0.0;
            for (name, d) in &t.passes {
                let ms = d.as_secs_f64() * 1e3;
                acc.per_pass.entry(name).or_default().push(ms);
                total += ms;
            }
            acc.totals.push(total);
        }
    }
    Ok(samples.iter().map(Samples::medians).collect())
}

fn short(e: &anyhow::Error) -> String {
    format!("{e:#}")
        .lines()
        .next()
        .unwrap_or_default()
        .replace(['|', ','], ";")
}

/// Measures `points` (grouped by bake, the baseline bake first) of the scene at `path`.
pub(crate) fn measure_scene(
    gpu: &vnm_render::HeadlessDevice,
    path: &Path,
    base_res: u32,
    points: &[Point],
    config: &MeasureConfig,
    progress: &ProgressBar,
) -> anyhow::Result<SceneResult> {
    let name = path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string());
    let scene =
        vnm_bake::load_scene(path).with_context(|| format!("loading {}", path.display()))?;
    let mut keys: Vec<BakeKey> = Vec::new();
    for p in points {
        if !keys.contains(&p.bake) {
            keys.push(p.bake);
        }
    }
    let mut base_settings: Option<RenderSettings> = None;
    let mut reference: Vec<[f32; 4]> = Vec::new();
    let mut reference_s = 0.0;
    let mut reference_convergence = None;
    let mut regions: Vec<metrics::Region> = Vec::new();
    let mut mask: Option<Vec<bool>> = None;
    let mut rows = Vec::new();
    for key in keys {
        let here: Vec<&Point> = points.iter().filter(|p| p.bake == key).collect();
        progress.set_message(format!("{name}: baking {}³ {}", key.res, key.lut));
        let options = BakeOptions {
            res: key.res,
            method: key.lut,
            max_lut_bytes: config.max_lut_mib.saturating_mul(1 << 20),
            ..BakeOptions::default()
        };
        let clock = Instant::now();
        let bake = match vnm_bake::bake(&scene, &options) {
            Ok(b) => std::sync::Arc::new(b),
            Err(e) if base_settings.is_some() => {
                let note = format!("not baked: {}", short(&e.into()));
                for p in here {
                    rows.push(Row {
                        point: *p,
                        bake: BakeStats::default(),
                        ms: None,
                        error: None,
                        note: note.clone(),
                    });
                    progress.inc(1);
                }
                continue;
            }
            Err(e) => {
                return Err(anyhow::Error::new(e)
                    .context(format!("{name}: baking the baseline at {}³", key.res)))
            }
        };
        let stats = BakeStats::of(&bake, clock.elapsed().as_secs_f64());
        let base = match &base_settings {
            Some(b) => b.clone(),
            None => {
                // The first bake is the baseline: it fixes the radius (one of its voxels), the
                // media and views, and gives the reference.
                let mut s = RenderSettings::new(&bake);
                s.width = config.error_size;
                s.height = config.error_size;
                s.tap_coverage = !config.point_taps;
                progress.set_message(format!(
                    "{name}: reference {0}x{0}, {1} taps (CPU)",
                    config.error_size, config.reference_taps
                ));
                let clock = Instant::now();
                let (aovs, convergence) =
                    cpu::reference_with_convergence(&bake, &s, config.reference_taps)
                        .with_context(|| format!("{name}: the reference"))?;
                reference = aovs.radiance_rgba();
                let normals: Vec<[f32; 3]> = aovs.pixels.iter().map(|p| p.normal).collect();
                regions = metrics::regions(&normals, s.light.towards(glam::Vec3::ZERO));
                reference_convergence = convergence;
                reference_s = clock.elapsed().as_secs_f64();
                progress.inc(1);
                base_settings = Some(s.clone());
                s
            }
        };
        let mut renderer = match Renderer::new(gpu.device.clone(), gpu.queue.clone(), bake.clone())
        {
            // Every timed frame runs its light pass (a viewer reuses it until the light moves).
            Ok(mut r) => {
                r.reuse_light_maps(false);
                r
            }
            Err(e) => {
                let note = format!("not rendered: {}", short(&e.into()));
                for p in here {
                    rows.push(Row {
                        point: *p,
                        bake: stats.clone(),
                        ms: None,
                        error: None,
                        note: note.clone(),
                    });
                    progress.inc(1);
                }
                continue;
            }
        };
        // Timestamps where the device has them (real GPUs); the wall clock on llvmpipe.
        if let Err(e) = renderer.use_gpu_timestamps(gpu.timestamps) {
            tracing::warn!("GPU timestamps unavailable, timing with the wall clock: {e}");
        }
        // Errors first, one frame per point at the error size.
        let mut measured: Vec<(Point, Result<ErrorStats, String>)> = Vec::new();
        for p in &here {
            progress.set_message(format!(
                "{name}: error of {} {}³ {} taps {} map {}",
                method_label(p.method, p.lookup),
                key.res,
                p.taps,
                p.light_map,
                p.steps.map_or("dda".to_string(), |n| format!("{n} steps")),
            ));
            let e = error_of(
                &mut renderer,
                &base,
                p,
                (&reference, &regions),
                &mut mask,
                config,
            )
            .map_err(|e| format!("failed: {}", short(&e)));
            measured.push((**p, e));
        }
        // Then timings, interleaved over the points that share a light-map size.
        let mut maps: Vec<u32> = measured.iter().map(|(p, _)| p.light_map).collect();
        maps.sort_unstable();
        maps.dedup();
        let mut timings: HashMap<Point, Result<PassMs, String>> = HashMap::new();
        for map in maps {
            let group: Vec<Point> = measured
                .iter()
                .filter(|(p, e)| p.light_map == map && e.is_ok())
                .map(|(p, _)| *p)
                .collect();
            if group.is_empty() {
                continue;
            }
            progress.set_message(format!(
                "{name}: timing {} points at {}³, {map} map",
                group.len(),
                key.res
            ));
            match time_points(&mut renderer, &base, &group, config) {
                Ok(ms) => {
                    for (p, m) in group.iter().zip(ms) {
                        timings.insert(*p, Ok(m));
                    }
                }
                Err(e) => {
                    for p in &group {
                        timings.insert(*p, Err(format!("timing failed: {}", short(&e))));
                    }
                }
            }
        }
        for (p, e) in measured {
            let (ms, error, note) = match (e, timings.remove(&p)) {
                (Ok(e), Some(Ok(ms))) => (Some(ms), Some(e), String::new()),
                (Ok(e), Some(Err(note))) => (None, Some(e), note),
                (Ok(e), None) => (None, Some(e), "not timed".to_string()),
                (Err(note), _) => (None, None, note),
            };
            rows.push(Row {
                point: p,
                bake: stats.clone(),
                ms,
                error,
                note,
            });
            progress.inc(1);
        }
    }
    let base = base_settings.context("no point to measure")?;
    Ok(SceneResult {
        name,
        base_res,
        radius: base.radius,
        reference_s,
        reference_convergence,
        reference_pixels: reference.iter().filter(|p| p[3] > 0.5).count(),
        mask_pixels: mask.map_or(0, |m| m.iter().filter(|b| **b).count()),
        rows,
    })
}

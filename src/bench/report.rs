//! results.csv (one row per point) and results.md (readable tables) of a sweep.

use std::fmt::Write as _;

use super::results::{method_label, MeasureConfig, Row, SceneResult};

/// The machine and adapter of a run, recorded in every CSV row and in the Markdown header.
#[derive(Clone, Debug)]
pub(crate) struct Machine {
    /// The adapter: name, driver, backend, device type (Cpu = a software adapter).
    pub(crate) adapter: wgpu::AdapterInfo,
    /// CPU model.
    pub(crate) cpu: String,
    /// Logical cores available to this process.
    pub(crate) cores: usize,
    /// Whether pass times come from GPU timestamp queries.
    pub(crate) timestamps: bool,
}

/// The bench's device and the machine it runs on, the adapter named on stderr (a software
/// adapter said to be one).
pub(crate) fn bench_device() -> anyhow::Result<(vnm_render::HeadlessDevice, Machine)> {
    use anyhow::Context;
    let gpu = vnm_render::headless_device().context("the bench needs a GPU adapter")?;
    let machine = Machine::detect(&gpu);
    eprintln!(
        "adapter: {}{}",
        machine.adapter_label(""),
        if machine.is_software() {
            " — a software adapter: timings are CPU rasterisation, not GPU"
        } else {
            ""
        }
    );
    Ok((gpu, machine))
}

impl Machine {
    /// The machine this runs on and the adapter of `gpu`.
    pub(crate) fn detect(gpu: &vnm_render::HeadlessDevice) -> Self {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|s| {
                s.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split_once(':'))
                    .map(|(_, v)| v.trim().to_string())
            })
            .unwrap_or_else(|| std::env::consts::ARCH.to_string());
        Self {
            adapter: gpu.adapter.clone(),
            cpu,
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            timestamps: gpu.timestamps,
        }
    }

    /// Driver name and info.
    pub(crate) fn driver(&self) -> String {
        let a = &self.adapter;
        format!("{} {}", a.driver, a.driver_info).trim().to_string()
    }

    /// Backend (Vulkan, GL, ...).
    pub(crate) fn backend(&self) -> String {
        format!("{:?}", self.adapter.backend)
    }

    /// Device type (Cpu = a software adapter).
    pub(crate) fn device_type(&self) -> String {
        format!("{:?}", self.adapter.device_type)
    }

    /// `name (driver, backend, device type<note>)`.
    pub(crate) fn adapter_label(&self, note: &str) -> String {
        format!(
            "{} ({}, {}, {}{note})",
            self.adapter.name,
            self.driver(),
            self.backend(),
            self.device_type()
        )
    }

    /// How pass times are measured.
    pub(crate) fn clock(&self) -> &'static str {
        if self.timestamps {
            "GPU timestamp queries per pass"
        } else {
            "wall clock after `device.poll` per pass"
        }
    }

    /// Whether the adapter is a software rasteriser (lavapipe, llvmpipe, WARP).
    pub(crate) fn is_software(&self) -> bool {
        self.adapter.device_type == wgpu::DeviceType::Cpu
    }
}

/// Quotes a CSV field when it needs it (RFC 4180).
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or(String::new(), |v| format!("{v:.digits$}"))
}

/// Significant-figure formatting for errors (which span decades).
fn sig(v: Option<f64>) -> String {
    match v {
        None => String::new(),
        Some(v) if !v.is_finite() => "inf".into(),
        Some(0.0) => "0".into(),
        Some(v) => format!("{v:.3e}"),
    }
}

/// The LUT column: the LUT method where the method reads a LUT.
fn lut_of(row: &Row) -> String {
    match row.point.method {
        vnm_render::Method::Vnm => row.point.bake.lut.to_string(),
        _ => "-".into(),
    }
}

/// The lookup column: `vnm`'s LUT lookup, `-` for the other methods.
fn lookup_of(row: &Row) -> String {
    match row.point.method {
        vnm_render::Method::Vnm => row.point.lookup.to_string(),
        _ => "-".into(),
    }
}

fn steps_of(row: &Row) -> String {
    match (row.point.method, row.point.steps) {
        (vnm_render::Method::Raymarch, None) => "dda".into(),
        (_, Some(n)) => n.to_string(),
        _ => "-".into(),
    }
}

/// The CSV header.
pub(crate) const CSV_HEADER: &str = "scene,axis,method,lookup,lut,res,grid,surface_voxels,lut_channels,lut_bytes,bake_s,labels_s,lut_s,light_map,taps,raymarch_steps,radius,error_size,timing_size,warmup,frames,light_ms,camera_ms,gather_ms,frame_ms,rel_rmse,p99_rel,lit_seen_rel_rmse,through_rel_rmse,mask_pixels,reference_taps,adapter,driver,backend,device_type,cpu,cores,note";

/// results.csv: one row per point.
pub(crate) fn csv(scenes: &[SceneResult], config: &MeasureConfig, machine: &Machine) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for scene in scenes {
        for row in &scene.rows {
            let b = &row.bake;
            let fields = [
                scene.name.clone(),
                row.point.axis.to_string(),
                row.point.method.to_string(),
                lookup_of(row),
                lut_of(row),
                row.point.bake.res.to_string(),
                b.grid(),
                b.surface_voxels.to_string(),
                b.channels.to_string(),
                b.lut_bytes.to_string(),
                format!("{:.4}", b.bake_s),
                format!("{:.4}", b.labels_s()),
                format!("{:.4}", b.timings.lut_s),
                row.point.light_map.to_string(),
                row.point.taps.to_string(),
                steps_of(row),
                format!("{}", scene.radius),
                config.error_size.to_string(),
                config.timing_size.to_string(),
                config.warmup.to_string(),
                config.frames.to_string(),
                opt(row.ms.map(|m| m.light), 4),
                opt(row.ms.map(|m| m.camera), 4),
                opt(row.ms.map(|m| m.gather), 4),
                opt(row.ms.map(|m| m.frame), 4),
                opt(row.error.map(|e| e.rel_rmse), 6),
                opt(row.error.map(|e| e.p99), 6),
                opt(row.error.and_then(|e| e.lit_seen_rel_rmse), 6),
                opt(row.error.and_then(|e| e.through_rel_rmse), 6),
                row.error.map_or(String::new(), |e| e.pixels.to_string()),
                config.reference_taps.to_string(),
                machine.adapter.name.clone(),
                machine.driver(),
                machine.backend(),
                machine.device_type(),
                machine.cpu.clone(),
                machine.cores.to_string(),
                row.note.clone(),
            ];
            let line: Vec<String> = fields.iter().map(|f| csv_field(f)).collect();
            out.push_str(&line.join(","));
            out.push('\n');
        }
    }
    out
}

/// results.md: the run's header and one table per scene.
pub(crate) fn markdown(
    scenes: &[SceneResult],
    config: &MeasureConfig,
    machine: &Machine,
    command: &str,
) -> String {
    let mut out = String::new();
    let kind = if machine.is_software() {
        "software adapter, no GPU"
    } else {
        "hardware adapter"
    };
    let _ = writeln!(out, "Command: `{command}`\n");
    let _ = writeln!(
        out,
        "Adapter: {}. Machine: {} cores, {}.\n",
        machine.adapter_label(&format!("; {kind}")),
        machine.cores,
        machine.cpu
    );
    let _ = writeln!(
        out,
        "Error images and the reference: {0}x{0}; timed frames: {1}x{1}, median of {2} after {3} \
         warm-up; times are {5}. Reference: {4} taps (CPU). `lit+seen` and `through` split the \
         rel RMSE by region: pixels whose visible face also faces the light, and pixels lit only \
         through the medium. Gather taps: {6}.\n",
        config.error_size,
        config.timing_size,
        config.frames,
        config.warmup,
        config.reference_taps,
        machine.clock(),
        if config.point_taps {
            "point taps (`--point-taps`)"
        } else {
            "coverage-weighted"
        }
    );
    for scene in scenes {
        let _ = writeln!(
            out,
            "### {} (baseline {}³, {} taps, {} map, radius {:.4})\n",
            scene.name,
            scene.base_res,
            super::plan::BASE_TAPS,
            super::plan::BASE_LIGHT_MAP,
            scene.radius
        );
        let convergence = scene.reference_convergence.map_or(String::new(), |c| {
            format!(
                " Convergence: {} taps differ from {} by {:.2e} rel RMS.",
                c.taps, c.coarse_taps, c.rel_rms_difference
            )
        });
        let _ = writeln!(
            out,
            "Reference: {:.1} s; {} px covered, {} in the object mask.{convergence}\n",
            scene.reference_s, scene.reference_pixels, scene.mask_pixels
        );
        out.push_str(
            "| axis | method | LUT | res | S | LUT MiB | bake s | map | taps | steps | light ms | gather ms | frame ms | rel RMSE | p99 rel | lit+seen | through | note |\n\
             |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        for row in &scene.rows {
            let b = &row.bake;
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} | {:.1} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                row.point.axis,
                method_label(row.point.method, row.point.lookup),
                lut_of(row),
                row.point.bake.res,
                b.surface_voxels,
                b.lut_mib(),
                b.bake_s,
                row.point.light_map,
                row.point.taps,
                steps_of(row),
                opt(row.ms.map(|m| m.light), 2),
                opt(row.ms.map(|m| m.gather), 2),
                opt(row.ms.map(|m| m.frame), 2),
                sig(row.error.map(|e| e.rel_rmse)),
                sig(row.error.map(|e| e.p99)),
                sig(row.error.and_then(|e| e.lit_seen_rel_rmse)),
                sig(row.error.and_then(|e| e.through_rel_rmse)),
                row.note,
            );
        }
        out.push('\n');
    }
    out.push_str(&targets(scenes));
    out
}

/// The row of `method` at the baseline (with the default lookup), when it was measured.
fn baseline(scene: &SceneResult, method: vnm_render::Method) -> Option<&Row> {
    baseline_with(scene, method, super::plan::BASE_LOOKUP)
}

/// The row of `method` with `lookup` at the baseline, when it was measured.
fn baseline_with(
    scene: &SceneResult,
    method: vnm_render::Method,
    lookup: vnm_render::Lookup,
) -> Option<&Row> {
    scene.rows.iter().find(|r| {
        r.point.axis == super::plan::Axis::Baseline
            && r.point.method == method
            && r.point.lookup == lookup
            && r.ms.is_some()
            && r.error.is_some()
    })
}

fn verdict(ok: bool) -> &'static str {
    if ok {
        "met"
    } else {
        "missed"
    }
}

/// The product's speed and accuracy targets, evaluated on this run's baseline rows: `vnm` gather within 1.3x of
/// `tsm`, `vnm` relative RMSE at least 3x lower than `tsm`, and `vnm` faster than `raymarch` at
/// equal or lower relative RMSE (baseline against baseline, then any `vnm` point against the
/// `raymarch` baseline).
pub(crate) fn targets(scenes: &[SceneResult]) -> String {
    use vnm_render::Method;
    let mut out = String::from("### Targets (this run)\n\n");
    for scene in scenes {
        let (Some(vnm), Some(tsm)) = (baseline(scene, Method::Vnm), baseline(scene, Method::Tsm))
        else {
            continue;
        };
        let (vm, ve) = (
            vnm.ms.unwrap_or_default(),
            vnm.error.map_or(f64::NAN, |e| e.rel_rmse),
        );
        let (tm, te) = (
            tsm.ms.unwrap_or_default(),
            tsm.error.map_or(f64::NAN, |e| e.rel_rmse),
        );
        let ratio = vm.gather / tm.gather;
        let _ = writeln!(
            out,
            "- {}: vnm gather / tsm gather = {:.2} / {:.2} ms = {ratio:.2}x (target <= 1.3x: {}); \
             tsm rel RMSE / vnm rel RMSE = {te:.3} / {ve:.3} = {:.1}x (target >= 3x: {}).",
            scene.name,
            vm.gather,
            tm.gather,
            verdict(ratio <= 1.3),
            te / ve,
            verdict(te / ve >= 3.0),
        );
        if let Some(rm) = baseline(scene, Method::Raymarch) {
            let (rms, re) = (
                rm.ms.unwrap_or_default(),
                rm.error.map_or(f64::NAN, |e| e.rel_rmse),
            );
            let _ = writeln!(
                out,
                "  vnm against raymarch at the baseline: gather {:.2} vs {:.2} ms, frame {:.2} vs \
                 {:.2} ms, rel RMSE {ve:.3} vs {re:.3} (faster at equal or lower error: {}).",
                vm.gather,
                rms.gather,
                vm.frame,
                rms.frame,
                verdict(vm.gather < rms.gather && ve <= re),
            );
            let best = scene
                .rows
                .iter()
                .filter(|r| r.point.method == Method::Vnm)
                .filter_map(|r| Some((r, r.ms?, r.error?.rel_rmse)))
                .filter(|(_, ms, e)| ms.gather < rms.gather && *e <= re)
                .min_by(|a, b| a.2.total_cmp(&b.2));
            match best {
                Some((r, ms, e)) => {
                    let _ = writeln!(
                        out,
                        "  Best vnm point faster than the raymarch baseline at equal or lower \
                         error: {}³ {} LUT, {} taps, {} map: gather {:.2} ms, rel RMSE {e:.3}.",
                        r.point.bake.res,
                        lut_of(r),
                        r.point.taps,
                        r.point.light_map,
                        ms.gather,
                    );
                }
                None => {
                    let _ = writeln!(
                        out,
                        "  No vnm point is faster than the raymarch baseline at equal or lower error."
                    );
                }
            }
        }
    }
    out.push_str(&lookup_targets(scenes));
    out.push_str(&equal_error(scenes));
    out
}

/// How a configuration is named in [`equal_error`].
fn point_name(r: &Row) -> String {
    use vnm_render::Method;
    match (r.point.method, r.point.steps) {
        (Method::Vnm, _) => format!("vnm ({} lookup)", r.point.lookup),
        (Method::Raymarch, Some(n)) => format!("raymarch ({n} steps)"),
        (Method::Raymarch, None) => "raymarch (DDA)".to_string(),
        (m, _) => m.to_string(),
    }
}

/// Speed at equal error, per scene: for each of `vnm`'s lookups at the baseline, the cheapest
/// measured point of every other method (tsm, raymarch at each step count, vnm's other lookups)
/// whose rel RMSE is at most that lookup's, and how much faster `vnm` is than it; or that no
/// point of that method reaches the error (and its best).
pub(crate) fn equal_error(scenes: &[SceneResult]) -> String {
    use vnm_render::{Lookup, Method};
    let mut out = String::from(
        "\n### Speed at equal error (this run)\n\nGather ms of the cheapest point of each other \
         method at or under `vnm`'s rel RMSE (every measured point counts: taps, light maps, \
         resolutions, step counts).\n\n",
    );
    let measured = |r: &Row| Some((r.ms?.gather, r.error?.rel_rmse));
    for scene in scenes {
        for lookup in [Lookup::Cells, Lookup::Smooth, Lookup::Nearest] {
            let Some(vnm) = baseline_with(scene, Method::Vnm, lookup) else {
                continue;
            };
            let Some((vt, ve)) = measured(vnm) else {
                continue;
            };
            let _ = writeln!(
                out,
                "- {}, vnm ({lookup} lookup) at the baseline: gather {vt:.2} ms, rel RMSE {:.2} %.",
                scene.name,
                ve * 100.0
            );
            // What `vnm` is compared with: a method, or `vnm` with another lookup.
            let others = [
                ("tsm", Some(Method::Tsm)),
                ("raymarch", Some(Method::Raymarch)),
                ("vnm with another lookup", None),
            ];
            for (name, method) in others {
                let of = |r: &Row| match method {
                    Some(m) => r.point.method == m,
                    None => r.point.method == Method::Vnm && r.point.lookup != lookup,
                };
                let points: Vec<(&Row, f64, f64)> = scene
                    .rows
                    .iter()
                    .filter(|r| of(r))
                    .filter_map(|r| measured(r).map(|(t, e)| (r, t, e)))
                    .collect();
                if points.is_empty() {
                    continue;
                }
                let reaching = points
                    .iter()
                    .filter(|(_, _, e)| *e <= ve)
                    .min_by(|a, b| a.1.total_cmp(&b.1));
                match reaching {
                    Some(&(r, t, e)) => {
                        let _ = writeln!(
                            out,
                            "  - {name}: {} ({}³, {} taps) reaches it at {t:.2} ms ({:.2} %): vnm \
                             is {:.2}x {}.",
                            point_name(r),
                            r.point.bake.res,
                            r.point.taps,
                            e * 100.0,
                            if t >= vt { t / vt } else { vt / t },
                            if t >= vt { "faster" } else { "slower" },
                        );
                    }
                    None => {
                        let (r, t, e) = points
                            .iter()
                            .min_by(|a, b| a.2.total_cmp(&b.2))
                            .expect("not empty");
                        let _ = writeln!(
                            out,
                            "  - {name}: never reaches it; its best is {} ({}³) at {:.2} % in \
                             {t:.2} ms.",
                            point_name(r),
                            r.point.bake.res,
                            e * 100.0,
                        );
                    }
                }
            }
        }
    }
    out
}

/// The lookups' measurements on this run: per resolution (exact LUT), `vnm`'s rel RMSE with the
/// smooth and the nearest lookup (the smooth one must fall with resolution) and with the light
/// cell table, and the smooth and cells gathers' cost against the nearest one's at the baseline
/// (target <= 2x).
fn lookup_targets(scenes: &[SceneResult]) -> String {
    use vnm_render::{Lookup, Method};
    let mut out = String::from("### Smooth against nearest lookup (this run)\n\n");
    for scene in scenes {
        let rows = |lookup: Lookup| -> Vec<(u32, f64, Option<f64>)> {
            let mut v: Vec<_> = scene
                .rows
                .iter()
                .filter(|r| {
                    r.point.method == Method::Vnm
                        && r.point.lookup == lookup
                        && r.point.bake.lut == super::plan::BASE_LUT
                        && r.point.taps == super::plan::BASE_TAPS
                        && r.point.light_map == super::plan::BASE_LIGHT_MAP
                })
                .filter_map(|r| {
                    let e = r.error?;
                    Some((r.point.bake.res, e.rel_rmse, e.through_rel_rmse))
                })
                .collect();
            v.sort_by_key(|p| p.0);
            v.dedup_by_key(|p| p.0);
            v
        };
        let (smooth, nearest) = (rows(Lookup::Smooth), rows(Lookup::Nearest));
        if smooth.is_empty() || nearest.is_empty() {
            continue;
        }
        let cell = |v: &[(u32, f64, Option<f64>)], res: u32| {
            v.iter().find(|p| p.0 == res).map_or("-".to_string(), |p| {
                let through = p.2.map_or(String::new(), |t| format!(" (through {t:.4})"));
                format!("{:.4}{through}", p.1)
            })
        };
        let falls = smooth.windows(2).all(|w| w[1].1 <= w[0].1);
        let _ = writeln!(
            out,
            "- {}: rel RMSE by resolution, smooth / nearest: {} (smooth falls with resolution: {}).",
            scene.name,
            smooth
                .iter()
                .map(|p| format!("{}³ {} / {}", p.0, cell(&smooth, p.0), cell(&nearest, p.0)))
                .collect::<Vec<_>>()
                .join("; "),
            verdict(falls),
        );
        let cells = rows(Lookup::Cells);
        if !cells.is_empty() {
            let falls = cells.windows(2).all(|w| w[1].1 <= w[0].1);
            let _ = writeln!(
                out,
                "  With the light cell table: {} (falls with resolution: {}).",
                cells
                    .iter()
                    .map(|p| format!("{}³ {}", p.0, cell(&cells, p.0)))
                    .collect::<Vec<_>>()
                    .join("; "),
                verdict(falls),
            );
        }
        let gather = |lookup| {
            baseline_with(scene, Method::Vnm, lookup).map(|r| r.ms.unwrap_or_default().gather)
        };
        if let Some(ng) = gather(Lookup::Nearest) {
            for (name, lookup) in [("smooth", Lookup::Smooth), ("cells", Lookup::Cells)] {
                if let Some(g) = gather(lookup) {
                    let _ = writeln!(
                        out,
                        "  Gather at the baseline: {name} / nearest = {g:.2} / {ng:.2} ms = \
                         {:.2}x (target <= 2x: {}).",
                        g / ng,
                        verdict(g / ng <= 2.0),
                    );
                }
            }
        }
    }
    out.push('\n');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(
        method: vnm_render::Method,
        lookup: vnm_render::Lookup,
        steps: Option<u32>,
        gather: f64,
        rel_rmse: f64,
    ) -> Row {
        use super::super::plan::{Axis, BakeKey, Point};
        Row {
            point: Point {
                axis: if steps.is_some() {
                    Axis::Steps
                } else {
                    Axis::Baseline
                },
                method,
                bake: BakeKey {
                    res: 25,
                    lut: vnm_bake::LutMethod::Exact,
                },
                taps: 21,
                light_map: 1024,
                steps,
                lookup,
            },
            bake: Default::default(),
            ms: Some(crate::bench::results::PassMs {
                gather,
                ..Default::default()
            }),
            error: Some(crate::bench::metrics::ErrorStats {
                rel_rmse,
                p99: 0.0,
                pixels: 1,
                lit_seen_rel_rmse: None,
                through_rel_rmse: None,
            }),
            note: String::new(),
        }
    }

    /// The cheapest point at or under vnm's error is named with the speed ratio; a method that
    /// never gets there is named with its best.
    #[test]
    fn equal_error_names_the_cheapest_point_that_reaches_vnm() {
        use vnm_render::{Lookup, Method};
        let scene = SceneResult {
            name: "cube".into(),
            base_res: 25,
            radius: 1.0,
            reference_s: 0.0,
            reference_convergence: None,
            reference_pixels: 1,
            mask_pixels: 1,
            rows: vec![
                row(Method::Vnm, Lookup::Cells, None, 10.0, 0.010),
                row(Method::Tsm, Lookup::Smooth, None, 5.0, 0.100),
                row(Method::Raymarch, Lookup::Smooth, Some(8), 20.0, 0.050),
                row(Method::Raymarch, Lookup::Smooth, Some(64), 80.0, 0.009),
                row(Method::Raymarch, Lookup::Smooth, Some(128), 160.0, 0.005),
            ],
        };
        let text = equal_error(&[scene]);
        assert!(
            text.contains("vnm (cells lookup) at the baseline: gather 10.00 ms, rel RMSE 1.00 %"),
            "{text}"
        );
        assert!(text.contains("raymarch (64 steps) (25³, 21 taps) reaches it at 80.00 ms (0.90 %): vnm is 8.00x faster"), "{text}");
        assert!(
            text.contains("tsm: never reaches it; its best is tsm (25³) at 10.00 % in 5.00 ms"),
            "{text}"
        );
    }

    #[test]
    fn csv_fields_are_quoted_when_needed() {
        assert_eq!(csv_field("plain"), "plain");
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
    }
}

//! `vnm bench bake`: bake speed of the bundled scenes at the paper's resolutions, both LUT
//! methods (median of several runs).

use std::path::PathBuf;
use std::time::Instant;

use vnm_bake::{BakeOptions, LutMethod};

use crate::args::parse_scene_res;
use crate::bake_stats::BakeStats;
use crate::scene_cache::BUNDLED_SCENES;

/// Bakes each `PATH=RES` of `scenes` (the bundled cube at 25 and bottle at 60 when empty) `runs`
/// times with each LUT method and prints (and with `out`, writes) a Markdown table.
pub(crate) fn bench_bake(
    scenes: &[String],
    runs: usize,
    out: Option<&PathBuf>,
) -> anyhow::Result<()> {
    let points: Vec<(PathBuf, u32)> = if scenes.is_empty() {
        BUNDLED_SCENES.iter().map(|s| (s.path(), s.res)).collect()
    } else {
        scenes
            .iter()
            .map(|s| parse_scene_res(s, None))
            .collect::<anyhow::Result<_>>()?
    };
    let runs = runs.max(1);
    let mut table = String::from(
        "| scene | res | grid | method | S | channels | LUT MiB | bake s (median) | labels s | surface s | LUT s | Mpairs/s |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (path, res) in &points {
        let scene = vnm_bake::load_scene(path)?;
        for method in [LutMethod::Dda, LutMethod::Exact] {
            let options = BakeOptions {
                res: *res,
                method,
                ..BakeOptions::default()
            };
            let mut samples = Vec::new();
            for _ in 0..runs {
                let clock = Instant::now();
                let bake = vnm_bake::bake(&scene, &options)?;
                samples.push(BakeStats::of(&bake, clock.elapsed().as_secs_f64()));
            }
            samples.sort_by(|a, b| a.bake_s.total_cmp(&b.bake_s));
            let b = &samples[samples.len() / 2];
            let row = format!(
                "| {} | {res} | {} | {method} | {} | {} | {:.1} | {:.2} | {:.3} | {:.3} | {:.2} | {:.2} |\n",
                path.file_name().map(|f| f.to_string_lossy()).unwrap_or_default(),
                b.grid(),
                b.surface_voxels,
                b.channels,
                b.lut_mib(),
                b.bake_s,
                b.labels_s(),
                b.timings.surface_s,
                b.timings.lut_s,
                b.mpairs_per_s(),
            );
            eprint!("{row}");
            table.push_str(&row);
        }
    }
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let report = format!("{table}\n{threads} threads; median of {runs} run(s).\n");
    println!("{report}");
    if let Some(out) = out {
        std::fs::write(out, &report)?;
    }
    Ok(())
}

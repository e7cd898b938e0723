//! What the smooth lookup and the coverage-weighted taps cost against the paper's gather (the
//! nearest lookup, point taps), in one process:
//! `cargo run --release -p vnm-render --example gather_cost -- SCENE [RES] [SIZE] [ROUNDS]`.
//!
//! SCENE is a scene file (baked here at RES, default 60, full LUT) or a `.vnm` bake. Each round
//! renders one frame with each of the five variants (smooth or nearest lookup, coverage or point
//! taps, and the light cell table with coverage taps) in turn at SIZE² (default 256) with the defaults of `RenderSettings::new` (21 taps,
//! radius one voxel, 1024² map, no reflection); the light maps and their coverage map are kept,
//! so only the camera and the gather passes run, and one more frame per round re-runs the light
//! and coverage passes to time the latter. It prints the gather pass's wall-clock milliseconds
//! (after `device.poll`: the adapter's timestamps are not trusted on llvmpipe) as the minimum and
//! median of ROUNDS (default 15) for each variant, the coverage pass's, and the ratios. The variants
//! take turns frame by frame, each round starting one later, so that a change of the machine's
//! load hits all alike. `GATHER_COST_RADIUS=r` sets the kernel radius to `r` (world units, as
//! `vnm render --radius`), e.g. one voxel of 60³ on a finer bake.

use std::path::PathBuf;

use vnm_render::{Lookup, RenderSettings, Renderer};

/// Wall-clock milliseconds of pass `pass` in one frame.
fn pass_ms(
    renderer: &mut Renderer,
    settings: &RenderSettings,
    pass: &str,
) -> Result<f64, Box<dyn std::error::Error>> {
    let timings = renderer.render(settings)?;
    let d = timings
        .passes
        .iter()
        .find(|(name, _)| *name == pass)
        .map(|(_, d)| *d)
        .ok_or_else(|| format!("the frame has no timed {pass} pass"))?;
    Ok(d.as_secs_f64() * 1e3)
}

fn min_and_median(mut ms: Vec<f64>) -> (f64, f64) {
    ms.sort_by(f64::total_cmp);
    (ms[0], ms[ms.len() / 2])
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: gather_cost SCENE [RES] [SIZE] [ROUNDS]";
    let path = PathBuf::from(args.first().ok_or(usage)?);
    let res: u32 = args.get(1).map_or(Ok(60), |s| s.parse())?;
    let size: u32 = args.get(2).map_or(Ok(256), |s| s.parse())?;
    let rounds: usize = args.get(3).map_or(Ok(15), |s| s.parse())?;
    if rounds == 0 {
        return Err("ROUNDS must be at least 1".into());
    }
    let bake = if path.extension().is_some_and(|e| e == "vnm") {
        vnm_bake::read_bake(&path)?
    } else {
        let scene = vnm_bake::load_scene(&path)?;
        vnm_bake::bake(
            &scene,
            &vnm_bake::BakeOptions {
                res,
                max_lut_bytes: 1 << 30,
                ..Default::default()
            },
        )?
    };
    let bake = std::sync::Arc::new(bake);
    let gpu = vnm_render::headless_device()?;
    println!(
        "{}: S {}, {size}² px, {}",
        path.display(),
        bake.surface_voxels.len(),
        gpu.adapter.name
    );
    let mut renderer = Renderer::new(gpu.device.clone(), gpu.queue.clone(), bake.clone())?;
    let mut settings = RenderSettings::new(&bake);
    settings.width = size;
    settings.height = size;
    settings.reflect = false;
    settings.timed = true;
    if let Ok(r) = std::env::var("GATHER_COST_RADIUS") {
        settings.radius = r.parse()?;
        println!("kernel radius {}", settings.radius);
    }
    // (lookup, coverage-weighted taps): today's default first, the paper's gather last.
    let variants = [
        (Lookup::Smooth, true),
        (Lookup::Nearest, true),
        (Lookup::Smooth, false),
        (Lookup::Nearest, false),
        (Lookup::Cells, true),
    ];
    let name = |(lookup, coverage): (Lookup, bool)| {
        format!(
            "{lookup}, {}",
            if coverage {
                "coverage taps"
            } else {
                "point taps"
            }
        )
    };
    // Warm-up: pipelines, light maps, the first use of each variant.
    for (lookup, coverage) in variants {
        settings.lookup = lookup;
        settings.tap_coverage = coverage;
        pass_ms(&mut renderer, &settings, "gather")?;
    }
    let n = variants.len();
    let mut gather = vec![Vec::new(); n];
    let mut coverage_pass = Vec::new();
    for round in 0..rounds {
        // The variants in turn, starting one later each round: none always follows another.
        for k in 0..n {
            let i = (k + round) % n;
            (settings.lookup, settings.tap_coverage) = variants[i];
            gather[i].push(pass_ms(&mut renderer, &settings, "gather")?);
        }
        // The coverage pass runs with the light pass: one frame per round that re-runs both.
        renderer.reuse_light_maps(false);
        coverage_pass.push(pass_ms(&mut renderer, &settings, "tap coverage")?);
        renderer.reuse_light_maps(true);
    }
    let stats: Vec<(f64, f64)> = gather.into_iter().map(min_and_median).collect();
    let (cov_min, cov_median) = min_and_median(coverage_pass);
    println!("gather ms over {rounds} rounds (min, median):");
    for (v, (min, median)) in variants.iter().zip(&stats) {
        println!("  {:28} {min:8.2} {median:8.2}", name(*v));
    }
    println!("  coverage pass (with the light) {cov_min:6.2} {cov_median:8.2}");
    let ratio = |a: usize, b: usize| {
        format!(
            "{:.2}x (min), {:.2}x (median)",
            stats[a].0 / stats[b].0,
            stats[a].1 / stats[b].1
        )
    };
    println!("  smooth / nearest, coverage taps: {}", ratio(0, 1));
    println!("  smooth / nearest, point taps:    {}", ratio(2, 3));
    println!(
        "  the default (smooth, coverage) / the paper's (nearest, point): {}",
        ratio(0, 3)
    );
    println!("  cells, coverage / the paper's: {}", ratio(4, 3));
    Ok(())
}

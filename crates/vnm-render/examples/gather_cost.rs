//! What the smooth lookup costs against the paper's nearest one, in one process:
//! `cargo run --release -p vnm-render --example gather_cost -- SCENE [RES] [SIZE] [ROUNDS]`.
//!
//! SCENE is a scene file (baked here at RES, default 60, full LUT) or a `.vnm` bake. Each round
//! renders one frame with each lookup, alternating, at SIZE² (default 256) with the defaults of
//! `RenderSettings::new` (21 taps, radius one voxel, 1024² map, no reflection); the light maps
//! are kept, so only the camera and gather passes run. It prints the gather pass's wall-clock
//! milliseconds (after `device.poll`: the adapter's timestamps are not trusted on llvmpipe) as
//! the minimum and median of ROUNDS (default 15) for each lookup, and their ratios. Alternating
//! the two lookups frame by frame, each first in every other round, lets a change of the
//! machine's load hit both alike.

use std::path::PathBuf;

use vnm_render::{Lookup, RenderSettings, Renderer};

fn gather_ms(
    renderer: &mut Renderer,
    settings: &RenderSettings,
) -> Result<f64, Box<dyn std::error::Error>> {
    let timings = renderer.render(settings)?;
    let gather = timings
        .passes
        .iter()
        .find(|(name, _)| *name == "gather")
        .map(|(_, d)| *d)
        .ok_or("the frame has no timed gather pass")?;
    Ok(gather.as_secs_f64() * 1e3)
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
    let lookups = [Lookup::Smooth, Lookup::Nearest];
    // Warm-up: pipelines, light maps, the first use of each lookup.
    for lookup in lookups {
        settings.lookup = lookup;
        gather_ms(&mut renderer, &settings)?;
    }
    let mut ms = [Vec::new(), Vec::new()];
    for round in 0..rounds {
        // Each lookup goes first in every other round: neither always follows the other.
        for k in 0..2 {
            let i = (k + round) % 2;
            settings.lookup = lookups[i];
            ms[i].push(gather_ms(&mut renderer, &settings)?);
        }
    }
    let [smooth, nearest] = ms.map(min_and_median);
    println!("gather ms over {rounds} rounds (min, median):");
    println!("  smooth  {:8.2} {:8.2}", smooth.0, smooth.1);
    println!("  nearest {:8.2} {:8.2}", nearest.0, nearest.1);
    println!(
        "  smooth / nearest: {:.2}x (min), {:.2}x (median)",
        smooth.0 / nearest.0,
        smooth.1 / nearest.1
    );
    Ok(())
}

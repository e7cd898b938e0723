//! `vnm bench`: speed against error of every method over a sweep around the paper's settings
//! (the default), and `vnm bench bake` (bake speed only). The work lives in `src/bench/`.

use std::path::PathBuf;

use anyhow::{bail, ensure};
use vnm_render::Method;

use crate::args::parse_scene_res;
use crate::bench::{self, Axes, MeasureConfig, Sweep};
use crate::method::gpu_method_parser;
use crate::scene_cache::BUNDLED_SCENES;

/// Arguments of `vnm bench`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub(crate) struct BenchArgs {
    #[command(subcommand)]
    what: Option<BenchWhat>,
    #[command(flatten)]
    sweep: SweepArgs,
}

#[derive(clap::Subcommand)]
enum BenchWhat {
    /// Bake seconds and pairs per second for the bundled scenes, both methods.
    Bake {
        /// Scenes and resolutions as PATH=RES (default: the cube at 25 and the bottle at 60).
        #[arg(long = "scene")]
        scenes: Vec<String>,
        /// Repetitions per point (the median is reported).
        #[arg(long, default_value_t = 3)]
        runs: usize,
        /// Also write the table (Markdown) to this file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// The speed-against-error sweep: one axis at a time around each scene's baseline (its paper
/// resolution, 21 taps, a 1024² light map, exact-DDA raymarch, `dda` LUT).
#[derive(clap::Args)]
struct SweepArgs {
    /// Fewer points per axis and fewer frames (a few minutes on a software adapter).
    #[arg(long)]
    quick: bool,
    /// Another scene, as PATH or PATH=RES (RES = its baseline resolution, default 25); repeatable.
    #[arg(long = "scene", value_name = "PATH[=RES]")]
    scenes: Vec<String>,
    /// Leave out the bundled scenes (cube_cavity at 25³, bottle_wine at 60³).
    #[arg(long)]
    no_bundled: bool,
    /// Output directory for results.csv, results.md and the PNG charts.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Voxel resolutions (overrides the sweep's list).
    #[arg(long, value_delimiter = ',')]
    res: Vec<u32>,
    /// Tap counts (overrides the sweep's list).
    #[arg(long, value_delimiter = ',')]
    taps: Vec<u32>,
    /// Light-map sides (overrides the sweep's list).
    #[arg(long, value_delimiter = ',')]
    light_map: Vec<u32>,
    /// Fixed raymarch step counts (overrides the sweep's list).
    #[arg(long, value_delimiter = ',')]
    steps: Vec<u32>,
    /// Methods to measure (default: all).
    #[arg(long, value_delimiter = ',', value_parser = gpu_method_parser())]
    methods: Vec<Method>,
    /// Side of the error images and of the CPU reference, pixels.
    #[arg(long, default_value_t = 160)]
    error_size: u32,
    /// Side of the timed frames, pixels.
    #[arg(long, default_value_t = 256)]
    timing_size: u32,
    /// Timed frames per point (default 15, --quick 7); the median is reported.
    #[arg(long)]
    frames: Option<u32>,
    /// Untimed warm-up frames per point (default 3, --quick 1).
    #[arg(long)]
    warmup: Option<u32>,
    /// Taps of the reference's dense kernel.
    #[arg(long, default_value_t = vnm_render::cpu::DEFAULT_REFERENCE_TAPS)]
    reference_taps: u32,
    /// Skip bakes whose LUT exceeds this many MiB.
    #[arg(long, default_value_t = 256)]
    max_lut_mib: u64,
}

/// Runs `vnm bench`.
pub(crate) fn run(args: &BenchArgs) -> anyhow::Result<()> {
    match &args.what {
        Some(BenchWhat::Bake { scenes, runs, out }) => {
            bench::bake_speed::bench_bake(scenes, *runs, out.as_ref())
        }
        None => bench::run_sweep(&sweep(&args.sweep)?),
    }
}

/// A `--scene PATH[=RES]` of the sweep (RES defaults to 25).
fn parse_scene(s: &str) -> anyhow::Result<(PathBuf, u32)> {
    parse_scene_res(s, Some(25))
}

fn check_list(name: &str, v: &[u32], range: std::ops::RangeInclusive<u32>) -> anyhow::Result<()> {
    if let Some(bad) = v.iter().find(|x| !range.contains(x)) {
        bail!(
            "--{name} {bad} is out of range {}..={}",
            range.start(),
            range.end()
        );
    }
    Ok(())
}

/// The sweep `args` ask for, validated.
fn sweep(args: &SweepArgs) -> anyhow::Result<Sweep> {
    let Some(out) = args.out.clone() else {
        bail!("vnm bench needs --out DIR (or use `vnm bench bake`)");
    };
    let mut scenes = Vec::new();
    if !args.no_bundled {
        scenes.extend(BUNDLED_SCENES.iter().map(|s| (s.path(), s.res)));
    }
    for s in &args.scenes {
        scenes.push(parse_scene(s)?);
    }
    ensure!(
        !scenes.is_empty(),
        "no scene to measure (--no-bundled without --scene)"
    );
    let mut axes = if args.quick {
        Axes::quick()
    } else {
        Axes::full()
    };
    if !args.res.is_empty() {
        check_list("res", &args.res, 2..=1024)?;
        axes.res = args.res.clone();
    }
    if !args.taps.is_empty() {
        check_list("taps", &args.taps, 1..=vnm_render::MAX_TAPS)?;
        axes.taps = args.taps.clone();
    }
    if !args.light_map.is_empty() {
        check_list("light-map", &args.light_map, 1..=vnm_render::MAX_SIZE)?;
        axes.light_map = args.light_map.clone();
    }
    if !args.steps.is_empty() {
        check_list("steps", &args.steps, 1..=vnm_render::MAX_RAYMARCH_STEPS)?;
        axes.steps = args.steps.clone();
    }
    if !args.methods.is_empty() {
        let mut methods = args.methods.clone();
        methods.dedup();
        axes.methods = methods;
    }
    check_list("error-size", &[args.error_size], 8..=vnm_render::MAX_SIZE)?;
    check_list("timing-size", &[args.timing_size], 8..=vnm_render::MAX_SIZE)?;
    check_list("reference-taps", &[args.reference_taps], 1..=1 << 20)?;
    let frames = args.frames.unwrap_or(if args.quick { 7 } else { 15 });
    let warmup = args.warmup.unwrap_or(if args.quick { 1 } else { 3 });
    check_list("frames", &[frames], 1..=100_000)?;
    ensure!(args.max_lut_mib > 0, "--max-lut-mib must be positive");
    let command = std::iter::once("vnm".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ");
    Ok(Sweep {
        scenes,
        axes,
        config: MeasureConfig {
            error_size: args.error_size,
            timing_size: args.timing_size,
            warmup,
            frames,
            reference_taps: args.reference_taps,
            max_lut_bytes: args.max_lut_mib * 1024 * 1024,
        },
        out,
        command,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_arguments_parse_or_fail_clearly() {
        assert_eq!(
            parse_scene("a/b.glb=40").unwrap(),
            (PathBuf::from("a/b.glb"), 40)
        );
        assert_eq!(
            parse_scene("a/b.glb").unwrap(),
            (PathBuf::from("a/b.glb"), 25)
        );
        assert!(parse_scene("a.glb=x").is_err());
        assert!(parse_scene("a.glb=1").is_err());
    }

    #[test]
    fn lists_are_range_checked() {
        assert!(check_list("taps", &[5, 21], 1..=64).is_ok());
        let e = check_list("taps", &[5, 65], 1..=64).unwrap_err();
        assert!(e.to_string().contains("--taps 65"), "{e}");
    }
}

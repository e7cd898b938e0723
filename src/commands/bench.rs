//! `vnm bench`: speed against error of every method over a sweep around the paper's settings
//! (the default), and its subcommands (`bake`, `lut`, `shading`, `mitsuba`, `objects`). The
//! work lives in `src/bench/`.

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
    /// `--lut full` against `--lut light` over voxel resolution: bake s, file MiB, GPU MiB,
    /// table build ms, gather ms, rel RMSE against the reference; lut.md, lut.csv, charts.
    Lut(bench::lut_sweep::LutSweepArgs),
    /// What the surface terms cost next to the transmission term: frames with the reflection,
    /// the environment and the ground added one at a time, ms per pass; shading.md, shading.csv.
    Shading(bench::shading_cost::ShadingArgs),
    /// The see-through term against Mitsuba 3 (the `mitsuba` Python package; skipped with a
    /// message without it): a glass ball, a glass cube with a void and the bottle with wine
    /// under the studio environment, rel RMSE over the object; mitsuba.md, mitsuba.csv, images.
    Mitsuba(bench::mitsuba::MitsubaArgs),
    /// Frame cost against object count: 1, 4 and 16 copies of the bundled bottle on a floor,
    /// median frame and pass ms, the pixels covered and the windows' pixels; objects.md,
    /// objects.csv.
    Objects(bench::object_count::ObjectsArgs),
}

/// The speed-against-error sweep: one axis at a time around each scene's baseline (its paper
/// resolution, 21 taps, a 1024² light map, the default (DDA) raymarch, `exact` LUT).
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
    /// How each point is measured.
    #[command(flatten)]
    measure: MeasureConfig,
}

/// Runs `vnm bench`.
pub(crate) fn run(args: &BenchArgs) -> anyhow::Result<()> {
    match &args.what {
        Some(BenchWhat::Bake { scenes, runs, out }) => {
            bench::bake_speed::bench_bake(scenes, *runs, out.as_ref())
        }
        Some(BenchWhat::Lut(lut)) => bench::lut_sweep::bench_lut(lut),
        Some(BenchWhat::Shading(shading)) => bench::shading_cost::bench_shading(shading),
        Some(BenchWhat::Mitsuba(mitsuba)) => bench::mitsuba::bench_mitsuba(mitsuba),
        Some(BenchWhat::Objects(objects)) => bench::object_count::bench_objects(objects),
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

/// Replaces the sweep's values of an axis by the values given on the command line, if any,
/// after checking them against `range`.
fn override_list(
    name: &str,
    given: &[u32],
    range: std::ops::RangeInclusive<u32>,
    axis: &mut Vec<u32>,
) -> anyhow::Result<()> {
    if !given.is_empty() {
        check_list(name, given, range)?;
        *axis = given.to_vec();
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
    override_list("res", &args.res, 2..=1024, &mut axes.res)?;
    override_list("taps", &args.taps, 1..=vnm_render::MAX_TAPS, &mut axes.taps)?;
    let sides = 1..=vnm_render::MAX_SIZE;
    override_list("light-map", &args.light_map, sides, &mut axes.light_map)?;
    let steps = 1..=vnm_render::MAX_RAYMARCH_STEPS;
    override_list("steps", &args.steps, steps, &mut axes.steps)?;
    if !args.methods.is_empty() {
        let mut methods = args.methods.clone();
        methods.dedup();
        axes.methods = methods;
    }
    let config = &args.measure;
    check_list("error-size", &[config.error_size], 8..=vnm_render::MAX_SIZE)?;
    check_list(
        "timing-size",
        &[config.timing_size],
        8..=vnm_render::MAX_SIZE,
    )?;
    check_list("reference-taps", &[config.reference_taps], 1..=1 << 20)?;
    check_list("frames", &[config.frames], 1..=100_000)?;
    ensure!(config.max_lut_mib > 0, "--max-lut-mib must be positive");
    let command = std::iter::once("vnm".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ");
    Ok(Sweep {
        scenes,
        axes,
        config: config.clone(),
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
    fn quick_lowers_the_frame_defaults() {
        let measure = |argv: &[&'static str]| {
            crate::args::parse_args::<BenchArgs>(argv)
                .unwrap()
                .sweep
                .measure
        };
        let full = measure(&["bench"]);
        assert_eq!((full.frames, full.warmup), (15, 3));
        let quick = measure(&["bench", "--quick"]);
        assert_eq!((quick.frames, quick.warmup), (7, 1));
        let given = measure(&["bench", "--quick", "--frames", "9", "--warmup", "0"]);
        assert_eq!((given.frames, given.warmup), (9, 0));
    }

    #[test]
    fn lists_are_range_checked() {
        assert!(check_list("taps", &[5, 21], 1..=64).is_ok());
        let e = check_list("taps", &[5, 65], 1..=64).unwrap_err();
        assert!(e.to_string().contains("--taps 65"), "{e}");
    }
}

//! `vnm bake`: scene file to .vnm bake file.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use vnm_bake::{BakeOptions, LutFormat, LutMethod, LutMode};

use crate::bake_stats::BakeStats;

/// Arguments of `vnm bake`.
#[derive(clap::Args)]
pub(crate) struct BakeArgs {
    /// Scene to bake: .gltf, .glb, .obj or .toml.
    scene: PathBuf,
    /// Voxels along the longest axis of the scene (the paper used 25 and 60).
    #[arg(long, default_value_t = BakeOptions::default().res)]
    res: u32,
    /// Which pair table to write: `full` (every pair of surface voxels, the paper's LUT) or
    /// `light` (none: the renderer traces the pairs the current light needs from the meshes).
    #[arg(long, default_value_t = LutMode::Full)]
    lut: LutMode,
    /// How per-medium lengths are computed: `dda` (label grid) or `exact` (meshes). A light
    /// bake's run-time lengths are always exact.
    #[arg(long, default_value_t = BakeOptions::default().method)]
    method: LutMethod,
    /// LUT entry type: `u16` or `u8`.
    #[arg(long, default_value = "u16")]
    format: LutFormat,
    /// Refuse to write a LUT larger than this (MiB).
    #[arg(long, default_value_t = (vnm_bake::DEFAULT_MAX_LUT_BYTES >> 20) as f64)]
    max_lut_mib: f64,
    /// Output .vnm file.
    #[arg(short, long)]
    output: PathBuf,
    /// OBJ meshes without `vn`: faces meeting at more than this angle (degrees) keep their own
    /// normals (glTF without NORMAL is always flat, as its specification says).
    #[arg(long, default_value_t = vnm_bake::ImportOptions::default().crease_angle_deg)]
    crease_angle: f64,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

pub(crate) fn run(args: &BakeArgs) -> anyhow::Result<()> {
    if !(args.max_lut_mib > 0.0 && args.max_lut_mib.is_finite()) {
        anyhow::bail!(
            "--max-lut-mib {} must be a positive number",
            args.max_lut_mib
        );
    }
    let options = BakeOptions {
        res: args.res,
        lut: args.lut,
        method: args.method,
        format: args.format,
        max_lut_bytes: (args.max_lut_mib * 1024.0 * 1024.0) as u64,
        progress: !args.quiet,
        progress_sink: None,
    };
    let clock = Instant::now();
    let import = vnm_bake::ImportOptions {
        crease_angle_deg: args.crease_angle,
    };
    let scene = vnm_bake::load_scene_with(&args.scene, &import)?;
    for w in &scene.warnings {
        eprintln!("warning: {}: {w}", args.scene.display());
    }
    let bake = vnm_bake::bake(&scene, &options).with_context(|| {
        format!(
            "{}: cannot bake at --res {}",
            args.scene.display(),
            args.res
        )
    })?;
    vnm_bake::write_bake(&bake, &args.output)?;
    let stats = BakeStats::of(&bake, clock.elapsed().as_secs_f64());
    let t = stats.timings;
    let names: Vec<String> = bake
        .media
        .iter()
        .filter(|m| m.channel.is_some())
        .map(|m| m.name.clone())
        .collect();
    let lut = match bake.lut.mode() {
        LutMode::Full => format!(
            "LUT {} pairs, {:.2} MiB ({:?})",
            vnm_bake::pair_count(stats.surface_voxels),
            stats.lut_mib(),
            bake.lut.format()
        ),
        LutMode::Light => "LUT light: no pairs (the renderer traces what the light needs)".into(),
    };
    let rate = match bake.lut.mode() {
        LutMode::Full => format!("; {:.2} Mpairs/s", stats.mpairs_per_s()),
        LutMode::Light => String::new(),
    };
    println!(
        "{} -> {}\n  grid {} voxels of {:.4e}, method {}\n  S = {} surface voxels, {} channel(s) [{}]\n  {lut}\n  time {:.2} s (bvh {:.2}, labels {:.2}, surface {:.2}, lut {:.2}{rate})",
        args.scene.display(),
        args.output.display(),
        stats.grid(),
        bake.grid.voxel_size,
        bake.method,
        stats.surface_voxels,
        names.len(),
        names.join(", "),
        stats.bake_s,
        t.bvh_s,
        t.labels_s,
        t.surface_s,
        t.lut_s,
    );
    Ok(())
}

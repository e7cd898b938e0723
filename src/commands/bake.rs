//! `vnm bake`: scene file to .vnm bake file, one per separate translucent object.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use vnm_bake::{Bake, BakeOptions, LutFormat, LutMethod, LutMode, Scene};

use crate::atomic_file::temp_path;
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
    /// Output .vnm file. A scene of several separate translucent objects gets one file per
    /// object, each on its own grid: `out.vnm` becomes `out.OBJECT.vnm` (`vnm inspect SCENE`
    /// lists the objects).
    #[arg(short, long)]
    output: PathBuf,
    /// Bake only the translucent object of this name, into the `-o` file itself.
    #[arg(long, value_name = "NAME")]
    object: Option<String>,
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
    let mut clock = Instant::now();
    let import = vnm_bake::ImportOptions {
        crease_angle_deg: args.crease_angle,
    };
    let scene = vnm_bake::load_scene_with(&args.scene, &import)?;
    for w in &scene.warnings {
        eprintln!("warning: {}: {w}", args.scene.display());
    }
    if let Some(why) = scene.nothing_to_bake() {
        anyhow::bail!(
            "{}: {why}; nothing written (`vnm render` and `vnm view` show it opaque-only)",
            args.scene.display()
        );
    }
    let objects = crate::scene_cache::named_objects(&args.scene, &scene);
    // Named in messages once the scene has several objects or one was asked for.
    let named = objects.len() > 1 || args.object.is_some();
    // Every object is baked before any is written, so that a failure writes nothing.
    let mut baked = Vec::new();
    for target in targets(args, objects)? {
        let what = if named {
            format!("{} (object \"{}\")", args.scene.display(), target.name)
        } else {
            args.scene.display().to_string()
        };
        let bake = vnm_bake::bake(&target.scene, &options)
            .with_context(|| format!("{what}: cannot bake at --res {}", args.res))?;
        baked.push((what, bake, target.output, clock.elapsed().as_secs_f64()));
        clock = Instant::now();
    }
    match baked.as_slice() {
        [(_, bake, output, _)] => vnm_bake::write_bake(bake, output)?,
        _ => write_all(
            baked
                .iter()
                .map(|(_, bake, output, _)| (bake, output.as_path())),
        )?,
    }
    for (what, bake, output, seconds) in &baked {
        print_summary(what, output, bake, *seconds);
    }
    Ok(())
}

/// One translucent object to bake and the file it goes to.
struct Target {
    name: String,
    scene: Scene,
    output: PathBuf,
}

/// What `args` asks to bake of `objects` (named as [`crate::scene_cache::named_objects`]): the
/// `--object` alone into `-o`; else one object into `-o`, or several, each into
/// `out.OBJECT.vnm` ([`object_output`]).
fn targets(args: &BakeArgs, objects: Vec<(String, Scene)>) -> anyhow::Result<Vec<Target>> {
    if let Some(wanted) = &args.object {
        let names: Vec<String> = objects.iter().map(|(n, _)| format!("\"{n}\"")).collect();
        let Some((name, scene)) = objects.into_iter().find(|(n, _)| n == wanted) else {
            anyhow::bail!(
                "--object {wanted}: {} has no translucent object of that name (objects: {})",
                args.scene.display(),
                names.join(", ")
            );
        };
        return Ok(vec![Target {
            name,
            scene,
            output: args.output.clone(),
        }]);
    }
    if objects.len() == 1 {
        return Ok(objects
            .into_iter()
            .map(|(name, scene)| Target {
                name,
                scene,
                output: args.output.clone(),
            })
            .collect());
    }
    let mut taken = HashSet::new();
    Ok(objects
        .into_iter()
        .map(|(name, scene)| {
            let base = file_name_part(&name);
            let part = std::iter::once(base.clone())
                .chain((2..).map(|k| format!("{base}-{k}")))
                .find(|p| !taken.contains(p))
                .unwrap_or(base);
            taken.insert(part.clone());
            Target {
                output: object_output(&args.output, &part),
                name,
                scene,
            }
        })
        .collect())
}

/// An object's name as part of a file name: ASCII letters, digits, `_` and `-` kept, anything
/// else `_`.
fn file_name_part(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// `out.vnm` for the object `part`: `out.part.vnm` beside it.
fn object_output(output: &Path, part: &str) -> PathBuf {
    let stem = output
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match output.extension() {
        Some(ext) => format!("{stem}.{part}.{}", ext.to_string_lossy()),
        None => format!("{stem}.{part}"),
    };
    output.with_file_name(name)
}

/// Writes every bake, all or none: each to a temporary sibling of its file first, then all
/// renamed into place; a failed write removes the temporary files.
fn write_all<'a>(files: impl Iterator<Item = (&'a Bake, &'a Path)>) -> anyhow::Result<()> {
    let mut written: Vec<(PathBuf, &Path)> = Vec::new();
    let mut result = Ok(());
    for (bake, output) in files {
        let tmp = temp_path(output);
        if let Err(e) = vnm_bake::write_bake(bake, &tmp) {
            let _ = std::fs::remove_file(&tmp);
            result = Err(e).with_context(|| format!("writing {}", output.display()));
            break;
        }
        written.push((tmp, output));
    }
    if result.is_err() {
        for (tmp, _) in &written {
            let _ = std::fs::remove_file(tmp);
        }
        return result;
    }
    for (tmp, output) in &written {
        std::fs::rename(tmp, output).with_context(|| format!("writing {}", output.display()))?;
    }
    Ok(())
}

/// What `vnm bake` prints of one bake, `what` (the scene, and the object where it names one)
/// written to `output` in `seconds`.
fn print_summary(what: &str, output: &Path, bake: &Bake, seconds: f64) {
    let stats = BakeStats::of(bake, seconds);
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
        "{what} -> {}\n  grid {} voxels of {:.4e}, method {}\n  S = {} surface voxels, {} channel(s) [{}]\n  {lut}\n  time {:.2} s (bvh {:.2}, labels {:.2}, surface {:.2}, lut {:.2}{rate})",
        output.display(),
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
}

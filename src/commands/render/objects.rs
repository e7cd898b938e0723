//! `vnm render` of a scene of several translucent objects: each baked on its own grid and
//! rendered by its own frame through one camera ([`vnm_render::ObjectsRenderer`]); the
//! per-medium flags go to the object holding the medium, `--translate` and `--turn` to the
//! object or opaque surface named, and `--ground` becomes an opaque floor under them all. A
//! scene of opaque surfaces only renders here too, by one frame over the bake of no object
//! ([`vnm_bake::Bake::around`], [`ObjectsRenderer::opaque_only`]).

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{bail, Context};
use vnm_render::{ObjectsRenderer, RenderSettings};

use super::args::RenderArgs;
use super::media::{apply_roughness, apply_scatter, apply_sigma_t, apply_translate, apply_turn};
use crate::lights::NamedLight;
use crate::method::RenderMethod;
use crate::scene_cache::SceneObjects;

/// Renders the scene `loaded` (several translucent objects, or none and opaque surfaces) from
/// `path` as `args` asks.
pub(super) fn run(
    args: &RenderArgs,
    path: &Path,
    loaded: SceneObjects,
    lit_by: &[NamedLight],
    clock: Instant,
) -> anyhow::Result<()> {
    let SceneObjects {
        objects,
        mut opaque,
        cameras,
        ..
    } = loaded;
    let names: Vec<String> = objects.iter().map(|(n, _)| n.clone()).collect();
    let opaque_only = objects.is_empty();
    let bakes: Vec<Arc<vnm_bake::Bake>> = if opaque_only {
        let nothing = vnm_bake::Bake::around(&opaque)
            .with_context(|| format!("{}: nothing to render", path.display()))?;
        vec![Arc::new(nothing)]
    } else {
        objects.into_iter().map(|(_, b)| Arc::new(b)).collect()
    };
    eprintln!(
        "scene {}: {} translucent objects, {} opaque surfaces ({:.2} s)",
        path.display(),
        names.len(),
        opaque.len(),
        clock.elapsed().as_secs_f64()
    );
    for (name, bake) in names.iter().zip(&bakes) {
        let [x, y, z] = bake.grid.dims;
        eprintln!(
            "  {name}: {} media, grid {x}x{y}x{z} (voxel {:.4}), LUT {:.1} MiB",
            bake.media.len(),
            bake.grid.voxel_size,
            crate::bake_stats::mib(bake.lut.byte_len() as u64)
        );
    }
    let look = super::look(args, &bakes[0], lit_by, (path, &cameras))?;
    let mut settings: Vec<RenderSettings> = bakes
        .iter()
        .map(|bake| RenderSettings {
            sigma_t: bake.media.iter().map(|m| m.sigma_t).collect(),
            ior: bake.media.iter().map(|m| m.ior).collect(),
            roughness: bake.media.iter().map(|m| m.roughness).collect(),
            scatter: RenderSettings::new(bake).scatter,
            radius: args.radius.unwrap_or(bake.grid.voxel_size as f32),
            ..look.clone()
        })
        .collect();
    for (flag, specs) in [
        ("--sigma-t", &args.sigma_t),
        ("--roughness", &args.roughness),
        ("--scatter", &args.scatter),
    ] {
        for spec in specs {
            let k = object_with_medium(&bakes, &names, flag, spec)?;
            let one = std::slice::from_ref(spec);
            match flag {
                "--sigma-t" => apply_sigma_t(&mut settings[k], &bakes[k], one)?,
                "--roughness" => apply_roughness(&mut settings[k], &bakes[k], one)?,
                _ => apply_scatter(&mut settings[k], &bakes[k], one)?,
            }
        }
    }
    place(
        &mut settings,
        (&names, &opaque),
        (&args.translate, &args.turn),
    )?;
    if look.ground {
        // The plane under every object, as an opaque surface all their frames shade.
        let mut points = Vec::new();
        for (bake, s) in bakes.iter().zip(&settings) {
            let placement = vnm_render::model::opaque::ObjectPlacement::new(
                s.object_offset,
                s.object_turn,
                vnm_render::model::view::bounding_sphere(&bake.mesh.positions).0,
            );
            points.extend(
                bake.mesh
                    .positions
                    .iter()
                    .map(|p| placement.scene_point(glam::Vec3::from(*p)).to_array()),
            );
        }
        opaque.push(vnm_render::model::ground::ground_surface(&points));
        for s in &mut settings {
            s.ground = false;
        }
    }
    let env = super::read_environment(args, &look)?;
    let reference = super::read_reference(args)?;
    if args.method == RenderMethod::Reference {
        if args.stats.is_some() {
            bail!("--stats measures the GPU passes: use it with a GPU method, not the reference");
        }
        return reference_scene(
            args,
            (&bakes, &mut settings),
            &opaque,
            env.as_ref(),
            reference,
        );
    }
    let d = vnm_render::headless_device()?;
    eprintln!(
        "adapter: {} ({:?}, {:?})",
        d.adapter.name, d.adapter.backend, d.adapter.device_type
    );
    let mut renderer = if opaque_only {
        ObjectsRenderer::opaque_only(d.device, d.queue, Arc::clone(&bakes[0]))?
    } else {
        let objects = names.iter().cloned().zip(bakes.iter().cloned()).collect();
        ObjectsRenderer::new(d.device, d.queue, objects)?
    };
    renderer.set_opaque(&opaque)?;
    if let Some(env) = &env {
        renderer.set_environment(env);
    }
    for r in renderer.renderers_mut() {
        super::configure(r, args, d.timestamps)?;
    }
    // The first frame builds pipelines, targets and tables; time the second.
    renderer.render(&settings)?;
    let timings = renderer.render(&settings)?;
    let clock = super::timing_name(timings.timing);
    eprintln!("  (summed over the {} frames)", renderer.len());
    for (pass, t) in &timings.passes {
        eprintln!("  {pass:<7} {:8.2} ms ({clock})", t.as_secs_f64() * 1e3);
    }
    let stats = match &args.stats {
        Some(_) => Some(super::stats::objects_stats_json(
            &d.adapter,
            &settings[0],
            &renderer,
            &timings,
        )?),
        None => None,
    };
    let image = renderer.read_image()?;
    super::finish(
        args,
        &image.aovs,
        image.background,
        reference.as_ref(),
        stats.as_deref(),
    )
}

/// `--method reference` of the scene: every object's converged terms through the scene's
/// camera (`cpu::reference_scene`), then the outputs.
fn reference_scene(
    args: &RenderArgs,
    (bakes, settings): (&[Arc<vnm_bake::Bake>], &mut [RenderSettings]),
    opaque: &[vnm_bake::OpaqueSurface],
    env: Option<&vnm_render::PrefilteredEnv>,
    reference: Option<crate::compare::LinearImage>,
) -> anyhow::Result<()> {
    let clock = Instant::now();
    let pairs: Vec<(&vnm_bake::Bake, &RenderSettings)> = bakes
        .iter()
        .map(|b| b.as_ref())
        .zip(settings.iter())
        .collect();
    let pose =
        vnm_render::objects::scene_camera(&pairs).context("internal error: a scene of no frame")?;
    for s in settings.iter_mut() {
        s.camera_pose = Some(pose);
    }
    let pairs: Vec<(&vnm_bake::Bake, &RenderSettings)> = bakes
        .iter()
        .map(|b| b.as_ref())
        .zip(settings.iter())
        .collect();
    // One tap is a delta kernel, which is its own converged limit.
    let taps = if settings[0].taps == 1 {
        1
    } else {
        args.reference_taps
    };
    let image = vnm_render::cpu::reference_scene(&pairs, opaque, taps, env)?;
    eprintln!(
        "reference (CPU, {taps} taps, {} objects): {:.1} ms",
        bakes.iter().filter(|b| !b.is_empty()).count(),
        clock.elapsed().as_secs_f64() * 1e3
    );
    super::finish(
        args,
        &image.aovs,
        image.background,
        reference.as_ref(),
        None,
    )
}

/// The object whose bake has the medium a per-medium `flag` value `NAME=...` names; an error
/// lists every object's media.
fn object_with_medium(
    bakes: &[Arc<vnm_bake::Bake>],
    names: &[String],
    flag: &str,
    spec: &str,
) -> anyhow::Result<usize> {
    let (medium, _) = spec
        .split_once('=')
        .with_context(|| format!("{flag} {spec}: expected NAME=VALUE"))?;
    bakes
        .iter()
        .position(|b| b.media.iter().any(|m| m.name == medium))
        .with_context(|| {
            let all: Vec<String> = names
                .iter()
                .zip(bakes)
                .flat_map(|(n, b)| b.media.iter().map(move |m| format!("{}/{n}", m.name)))
                .collect();
            format!(
                "{flag} {spec}: no medium named \"{medium}\" (media/objects: {})",
                all.join(", ")
            )
        })
}

/// Applies `--translate NAME=X,Y,Z` and `--turn NAME=DEG`: a translucent object's name moves
/// that object, an opaque surface's that surface in every object's frame. `--turn DEG` without
/// a name is refused: the scene has several objects.
fn place(
    settings: &mut [RenderSettings],
    (names, opaque): (&[String], &[vnm_bake::OpaqueSurface]),
    (translate, turn): (&[String], &[String]),
) -> anyhow::Result<()> {
    for (flag, specs) in [("--translate", translate), ("--turn", turn)] {
        for spec in specs {
            let Some((name, _)) = spec.split_once('=') else {
                if flag == "--turn" && names.is_empty() {
                    bail!(
                        "--turn {spec}: the scene has no translucent object: name an opaque \
                         surface, --turn NAME=DEG"
                    );
                }
                if flag == "--turn" {
                    bail!(
                        "--turn {spec}: the scene has {} translucent objects ({}): name one, \
                         --turn NAME=DEG",
                        names.len(),
                        names.join(", ")
                    );
                }
                bail!("--translate {spec}: expected NAME=X,Y,Z");
            };
            let one = std::slice::from_ref(spec);
            let apply = |s: &mut RenderSettings, object: &str| {
                if flag == "--translate" {
                    apply_translate(s, (object, opaque), one)
                } else {
                    apply_turn(s, (object, opaque), one)
                }
            };
            if let Some(k) = names.iter().position(|n| n == name) {
                apply(&mut settings[k], name)?;
            } else if opaque.iter().any(|o| o.name == name) {
                // Every frame's (the one frame of a scene of opaque surfaces only names none).
                for (k, s) in settings.iter_mut().enumerate() {
                    apply(s, names.get(k).map_or("", String::as_str))?;
                }
            } else {
                let all: Vec<&str> = names
                    .iter()
                    .map(String::as_str)
                    .chain(opaque.iter().map(|o| o.name.as_str()))
                    .collect();
                bail!(
                    "{flag} {spec}: no object named \"{name}\" (objects: {})",
                    all.join(", ")
                );
            }
        }
    }
    Ok(())
}

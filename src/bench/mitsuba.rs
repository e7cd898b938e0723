//! `vnm bench mitsuba`: the see-through term against Mitsuba 3, a renderer from outside. Each
//! scene is rendered by vnm with every medium seen through (scatter 0), smooth (roughness 0),
//! lit by the built-in studio environment alone (no light: the VNM term is 0), and by Mitsuba's
//! volumetric path tracer (`scripts/mitsuba_render.py`) with the same meshes as smooth
//! dielectric interfaces between purely absorbing media, the same camera and the same
//! environment. vnm follows one transmitted branch per pixel and reflects the environment once;
//! Mitsuba follows every branch, so the difference is what the branches vnm drops carry (and
//! Mitsuba's noise). Skipped with a message when the `mitsuba` Python package is missing.
//! Writes mitsuba.md, mitsuba.csv and each scene's two images.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{bail, Context};
use glam::{DVec3, Vec3};
use vnm_render::{EnvMap, PrefilteredEnv, RenderSettings, Renderer};

/// What `vnm bench mitsuba` measures.
#[derive(Clone, Debug, clap::Args)]
pub(crate) struct MitsubaArgs {
    /// Scenes, by name: `ball` (a glass ball), `cube` (the bundled cube with its cavity, seen
    /// through), `bottle` (the bundled bottle with wine); default all three.
    #[arg(long = "scene", value_delimiter = ',')]
    pub(crate) scenes: Vec<String>,
    /// Side of the frames, pixels.
    #[arg(long, default_value_t = 96)]
    pub(crate) size: u32,
    /// Mitsuba's samples per pixel.
    #[arg(long, default_value_t = 256)]
    pub(crate) spp: u32,
    /// The Python interpreter that has the `mitsuba` package.
    #[arg(long, default_value = "python3")]
    pub(crate) python: String,
    /// Output directory.
    #[arg(long, default_value = "bench-mitsuba")]
    pub(crate) out: PathBuf,
}

/// The scenes compared, by name.
const SCENES: [&str; 3] = ["ball", "cube", "bottle"];

/// Mitsuba's path depth: deep enough for the bottle's nested interfaces.
const MAX_DEPTH: u32 = 64;

/// Exit code of the script when `mitsuba` cannot be imported.
const NO_MITSUBA: i32 = 3;

/// Side of the blocks whose means are also compared (Mitsuba's absorbing media are noisy per
/// pixel: a path is absorbed or not).
const BLOCK: usize = 4;

/// One scene's comparison.
struct Row {
    scene: String,
    pixels: usize,
    /// Per pixel, against the mean of Mitsuba's two images.
    rel_rmse: f64,
    /// Over the means of [`BLOCK`]² blocks.
    block_rel_rmse: f64,
    /// Mitsuba's own noise in that mean: half the rel RMS difference of its two images.
    noise: f64,
    /// The same over blocks.
    block_noise: f64,
    mean_ratio: f64,
    vnm_ms: f64,
    mitsuba_s: f64,
}

/// The means of the `BLOCK`² blocks of `image` (`side`² pixels) whose pixels are all covered
/// (alpha > 1/2), alpha 1; the others alpha 0.
fn block_means(image: &[[f32; 4]], side: usize) -> Vec<[f32; 4]> {
    let blocks = side / BLOCK;
    let mut out = Vec::with_capacity(blocks * blocks);
    for by in 0..blocks {
        for bx in 0..blocks {
            let mut sum = [0.0f32; 3];
            let mut covered = true;
            for y in by * BLOCK..(by + 1) * BLOCK {
                for x in bx * BLOCK..(bx + 1) * BLOCK {
                    let p = image[y * side + x];
                    covered &= p[3] > 0.5;
                    for c in 0..3 {
                        sum[c] += p[c];
                    }
                }
            }
            let n = (BLOCK * BLOCK) as f32;
            let a = if covered { 1.0 } else { 0.0 };
            out.push([sum[0] / n, sum[1] / n, sum[2] / n, a]);
        }
    }
    out
}

/// The bundled scene `file` baked at `res`.
fn bundled(file: &str, res: u32) -> anyhow::Result<vnm_bake::Bake> {
    let scene = crate::scene_cache::BUNDLED_SCENES
        .iter()
        .find(|s| s.path().ends_with(file))
        .with_context(|| format!("the bundled {file}"))?;
    let options = vnm_bake::BakeOptions {
        res,
        ..Default::default()
    };
    crate::scene_cache::load_bake(&scene.path(), &options)
}

/// The bake of scene `name` (its media are seen through by [`settings`]).
fn scene_bake(name: &str) -> anyhow::Result<vnm_bake::Bake> {
    let scene = match name {
        "ball" => vnm_bake::Scene {
            name: "glass ball".into(),
            media: vec![vnm_bake::Medium {
                name: "glass".into(),
                mesh: vnm_bake::shapes::icosphere(DVec3::ZERO, 0.5, 5),
                sigma_t: [0.8, 1.6, 3.2],
                ior: 1.5,
                roughness: 0.0,
                scatter: 0.0,
                is_void: false,
            }],
            ..Default::default()
        },
        "cube" => return bundled("cube_cavity.glb", 25),
        "bottle" => return bundled("bottle_wine.glb", 40),
        other => bail!(
            "--scene {other}: no such scene (scenes: {})",
            SCENES.join(", ")
        ),
    };
    let scene = scene.validate(Path::new(name))?;
    let options = vnm_bake::BakeOptions {
        res: 12,
        ..Default::default()
    };
    Ok(vnm_bake::bake(&scene, &options)?)
}

/// The camera of the comparison: the default view direction, framing the object.
fn camera(bake: &vnm_bake::Bake) -> vnm_render::model::view::CameraPose {
    let dir = vnm_render::model::view::direction_from_az_el(30.0, 20.0);
    let (centre, radius) = vnm_render::model::view::bounding_sphere(&bake.mesh.positions);
    let fov = vnm_render::model::view::CAMERA_FOV_Y_DEG;
    let distance = radius / (0.5 * fov.to_radians()).sin() * 1.1;
    let forward = -dir;
    let right = forward.cross(Vec3::Y).normalize();
    vnm_render::model::view::CameraPose {
        position: centre + dir * distance,
        forward,
        up: right.cross(forward).normalize(),
        yfov_deg: fov,
    }
}

/// vnm's settings for the comparison of `bake`.
fn settings(bake: &vnm_bake::Bake, size: u32) -> RenderSettings {
    let mut s = RenderSettings::new(bake);
    s.width = size;
    s.height = size;
    s.camera_pose = Some(camera(bake));
    s.irradiance = [0.0; 3];
    s.environment = true;
    s.background = true;
    s.reflect = true;
    s.see_through = true;
    s.roughness.iter_mut().for_each(|r| *r = 0.0);
    for (s, m) in s.scatter.iter_mut().zip(&bake.media) {
        // Every medium seen through; the cork too: an absorbing dielectric, as Mitsuba has it.
        *s = if m.channel.is_some() { 0.0 } else { 1.0 };
    }
    s
}

/// An interface: the media (painter's indices, `None` outside every medium) just inside and
/// just outside a triangle; the triangles of each are kept with the medium whose mesh they
/// came from.
type Interface = (Option<usize>, Option<usize>);

/// The interfaces of `bake`'s meshes as Mitsuba takes them: per triangle, the medium just
/// inside it and just outside it (painter's order, the tracer's inside rule a hundredth of a
/// voxel either side of its centroid); triangles with the same medium on both sides are no
/// interface and are left out, and an interface two meshes both give is kept once. One OBJ
/// per (inside, outside) pair, written under `dir`.
fn interfaces(
    bake: &vnm_bake::Bake,
    settings: &RenderSettings,
    dir: &Path,
) -> anyhow::Result<Vec<serde_json::Value>> {
    let tracer = vnm_bake::MeshTracer::from_bake(bake)?;
    let vertices = bake.mesh.shading_vertices()?;
    let eps = 1e-2 * bake.grid.voxel_size;
    let mut scratch = Vec::new();
    let mut top = |p: DVec3| {
        tracer
            .containing_media(p, &mut scratch)
            .iter()
            .rposition(|inside| *inside)
    };
    let mut groups: std::collections::BTreeMap<Interface, Vec<([u32; 3], u32)>> =
        Default::default();
    for (t, own) in bake.mesh.triangles.iter().zip(&bake.mesh.triangle_medium) {
        let [a, b, c] = t.map(|i| Vec3::from(bake.mesh.positions[i as usize]).as_dvec3());
        let n = (b - a).cross(c - a);
        if n.length_squared() == 0.0 {
            continue;
        }
        let n = n.normalize();
        let centroid = (a + b + c) / 3.0;
        let (inside, outside) = (top(centroid - n * eps), top(centroid + n * eps));
        if inside != outside {
            groups
                .entry((inside, outside))
                .or_default()
                .push((*t, *own));
        }
    }
    // Two media that touch give the same interface twice (the wine's top and the air pocket's
    // bottom), once from each mesh and turned opposite ways: one copy is kept, the later
    // medium's in painter's order (whose mesh the bake's labels follow there), so that a ray
    // crosses the interface once.
    let later = |g: &[([u32; 3], u32)]| g.iter().map(|(_, m)| *m).max();
    let keys: Vec<_> = groups.keys().copied().collect();
    for (inside, outside) in keys {
        let (Some(here), Some(there)) = (
            groups.get(&(inside, outside)).and_then(|g| later(g)),
            groups.get(&(outside, inside)).and_then(|g| later(g)),
        ) else {
            continue;
        };
        if here < there {
            groups.remove(&(inside, outside));
        }
    }
    let ior = |m: Option<usize>| m.map_or(1.0, |m| settings.ior[m]);
    let sigma = |m: Option<usize>| {
        m.filter(|m| bake.media[*m].channel.is_some())
            .map(|m| serde_json::json!(settings.sigma_t[m]))
            .unwrap_or(serde_json::Value::Null)
    };
    let name = |m: Option<usize>| m.map_or("outside".to_string(), |m| bake.media[m].name.clone());
    let mut shapes = Vec::new();
    for ((inside, outside), triangles) in groups {
        let path = dir.join(format!("{}-in-{}.obj", name(inside), name(outside)));
        let mut obj = String::new();
        let mut index = std::collections::HashMap::new();
        let mut faces = String::new();
        for (t, _) in &triangles {
            let ids = t.map(|v| {
                let next = index.len() + 1;
                *index.entry(v).or_insert_with(|| {
                    let p = vertices[v as usize].position;
                    let n = vertices[v as usize].normal;
                    obj.push_str(&format!(
                        "v {} {} {}\nvn {} {} {}\n",
                        p[0], p[1], p[2], n[0], n[1], n[2]
                    ));
                    next
                })
            });
            faces.push_str(&format!(
                "f {0}//{0} {1}//{1} {2}//{2}\n",
                ids[0], ids[1], ids[2]
            ));
        }
        obj.push_str(&faces);
        std::fs::write(&path, obj).with_context(|| format!("writing {}", path.display()))?;
        shapes.push(serde_json::json!({
            "obj": path,
            "int_ior": ior(inside),
            "ext_ior": ior(outside),
            "interior_sigma_t": sigma(inside),
            "exterior_sigma_t": sigma(outside),
        }));
    }
    Ok(shapes)
}

/// Runs the Mitsuba script on `json` into `exr`: the seconds it reports, or `None` (with a
/// message) when the `mitsuba` package is missing.
fn run_mitsuba(
    python: &str,
    script: &Path,
    json: &Path,
    exr: &Path,
) -> anyhow::Result<Option<f64>> {
    let run = Command::new(python)
        .arg(script)
        .arg(json)
        .arg(exr)
        .output()
        .with_context(|| format!("running {python} {}", script.display()))?;
    if run.status.code() == Some(NO_MITSUBA) {
        eprintln!(
            "skipped: the mitsuba Python package is missing (pip install mitsuba): {}",
            String::from_utf8_lossy(&run.stderr).trim()
        );
        return Ok(None);
    }
    if !run.status.success() {
        bail!(
            "{}: {}",
            script.display(),
            String::from_utf8_lossy(&run.stderr).trim()
        );
    }
    Ok(Some(
        String::from_utf8_lossy(&run.stdout)
            .trim()
            .parse::<f64>()
            .unwrap_or(f64::NAN),
    ))
}

/// Writes `env` as a linear RGB OpenEXR.
fn write_env(env: &EnvMap, path: &Path) -> anyhow::Result<()> {
    exr::prelude::write_rgb_file(path, env.width as usize, env.height as usize, |x, y| {
        let t = env.texels[y * env.width as usize + x];
        (t[0], t[1], t[2])
    })
    .with_context(|| format!("writing {}", path.display()))
}

/// Runs `vnm bench mitsuba`.
pub(crate) fn bench_mitsuba(args: &MitsubaArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        (16..=1024).contains(&args.size),
        "--size {} is out of range 16..=1024",
        args.size
    );
    anyhow::ensure!(args.spp > 0, "--spp must be positive");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/mitsuba_render.py");
    let names: Vec<String> = if args.scenes.is_empty() {
        SCENES.iter().map(|s| s.to_string()).collect()
    } else {
        args.scenes.clone()
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let map = EnvMap::studio();
    let env_path = args.out.join("studio.exr");
    write_env(&map, &env_path)?;
    let env = PrefilteredEnv::new(&map);
    let gpu = vnm_render::headless_device()?;
    let mut rows = Vec::new();
    for name in &names {
        let bake = std::sync::Arc::new(scene_bake(name)?);
        let s = settings(&bake, args.size);
        let mut renderer = Renderer::new(gpu.device.clone(), gpu.queue.clone(), bake.clone())?;
        renderer.set_environment(&env);
        let clock = Instant::now();
        renderer.render(&s)?;
        let frame = renderer.read_frame()?;
        let vnm_ms = clock.elapsed().as_secs_f64() * 1e3;
        let ours = frame.shaded();
        let dir = args.out.join(name);
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        let pose = s.camera_pose.expect("set above");
        let scene = serde_json::json!({
            "width": args.size,
            "height": args.size,
            "spp": args.spp,
            "max_depth": MAX_DEPTH,
            "camera": {
                "origin": pose.position.to_array(),
                "target": (pose.position + pose.forward).to_array(),
                "up": pose.up.to_array(),
                "fov_y_deg": pose.yfov_deg,
            },
            "environment": {"exr": env_path.canonicalize()?, "scale": s.env_intensity},
            "shapes": interfaces(&bake, &s, &dir)?,
        });
        let mut images = Vec::new();
        let mut mitsuba_s = 0.0;
        for seed in [0u32, 1] {
            let mut scene = scene.clone();
            scene["seed"] = serde_json::json!(seed);
            let json = dir.join(format!("scene-{seed}.json"));
            std::fs::write(&json, serde_json::to_string_pretty(&scene)?)?;
            let exr = dir.join(format!("mitsuba-{seed}.exr"));
            eprintln!("{name}: Mitsuba at {} spp, seed {seed}", args.spp);
            let Some(seconds) = run_mitsuba(&args.python, &script, &json, &exr)? else {
                return Ok(());
            };
            mitsuba_s += seconds;
            let image = crate::compare::read_exr(&exr)?;
            anyhow::ensure!(
                (image.width, image.height) == (args.size as usize, args.size as usize),
                "{}: {}x{}, not {}x{}",
                exr.display(),
                image.width,
                image.height,
                args.size,
                args.size
            );
            // vnm's coverage marks the object for both.
            images.push(
                image
                    .pixels
                    .iter()
                    .zip(&ours)
                    .map(|(t, o)| [t[0], t[1], t[2], o[3]])
                    .collect::<Vec<_>>(),
            );
        }
        let theirs: Vec<[f32; 4]> = images[0]
            .iter()
            .zip(&images[1])
            .map(|(a, b)| [0, 1, 2, 3].map(|c| 0.5 * (a[c] + b[c])))
            .collect();
        let side = args.size as usize;
        let c = crate::compare::compare(&ours, &theirs)?;
        let blocks =
            crate::compare::compare(&block_means(&ours, side), &block_means(&theirs, side))?;
        let noise = 0.5 * crate::compare::compare(&images[0], &images[1])?.rel_rmse;
        let block_noise = 0.5
            * crate::compare::compare(
                &block_means(&images[0], side),
                &block_means(&images[1], side),
            )?
            .rel_rmse;
        for (file, image) in [("vnm.png", &ours), ("mitsuba.png", &theirs)] {
            let px = vnm_render::model::tonemap::to_srgb8(
                image,
                1.0,
                vnm_render::model::tonemap::ToneMap::default(),
            );
            let path = dir.join(file);
            image::save_buffer(&path, &px, args.size, args.size, image::ColorType::Rgba8)
                .with_context(|| format!("writing {}", path.display()))?;
        }
        eprintln!(
            "{name}: rel RMSE {:.2} % per pixel (Mitsuba's noise {:.2} %), {:.2} % over {}² \
             blocks (noise {:.2} %), over {} pixels; mean ratio {:.3}",
            100.0 * c.rel_rmse,
            100.0 * noise,
            100.0 * blocks.rel_rmse,
            BLOCK,
            100.0 * block_noise,
            c.pixels,
            c.mean_ratio
        );
        rows.push(Row {
            scene: name.clone(),
            pixels: c.pixels,
            rel_rmse: c.rel_rmse,
            block_rel_rmse: blocks.rel_rmse,
            noise,
            block_noise,
            mean_ratio: c.mean_ratio,
            vnm_ms,
            mitsuba_s,
        });
    }
    let mut md = format!(
        "# The see-through term against Mitsuba 3\n\n{} px², Mitsuba `volpath` at depth \
         {MAX_DEPTH}, two images of {} spp (seeds 0 and 1) averaged; vnm on {} ({:?}). Object \
         pixels only; every medium smooth and seen through, the studio environment the only \
         light. *noise*: Mitsuba's own, half the rel RMS difference of its two images; \
         *{BLOCK}² blocks*: the same over block means.\n\n| scene | pixels | rel RMSE | noise \
         | rel RMSE, {BLOCK}² blocks | noise, blocks | mean vnm / Mitsuba | vnm ms (first frame, \
         with the trace) | Mitsuba s |\n|---|---|---|---|---|---|---|---|---|\n",
        args.size, args.spp, gpu.adapter.name, gpu.adapter.backend
    );
    let mut csv = String::from(
        "scene,pixels,rel_rmse,noise,block_rel_rmse,block_noise,mean_ratio,vnm_ms,mitsuba_s\n",
    );
    let pct = |v: f64| format!("{:.2} %", 100.0 * v);
    for r in &rows {
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {:.3} | {:.1} | {:.1} |\n",
            r.scene,
            r.pixels,
            pct(r.rel_rmse),
            pct(r.noise),
            pct(r.block_rel_rmse),
            pct(r.block_noise),
            r.mean_ratio,
            r.vnm_ms,
            r.mitsuba_s
        ));
        csv.push_str(&format!(
            "{},{},{:.5},{:.5},{:.5},{:.5},{:.4},{:.2},{:.2}\n",
            r.scene,
            r.pixels,
            r.rel_rmse,
            r.noise,
            r.block_rel_rmse,
            r.block_noise,
            r.mean_ratio,
            r.vnm_ms,
            r.mitsuba_s
        ));
    }
    for (file, text) in [("mitsuba.md", &md), ("mitsuba.csv", &csv)] {
        let p = args.out.join(file);
        std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
    }
    println!("{md}");
    Ok(())
}

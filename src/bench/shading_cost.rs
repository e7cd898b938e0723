//! `vnm bench shading`: what the surface terms (reflection, environment, ground) cost next to the transmission term.
//! Per scene, one bake and one renderer with the built-in studio environment; frames of the
//! same view with the terms added one at a time (the transmission term alone, + the reflection
//! of the light, + the environment's reflection and background, + the ground plane with its
//! shadow, then an opaque floor in its place with the shadow map), every pass timed in every
//! frame (the light maps are not reused), the median per pass. Writes shading.md and
//! shading.csv.

use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use vnm_bake::BakeOptions;
use vnm_render::{EnvMap, PrefilteredEnv, RenderSettings, Renderer};

use super::metrics;

/// What `vnm bench shading` measures.
#[derive(Clone, Debug, clap::Args)]
pub(crate) struct ShadingArgs {
    /// Scenes as PATH=RES (default: the bundled cube at 25 and bottle at 60); repeatable.
    #[arg(long = "scene")]
    pub(crate) scenes: Vec<String>,
    /// Side of the frames, pixels.
    #[arg(long, default_value_t = 256)]
    pub(crate) size: u32,
    /// Light-map side, texels.
    #[arg(long, default_value_t = 1024)]
    pub(crate) light_map: u32,
    /// Timed frames per configuration (the median per pass is reported), after two untimed.
    #[arg(long, default_value_t = 7)]
    pub(crate) frames: u32,
    /// Output directory.
    #[arg(long, default_value = "bench-shading")]
    pub(crate) out: PathBuf,
}

/// Turns a configuration's terms on in the settings.
type AddTerms = fn(&mut RenderSettings);

/// The terms a configuration adds, in order.
const CONFIGS: [(&str, AddTerms); 5] = [
    ("transmission", |_| {}),
    ("+ reflect", |s| s.reflect = true),
    ("+ environment", |s| {
        s.reflect = true;
        s.environment = true;
        s.background = true;
    }),
    ("+ ground", |s| {
        s.reflect = true;
        s.environment = true;
        s.background = true;
        s.ground = true;
    }),
    (SEE_THROUGH_TERMS, see_through_everywhere),
];

/// The see-through configuration: every medium seen through (scatter 0), with the
/// environment it sees.
const SEE_THROUGH_TERMS: &str = "+ environment + see-through";

fn see_through_everywhere(s: &mut RenderSettings) {
    s.reflect = true;
    s.environment = true;
    s.background = true;
    s.see_through = true;
    s.scatter.iter_mut().for_each(|v| *v = 0.0);
}

/// The see-through configuration with the camera turning a tenth of a degree every frame, as
/// in a viewer's orbit: each frame traces the camera's paths anew ("view paths").
const SEE_THROUGH_MOVING_TERMS: &str = "+ environment + see-through, camera moving";

/// The configuration with an opaque floor.
const OPAQUE_TERMS: &str = "+ environment + opaque floor";

/// The light configurations (with the reflection): a point light, a spot, and 2 and 4 point
/// lights; each light costs its own maps, gather and reflection.
const LIGHT_CONFIGS: [(&str, usize, bool); 4] = [
    ("+ reflect + point light", 1, false),
    ("+ reflect + spot light", 1, true),
    ("+ reflect + 2 point lights", 2, false),
    ("+ reflect + 4 point lights", 4, false),
];

/// `count` lights around `bake`'s object, three radii out at elevation 30° and azimuths 200°,
/// 80°, 320° and 140°, each giving the default irradiance (pi) at its centre: point lights, or a
/// spot aimed at the centre (20°/30° cones) for `spot`.
fn lights_around(
    bake: &vnm_bake::Bake,
    count: usize,
    spot: bool,
) -> Vec<(vnm_render::Light, [f32; 3])> {
    let (centre, radius) = vnm_render::model::view::bounding_sphere(&bake.mesh.positions);
    let d = 3.0 * radius;
    [200.0, 80.0, 320.0, 140.0]
        .into_iter()
        .take(count)
        .map(|az| {
            let towards = vnm_render::direction_from_az_el(az, 30.0);
            let position = centre + towards * d;
            let light = if spot {
                vnm_render::Light::Spot {
                    position,
                    axis: -towards,
                    inner_deg: 20.0,
                    outer_deg: 30.0,
                    range: None,
                }
            } else {
                vnm_render::Light::Point {
                    position,
                    range: None,
                }
            };
            (light, vnm_render::DEFAULT_IRRADIANCE.map(|e| e * d * d))
        })
        .collect()
}

/// An opaque floor under `bake`'s object: a grey square as wide as the ground plane, just under its
/// lowest vertex (where the ground plane would lie).
fn floor_under(bake: &vnm_bake::Bake) -> vnm_bake::OpaqueSurface {
    let (height, centre, radius) = vnm_render::model::ground::ground_plane(&bake.mesh.positions);
    let (h, r) = (height as f64, radius as f64);
    let c = centre.as_dvec3();
    let p = |x: f64, z: f64| glam::DVec3::new(c.x + x * r, h, c.z + z * r);
    vnm_bake::OpaqueSurface {
        name: "floor".into(),
        mesh: vnm_bake::Mesh {
            positions: vec![p(-1.0, -1.0), p(1.0, -1.0), p(1.0, 1.0), p(-1.0, 1.0)],
            normals: vec![glam::Vec3::Y; 4],
            triangles: vec![[0, 2, 1], [0, 3, 2]],
        },
        material: vnm_bake::OpaqueMaterial {
            base_color: [0.6; 3],
            metallic: 0.0,
            roughness: 0.7,
        },
        texture: None,
    }
}

/// One measured configuration: the median ms of every pass that ran, in pass order.
struct ConfigRow {
    scene: String,
    terms: &'static str,
    passes: Vec<(&'static str, f64)>,
    frame_ms: f64,
}

/// Runs the measurement and writes its outputs.
pub(crate) fn bench_shading(args: &ShadingArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        (16..=4096).contains(&args.size),
        "--size {} is out of range 16..=4096",
        args.size
    );
    anyhow::ensure!(args.frames > 0, "--frames must be positive");
    let scenes = if args.scenes.is_empty() {
        crate::scene_cache::BUNDLED_SCENES
            .iter()
            .map(|s| (s.path(), s.res))
            .collect()
    } else {
        args.scenes
            .iter()
            .map(|s| crate::args::parse_scene_res(s, None))
            .collect::<anyhow::Result<Vec<_>>>()?
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let gpu = vnm_render::headless_device()?;
    let clock = Instant::now();
    let env = PrefilteredEnv::new(&EnvMap::studio());
    let prefilter_ms = clock.elapsed().as_secs_f64() * 1e3;
    let mut rows = Vec::new();
    for (path, res) in &scenes {
        let name = path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_else(|| path.display().to_string());
        eprintln!("{name}: baking at {res}");
        let options = BakeOptions {
            res: *res,
            ..BakeOptions::default()
        };
        let bake = crate::scene_cache::load_bake(path, &options)?;
        let mut renderer = Renderer::new(
            gpu.device.clone(),
            gpu.queue.clone(),
            std::sync::Arc::new(bake),
        )?;
        renderer.reuse_light_maps(false);
        renderer.set_environment(&env);
        // Timestamps where the device has them (real GPUs); the wall clock on llvmpipe.
        if let Err(e) = renderer.use_gpu_timestamps(gpu.timestamps) {
            tracing::warn!("GPU timestamps unavailable, timing with the wall clock: {e}");
        }
        let mut base = RenderSettings::new(renderer.bake());
        base.width = args.size;
        base.height = args.size;
        base.light_map = args.light_map;
        base.reflect = false;
        base.see_through = false;
        base.timed = true;
        for (terms, add) in CONFIGS {
            eprintln!("{name}: {terms}");
            let mut s = base.clone();
            add(&mut s);
            rows.push(time_config(&mut renderer, &s, &name, terms, args.frames)?);
        }
        eprintln!("{name}: {SEE_THROUGH_MOVING_TERMS}");
        let mut s = base.clone();
        see_through_everywhere(&mut s);
        rows.push(time_moving(
            &mut renderer,
            &s,
            &name,
            SEE_THROUGH_MOVING_TERMS,
            args.frames,
        )?);
        // The environment's terms over an opaque floor instead of the ground plane: the shadow
        // map and the opaque surfaces' shading.
        eprintln!("{name}: {OPAQUE_TERMS}");
        renderer.set_opaque(&[floor_under(renderer.bake())])?;
        let mut s = base.clone();
        s.reflect = true;
        s.environment = true;
        s.background = true;
        rows.push(time_config(
            &mut renderer,
            &s,
            &name,
            OPAQUE_TERMS,
            args.frames,
        )?);
        renderer.set_opaque(&[])?;
        for (terms, count, spot) in LIGHT_CONFIGS {
            eprintln!("{name}: {terms}");
            let mut s = base.clone();
            s.reflect = true;
            let mut lights = lights_around(renderer.bake(), count, spot).into_iter();
            if let Some(first) = lights.next() {
                (s.light, s.irradiance) = first;
            }
            s.extra_lights = lights.collect();
            rows.push(time_config(&mut renderer, &s, &name, terms, args.frames)?);
        }
    }
    let md = markdown(&rows, &gpu, args, prefilter_ms);
    let csv = csv(&rows);
    for (file, text) in [("shading.md", &md), ("shading.csv", &csv)] {
        let p = args.out.join(file);
        std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
    }
    println!("{md}");
    Ok(())
}

fn time_config(
    renderer: &mut Renderer,
    settings: &RenderSettings,
    scene: &str,
    terms: &'static str,
    frames: u32,
) -> anyhow::Result<ConfigRow> {
    time_frames(renderer, scene, terms, frames, |_| settings.clone())
}

/// [`time_config`] with the camera turned 0.1° about the vertical every frame.
fn time_moving(
    renderer: &mut Renderer,
    settings: &RenderSettings,
    scene: &str,
    terms: &'static str,
    frames: u32,
) -> anyhow::Result<ConfigRow> {
    time_frames(renderer, scene, terms, frames, |k| {
        let turn = glam::Quat::from_rotation_y((0.1 * k as f32).to_radians());
        RenderSettings {
            camera_dir: turn * settings.camera_dir,
            ..settings.clone()
        }
    })
}

/// The median time of each pass over `frames` frames of `settings_of(frame)`, after two
/// untimed ones.
fn time_frames(
    renderer: &mut Renderer,
    scene: &str,
    terms: &'static str,
    frames: u32,
    settings_of: impl Fn(u32) -> RenderSettings,
) -> anyhow::Result<ConfigRow> {
    for k in 0..2 {
        renderer.render(&settings_of(k))?;
    }
    let mut order: Vec<&'static str> = Vec::new();
    let mut samples: HashMap<&'static str, Vec<f64>> = HashMap::new();
    let mut totals = Vec::new();
    for k in 0..frames {
        let timings = renderer.render(&settings_of(2 + k))?;
        let mut total = 0.0;
        for (name, d) in &timings.passes {
            let ms = d.as_secs_f64() * 1e3;
            if !order.contains(name) {
                order.push(name);
            }
            samples.entry(name).or_default().push(ms);
            total += ms;
        }
        totals.push(total);
    }
    let passes = order
        .iter()
        .map(|n| (*n, metrics::median(&samples[n]).unwrap_or(0.0)))
        .collect();
    Ok(ConfigRow {
        scene: scene.into(),
        terms,
        passes,
        frame_ms: metrics::median(&totals).unwrap_or(0.0),
    })
}

/// Every pass name in the order the rows first show them.
fn pass_columns(rows: &[ConfigRow]) -> Vec<&'static str> {
    let mut columns = Vec::new();
    for r in rows {
        for (name, _) in &r.passes {
            if !columns.contains(name) {
                columns.push(*name);
            }
        }
    }
    columns
}

fn ms_of(row: &ConfigRow, pass: &str) -> Option<f64> {
    row.passes
        .iter()
        .find(|(n, _)| *n == pass)
        .map(|(_, ms)| *ms)
}

/// The passes of the transmission term itself; the rest are the surface terms.
const TRANSMISSION_PASSES: [&str; 4] = ["light", "tap coverage", "camera", "gather"];

/// The row's surface terms: their ms together, and that over the same frames' gather ms (a
/// ratio within one row, which a change of machine load between rows leaves alone).
fn terms_cost(row: &ConfigRow) -> (f64, Option<f64>) {
    let added: f64 = row
        .passes
        .iter()
        .filter(|(n, _)| !TRANSMISSION_PASSES.contains(n))
        .fold(0.0, |sum, (_, ms)| sum + ms);
    let gather = ms_of(row, "gather").filter(|g| *g > 0.0);
    (added, gather.map(|g| added / g))
}

fn markdown(
    rows: &[ConfigRow],
    gpu: &vnm_render::HeadlessDevice,
    args: &ShadingArgs,
    prefilter_ms: f64,
) -> String {
    let columns = pass_columns(rows);
    let clock = if gpu.timestamps {
        "GPU timestamps"
    } else {
        "wall clock after device.poll per pass"
    };
    let mut md = format!(
        "Adapter: {} ({:?}, {:?}); {}x{} px, {}² light map, the built-in studio environment \
         (prefiltered once on the CPU in {prefilter_ms:.0} ms); median of {} frames per row \
         after 2 untimed, every pass in every frame ({clock}). *terms ms*: the passes past \
         light, camera and gather; *terms / gather*: that over the same frames' gather.\n\n\
         | scene | terms |",
        gpu.adapter.name,
        gpu.adapter.backend,
        gpu.adapter.device_type,
        args.size,
        args.size,
        args.light_map,
        args.frames
    );
    for c in &columns {
        md.push_str(&format!(" {c} ms |"));
    }
    md.push_str(" frame ms | terms ms | terms / gather |\n|---|---|");
    md.push_str(&"---|".repeat(columns.len() + 3));
    md.push('\n');
    for r in rows {
        md.push_str(&format!("| {} | {} |", r.scene, r.terms));
        for c in &columns {
            match ms_of(r, c) {
                Some(ms) => md.push_str(&format!(" {ms:.2} |")),
                None => md.push_str(" |"),
            }
        }
        let (added, ratio) = terms_cost(r);
        let ratio = ratio.map_or(String::new(), |x| format!("{x:.3}"));
        md.push_str(&format!(" {:.2} | {added:.2} | {ratio} |\n", r.frame_ms));
    }
    md
}

fn csv(rows: &[ConfigRow]) -> String {
    let mut csv = String::from("scene,terms,pass,ms\n");
    for r in rows {
        for (pass, ms) in r
            .passes
            .iter()
            .chain(std::iter::once(&("frame", r.frame_ms)))
        {
            csv.push_str(&format!("{},{},{pass},{ms:.3}\n", r.scene, r.terms));
        }
    }
    csv
}

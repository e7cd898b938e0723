//! `vnm inspect`: the header, statistics and single pairs of a .vnm file, or, for a scene file,
//! what would be baked (each translucent object and the grid it gets), what is opaque and the
//! lights.

use std::path::PathBuf;

use anyhow::Context;
use serde_json::json;
use vnm_bake::{pair_count, Bake, BakeOptions, Grid, LightKind, Scene, SceneLight};

/// Arguments of `vnm inspect`.
#[derive(clap::Args)]
pub(crate) struct InspectArgs {
    /// A .vnm bake; or a scene file (.gltf, .glb, .obj, .toml), for the media it would bake, the
    /// opaque surfaces beside them, the lights and the import warnings.
    file: PathBuf,
    /// Print JSON (documented in docs/FORMAT.md) instead of text.
    #[arg(long)]
    json: bool,
    /// Print the per-medium lengths between surface voxels I and J.
    #[arg(long, num_args = 2, value_names = ["I", "J"])]
    pair: Option<Vec<usize>>,
    /// For a scene file: the grid each translucent object would get at this `vnm bake --res`
    /// (voxels along the object's longest axis; default: `vnm bake`'s).
    #[arg(long)]
    res: Option<u32>,
}

pub(crate) fn run(args: &InspectArgs) -> anyhow::Result<()> {
    if !crate::scene_cache::is_bake_file(&args.file) {
        return inspect_scene(args);
    }
    if let Some(res) = args.res {
        anyhow::bail!(
            "--res {res} sets the grid a scene file would get: {} is a bake, its grid is baked in",
            args.file.display()
        );
    }
    let bake = vnm_bake::read_bake(&args.file)?;
    let report = match &args.pair {
        Some(p) => pair_report(&bake, p[0], p[1])?,
        None => summary(&bake),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_text(&report, 0);
    }
    Ok(())
}

/// `vnm inspect SCENE`: loads (and validates) the scene as `vnm bake` would, without baking.
fn inspect_scene(args: &InspectArgs) -> anyhow::Result<()> {
    if args.pair.is_some() {
        anyhow::bail!(
            "--pair reads the lengths of a bake: give a .vnm file (`vnm bake {}` makes one)",
            args.file.display()
        );
    }
    let scene = vnm_bake::load_scene(&args.file)?;
    let res = args.res.unwrap_or(BakeOptions::default().res);
    let objects = crate::scene_cache::named_objects(&args.file, &scene)
        .into_iter()
        .map(|(name, object)| {
            let grid = object
                .grid(res)
                .with_context(|| format!("--res {res}: object \"{name}\""))?;
            Ok(Object {
                name,
                scene: object,
                grid,
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    if args.json {
        let report = scene_report(&scene, &objects, res);
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_scene(&scene, &objects, res);
    }
    Ok(())
}

/// A translucent object of a scene as `vnm bake` names it, and the grid it is baked on.
struct Object {
    name: String,
    scene: Scene,
    grid: Grid,
}

/// One translucent object as JSON: `name`, `media` (their names, in file order), `bounds` and the
/// `grid` it gets at `res` (`res`, `dims`, `voxel_size`, `origin`).
fn object_report(object: &Object, res: u32) -> serde_json::Value {
    let media: Vec<&str> = object.scene.media.iter().map(|m| m.name.as_str()).collect();
    let bounds = object
        .scene
        .bounds()
        .map(|(lo, hi)| json!({"min": lo.to_array(), "max": hi.to_array()}));
    let grid = object.grid;
    json!({
        "name": object.name,
        "media": media,
        "bounds": bounds,
        "grid": {"res": res, "dims": grid.dims, "voxel_size": grid.voxel_size,
                 "origin": grid.origin},
    })
}

/// What a scene file holds, as JSON: the media the bake would take (with their bounds), the
/// translucent objects they form (each with the grid it gets at `res`), the opaque surfaces, the
/// lights, the warnings.
fn scene_report(scene: &Scene, objects: &[Object], res: u32) -> serde_json::Value {
    let channels = scene.channels();
    let media: Vec<serde_json::Value> = scene
        .media
        .iter()
        .zip(&channels)
        .map(|(m, channel)| {
            json!({"name": m.name, "triangles": m.mesh.triangles.len(), "void": m.is_void,
                   "channel": channel, "sigma_t": m.sigma_t, "ior": m.ior, "roughness": m.roughness,
                   "scatter": m.scatter})
        })
        .collect();
    let opaque: Vec<serde_json::Value> = scene
        .opaque
        .iter()
        .map(|o| {
            let texture = o.texture.as_ref().map(|t| {
                json!({"source": t.image.source, "width": t.image.width,
                       "height": t.image.height})
            });
            json!({"name": o.name, "triangles": o.mesh.triangles.len(),
                   "base_color": o.material.base_color, "metallic": o.material.metallic,
                   "roughness": o.material.roughness, "base_color_texture": texture})
        })
        .collect();
    let bounds = scene
        .bounds()
        .map(|(lo, hi)| json!({"min": lo.to_array(), "max": hi.to_array()}));
    json!({
        "scene": scene.name,
        "bounds": bounds,
        "channels": scene.channel_count(),
        "media": media,
        "objects": objects.iter().map(|o| object_report(o, res)).collect::<Vec<_>>(),
        "opaque": opaque,
        "lights": scene.lights.iter().map(light_report).collect::<Vec<_>>(),
        "cameras": scene.cameras.iter().map(|c| serde_json::json!({
            "name": c.name,
            "position": c.position,
            "forward": c.forward,
            "up": c.up,
            "yfov_deg": c.yfov_deg,
        })).collect::<Vec<_>>(),
        "warnings": scene.warnings,
    })
}

/// One light as JSON: `name`, `type`, by type `towards` (directional) or `position` (point,
/// spot) and a spot's `axis`, `inner_deg` and `outer_deg`, then `intensity` (lux or candela),
/// `color` and `range` (null: none).
fn light_report(light: &SceneLight) -> serde_json::Value {
    let mut entry = match light.kind {
        LightKind::Directional { towards } => {
            json!({"name": light.name, "type": "directional", "towards": towards})
        }
        LightKind::Point { position } => {
            json!({"name": light.name, "type": "point", "position": position})
        }
        LightKind::Spot {
            position,
            axis,
            inner_deg,
            outer_deg,
        } => json!({"name": light.name, "type": "spot", "position": position, "axis": axis,
                    "inner_deg": inner_deg, "outer_deg": outer_deg}),
    };
    entry["intensity"] = json!(light.intensity);
    entry["color"] = json!(light.color);
    entry["range"] = json!(light.range);
    entry
}

/// One light as a line of text: `point at (0, 2, 0), intensity 40 cd, colour (1, 0.9, 0.8),
/// range none`.
fn light_line(light: &SceneLight) -> String {
    // `+ 0.0`: a negative zero prints as 0.
    let v = |v: [f32; 3]| format!("({}, {}, {})", v[0] + 0.0, v[1] + 0.0, v[2] + 0.0);
    let (what, unit) = match light.kind {
        LightKind::Directional { towards } => (format!("directional towards {}", v(towards)), "lx"),
        LightKind::Point { position } => (format!("point at {}", v(position)), "cd"),
        LightKind::Spot {
            position,
            axis,
            inner_deg,
            outer_deg,
        } => (
            format!(
                "spot at {} along {}, cone {inner_deg}..{outer_deg} degrees",
                v(position),
                v(axis)
            ),
            "cd",
        ),
    };
    let range = light
        .range
        .map_or_else(|| "none".to_owned(), |r| r.to_string());
    format!(
        "{what}, intensity {} {unit}, colour {}, range {range}",
        light.intensity,
        v(light.color)
    )
}

/// The scene report as text.
fn print_scene(scene: &Scene, objects: &[Object], res: u32) {
    println!("scene: {}", scene.name);
    let count = match scene.media.len() {
        1 => "1 medium".to_owned(),
        n => format!("{n} media"),
    };
    match scene.bounds() {
        Some((lo, hi)) => println!(
            "baked (translucent): {count}, bounds {:?} .. {:?}",
            // As f32: the files' precision, without the digits of its rounding.
            lo.as_vec3().to_array(),
            hi.as_vec3().to_array()
        ),
        None => println!("baked (translucent): {count}"),
    }
    for m in &scene.media {
        let what = if m.is_void {
            "void".to_owned()
        } else {
            format!(
                "sigma_t {:?}, ior {}, roughness {}, scatter {}",
                m.sigma_t, m.ior, m.roughness, m.scatter
            )
        };
        println!("  {}: {} triangles, {what}", m.name, m.mesh.triangles.len());
    }
    println!(
        "translucent objects (each baked on its own grid, --res {res}): {}",
        objects.len()
    );
    if objects.is_empty() {
        println!(
            "  no translucent object: nothing to bake; `vnm render` and `vnm view` show the \
             opaque surfaces only"
        );
    }
    // As f32: the files' precision, without the digits of its rounding.
    let v = |v: [f64; 3]| v.map(|c| c as f32);
    for o in objects {
        let media: Vec<&str> = o.scene.media.iter().map(|m| m.name.as_str()).collect();
        let [x, y, z] = o.grid.dims;
        println!(
            "  {}: media [{}], grid {x}x{y}x{z} voxels of {:.4e} from {:?}",
            o.name,
            media.join(", "),
            o.grid.voxel_size,
            v(o.grid.origin)
        );
    }
    println!("opaque (drawn, not baked): {}", scene.opaque.len());
    for o in &scene.opaque {
        let texture = o.texture.as_ref().map_or(String::new(), |t| {
            format!(
                " times the texture {} ({}x{})",
                t.image.source, t.image.width, t.image.height
            )
        });
        println!(
            "  {}: {} triangles, base colour {:?}{texture}, metallic {}, roughness {}",
            o.name,
            o.mesh.triangles.len(),
            o.material.base_color,
            o.material.metallic,
            o.material.roughness
        );
    }
    if scene.lights.is_empty() {
        println!("lights (not baked): none, the renderer's default light");
    } else {
        println!("lights (not baked): {}", scene.lights.len());
    }
    for light in &scene.lights {
        println!("  {}: {}", light.name, light_line(light));
    }
    println!(
        "cameras (vnm render --scene-camera NAME): {}",
        scene.cameras.len()
    );
    for c in &scene.cameras {
        let [x, y, z] = c.position;
        let [fx, fy, fz] = c.forward;
        println!(
            "  {}: at ({x}, {y}, {z}) looking along ({fx}, {fy}, {fz}), {}° tall",
            c.name, c.yfov_deg
        );
    }
    println!("warnings: {}", scene.warnings.len());
    for w in &scene.warnings {
        println!("  {w}");
    }
}

fn pair_report(bake: &Bake, i: usize, j: usize) -> anyhow::Result<serde_json::Value> {
    let s = bake.surface_voxels.len();
    if i >= s || j >= s {
        anyhow::bail!("--pair {i} {j}: surface ids go from 0 to {}", s - 1);
    }
    if bake.lut.mode() == vnm_bake::LutMode::Light {
        anyhow::bail!(
            "--pair {i} {j}: a light bake (--lut light) holds no pair lengths (the renderer \
             traces them for the current light)"
        );
    }
    let (a, b) = (bake.surface_point(i), bake.surface_point(j));
    let lengths: Vec<serde_json::Value> = bake
        .media
        .iter()
        .filter_map(|m| {
            let c = m.channel? as usize;
            let l = bake.lut.length(i, j, c);
            Some(json!({"medium": m.name, "channel": c, "length": l,
                        "length_voxels": l as f64 / bake.grid.voxel_size}))
        })
        .collect();
    Ok(json!({
        "pair": [i, j],
        "row": vnm_bake::pair_row(i, j),
        "points": [a.to_array(), b.to_array()],
        "segment_length": a.distance(b),
        "lengths": lengths,
    }))
}

fn summary(bake: &Bake) -> serde_json::Value {
    let s = bake.surface_voxels.len();
    let c = bake.lut.channels;
    let light = bake.lut.mode() == vnm_bake::LutMode::Light;
    let pairs = if light { 0 } else { pair_count(s) };
    let bytes_per_entry = bake.lut.byte_len() / (pairs * c).max(1);
    let media: Vec<serde_json::Value> = bake
        .media
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let label = k + 1;
            let voxels = bake.labels.iter().filter(|l| **l as usize == label).count();
            let mut entry = json!({
                "name": m.name, "label": label, "channel": m.channel, "void": m.channel.is_none(),
                "sigma_t": m.sigma_t, "ior": m.ior, "roughness": m.roughness, "scatter": m.scatter,
                "voxels": voxels,
            });
            if let Some(ch) = m.channel.filter(|_| !light) {
                let (mut max, mut sum) = (0.0f64, 0.0f64);
                for row in 0..pairs {
                    let raw = raw_entry(bake, row * c + ch as usize) as f64;
                    max = max.max(raw);
                    sum += raw;
                }
                let to_voxels = bake.lut.scale as f64 / bake.grid.voxel_size;
                entry["lut_bytes"] = json!(pairs * bytes_per_entry);
                entry["max_length_voxels"] = json!(max * to_voxels);
                entry["mean_length_voxels"] = json!(sum / pairs as f64 * to_voxels);
            }
            entry
        })
        .collect();
    let mut tensors = json!({
        "labels": {"dtype": "U8", "shape": [bake.grid.dims[2], bake.grid.dims[1], bake.grid.dims[0]], "bytes": bake.labels.len(),
                   "meaning": "medium owning each voxel centre: 0 empty, k = 1 + media index"},
        "surface_voxels": {"dtype": "U32", "shape": [s], "bytes": 4 * s,
                           "meaning": "linear voxel index x + nx*(y + ny*z) of each surface id"},
        "surface_points": {"dtype": "F32", "shape": [s, 3], "bytes": 12 * s,
                           "meaning": "world-space LUT endpoint of each surface id"},
        "lut": {"dtype": format!("{:?}", bake.lut.format()).to_uppercase(), "shape": [pairs, c], "bytes": bake.lut.byte_len(),
                "meaning": "per-channel length / scale of pair (i <= j) at row j*(j+1)/2 + i"},
        "mesh_positions": {"dtype": "F32", "shape": [bake.mesh.positions.len(), 3], "bytes": 12 * bake.mesh.positions.len(),
                           "meaning": "vertices of every medium's mesh"},
        "mesh_normals": {"dtype": "F32", "shape": [bake.mesh.normals.len(), 3], "bytes": 12 * bake.mesh.normals.len(),
                         "meaning": "unit vertex normals"},
        "mesh_triangles": {"dtype": "U32", "shape": [bake.mesh.triangles.len(), 3], "bytes": 12 * bake.mesh.triangles.len(),
                           "meaning": "vertex indices, counter-clockwise seen from outside"},
        "triangle_medium": {"dtype": "U32", "shape": [bake.mesh.triangles.len()], "bytes": 4 * bake.mesh.triangles.len(),
                            "meaning": "media index of each triangle"},
        "triangle_exterior": {"dtype": "U8", "shape": [bake.mesh.triangles.len()], "bytes": bake.mesh.triangles.len(),
                              "meaning": "1 for triangles of the exterior-facing (rendered) surface"},
    });
    if light {
        if let Some(t) = tensors.as_object_mut() {
            t.remove("lut");
        }
    }
    json!({
        "format": vnm_bake::FORMAT,
        "lut_mode": bake.lut.mode().to_string(),
        "version": vnm_bake::VERSION,
        "method": bake.method.to_string(),
        "res": bake.res,
        "grid": {"origin": bake.grid.origin, "voxel_size": bake.grid.voxel_size, "dims": bake.grid.dims},
        "surface_count": s,
        "channels": c,
        "pairs": pairs,
        "lut_scale": bake.lut.scale,
        "lut_step_voxels": bake.lut.scale as f64 / bake.grid.voxel_size,
        "media": media,
        "tensors": tensors,
    })
}

fn raw_entry(bake: &Bake, k: usize) -> u16 {
    match &bake.lut.data {
        vnm_bake::LutData::U16(v) => v[k],
        vnm_bake::LutData::U8(v) => v[k] as u16,
        vnm_bake::LutData::Light => 0,
    }
}

/// Prints a JSON value as indented `key: value` lines.
fn print_text(value: &serde_json::Value, indent: usize) {
    let pad = "  ".repeat(indent);
    match value {
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                if v.is_object()
                    || (v.is_array()
                        && v.as_array()
                            .is_some_and(|a| a.iter().any(|x| x.is_object())))
                {
                    println!("{pad}{k}:");
                    print_text(v, indent + 1);
                } else {
                    println!("{pad}{k}: {v}");
                }
            }
        }
        serde_json::Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                println!("{pad}[{i}]");
                print_text(v, indent + 1);
            }
        }
        other => println!("{pad}{other}"),
    }
}

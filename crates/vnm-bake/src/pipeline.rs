//! The bake pipeline: grid, labels, surface, LUT, with a size budget.

use std::time::Instant;

use crate::bake::{Bake, BakeTimings, BakedMesh, MediumInfo};
use crate::error::{BakeError, Result};
use crate::grid::{Grid, MIN_RES};
use crate::lut::full::{compute_lut, LutInputs};
use crate::options::BakeOptions;
use crate::scene::Scene;
use crate::surface::{build_surface, Surface};
use crate::table::{lut_bytes, pair_count, Lut, LutData, LutFormat, LutMethod, LutMode};
use crate::trace::MeshTracer;
use crate::voxelize::{exterior_voxels, label_voxels};

/// Everything before the LUT: cheap, and enough to know the LUT's size.
struct Prepass {
    grid: Grid,
    labels: Vec<u8>,
    surface: Surface,
    meshes: MeshTracer,
    timings: BakeTimings,
}

fn prepass(scene: &Scene, res: u32) -> Result<Prepass> {
    let grid = scene.grid(res)?;
    let mut timings = BakeTimings::default();
    let clock = Instant::now();
    let meshes = MeshTracer::from_scene(scene);
    timings.bvh_s = clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    let labels = label_voxels(&grid, &meshes);
    let is_void: Vec<bool> = scene.media.iter().map(|m| m.is_void).collect();
    let exterior = exterior_voxels(&grid, &labels, &is_void);
    timings.labels_s = clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    let surface = build_surface(scene, &grid, &labels, &exterior, &meshes);
    timings.surface_s = clock.elapsed().as_secs_f64();
    Ok(Prepass {
        grid,
        labels,
        surface,
        meshes,
        timings,
    })
}

/// Bakes `scene` (already validated by [`Scene::validate`]) on [`Scene::grid`]: `options.res`
/// voxels along the longest axis of all its media together. The separate objects of a scene
/// ([`Scene::translucent_objects`]) each get their full resolution only when baked one by one.
/// A scene of opaque surfaces only is refused ([`Scene::nothing_to_bake`] says why).
pub fn bake(scene: &Scene, options: &BakeOptions) -> Result<Bake> {
    if let Some(why) = scene.nothing_to_bake() {
        return Err(BakeError::InvalidOptions(why));
    }
    let pre = prepass(scene, options.res)?;
    let s = pre.surface.voxels.len();
    if s == 0 {
        return Err(BakeError::InvalidOptions(
            "the scene has no exterior surface at this resolution (is every medium void or inside \
             another?)"
                .into(),
        ));
    }
    let channels = scene.channel_count();
    let channel_of_medium = scene.channels();
    let clock = Instant::now();
    let lut = match options.lut {
        LutMode::Full => {
            let bytes = lut_bytes(s, channels, options.format);
            if bytes > options.max_lut_bytes || pair_count(s) > u32::MAX as usize {
                return Err(too_large(scene, options, s, bytes));
            }
            None
        }
        // No pairs: the renderer traces the ones the light needs, as 16-bit entries of the
        // step a full U16 LUT of this grid would use.
        LutMode::Light => Some(Lut {
            surface_count: s,
            channels,
            scale: LutFormat::U16.scale_for(pre.grid.diagonal()) as f32,
            data: LutData::Light,
        }),
    };
    let inputs = LutInputs {
        grid: &pre.grid,
        labels: &pre.labels,
        channel_of_medium: &channel_of_medium,
        meshes: &pre.meshes,
        surface_voxels: &pre.surface.voxels,
        points: &pre.surface.points,
        normals: &pre.surface.normals,
        point_media: &pre.surface.media,
    };
    let lut = lut.unwrap_or_else(|| compute_lut(&inputs, options));
    let mut timings = pre.timings;
    timings.lut_s = clock.elapsed().as_secs_f64();

    let media = scene
        .media
        .iter()
        .zip(&channel_of_medium)
        .map(|(m, c)| MediumInfo {
            name: m.name.clone(),
            sigma_t: m.sigma_t,
            ior: m.ior,
            roughness: m.roughness,
            scatter: m.scatter,
            channel: *c,
        })
        .collect();
    let mesh = baked_mesh(scene, &pre.surface);
    Ok(Bake {
        grid: pre.grid,
        media,
        labels: pre.labels,
        surface_voxels: pre.surface.voxels,
        surface_points: pre
            .surface
            .points
            .iter()
            .map(|p| p.as_vec3().to_array())
            .collect(),
        surface_normals: pre
            .surface
            .normals
            .iter()
            .map(|n| n.as_vec3().to_array())
            .collect(),
        surface_medium: pre.surface.media.clone(),
        lut,
        mesh,
        method: match options.lut {
            LutMode::Full => options.method,
            LutMode::Light => LutMethod::Exact,
        },
        res: options.res,
        timings,
    })
}

fn baked_mesh(scene: &Scene, surface: &Surface) -> BakedMesh {
    let mut out = BakedMesh::default();
    for (m, (medium, exterior)) in scene
        .media
        .iter()
        .zip(&surface.triangle_exterior)
        .enumerate()
    {
        let base = out.positions.len() as u32;
        out.positions
            .extend(medium.mesh.positions.iter().map(|p| p.as_vec3().to_array()));
        out.normals
            .extend(medium.mesh.normals.iter().map(|n| n.to_array()));
        out.triangles
            .extend(medium.mesh.triangles.iter().map(|t| t.map(|i| i + base)));
        out.triangle_medium
            .extend(std::iter::repeat_n(m as u32, medium.mesh.triangles.len()));
        out.triangle_exterior
            .extend(exterior.iter().map(|e| e.is_some() as u8));
    }
    out
}

/// The over-budget error, naming the largest resolution that fits.
fn too_large(scene: &Scene, options: &BakeOptions, s: usize, bytes: u64) -> BakeError {
    let channels = scene.channel_count();
    let fits = |res: u32| -> Option<bool> {
        let pre = prepass(scene, res).ok()?;
        let s = pre.surface.voxels.len();
        Some(
            lut_bytes(s, channels, options.format) <= options.max_lut_bytes
                && pair_count(s) <= u32::MAX as usize,
        )
    };
    // LUT bytes grow about as res^4: start from that estimate and walk down.
    let ratio = options.max_lut_bytes as f64 / bytes as f64;
    let mut res = ((options.res as f64 * ratio.powf(0.25)).floor() as u32).min(options.res - 1);
    let mut suggestion = None;
    while res >= MIN_RES {
        if fits(res) == Some(true) {
            suggestion = Some(res);
            break;
        }
        res = (res as f64 * 0.95) as u32;
    }
    BakeError::LutTooLarge {
        res: options.res,
        surface_voxels: s,
        pairs: pair_count(s),
        channels,
        entry_bytes: options.format.bytes(),
        lut_bytes: bytes,
        budget_bytes: options.max_lut_bytes,
        fits_res: suggestion,
    }
}

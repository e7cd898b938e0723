//! `vnm`'s smooth LUT lookup against the paper's nearest one, on the CPU (the GPU matches these
//! functions: gpu_twins.rs): continuous in x_out and closer to the exact path through the
//! meshes, and never blending a row from the other side of a wall thinner than a voxel.

use crate::common;

use glam::{DVec3, Vec3};
use vnm_bake::{scenes, shapes, Medium, Mesh, Scene};
use vnm_render::cpu::{LutLookup, PATH_END_INSET_VOXELS};
use vnm_render::{FrameParams, Lookup, RenderSettings, SENTINEL};

/// Surface id of the voxel holding `p`.
fn surface_id_at(bake: &vnm_bake::Bake, ids: &[u32], p: DVec3) -> Option<u32> {
    let v = bake.grid.voxel_of(p)?;
    Some(ids[bake.grid.linear(v)]).filter(|id| *id != SENTINEL)
}

/// Light through the cube's cavity: x_in fixed on the back face, x_out swept across the front
/// face in steps of 1/32 voxel. Against the exact tau of the actual path (the meshes, ends moved
/// inside as the bake's are), the smooth lookup must be closer than the nearest one and free of
/// its voxel-sized jumps.
#[test]
fn smooth_lookup_is_continuous_and_follows_the_exact_path() {
    let bake = common::bake(scenes::cube_cavity(true), 16);
    let media = FrameParams::new(&bake, &RenderSettings::new(&bake))
        .expect("params")
        .media;
    let ids = bake.voxel_surface_ids();
    let lookup = LutLookup::new(&bake);
    let tracer = vnm_bake::MeshTracer::from_bake(&bake).expect("tracer");
    let channel_of_medium = bake.channel_of_medium();
    let exact = vnm_bake::ExactTracer::new(&tracer, &channel_of_medium);
    let mut scratch = Default::default();
    let mut lengths = vec![0.0; bake.lut.channels];
    let inset = bake.grid.voxel_size * PATH_END_INSET_VOXELS;
    let sigma = media.channel_sigma_t[0].truncate().as_dvec3();
    let jelly = media.medium[0].sigma_t;

    let x_in = DVec3::new(0.02, 0.03, -0.5);
    let s_in = surface_id_at(&bake, &ids, x_in).expect("x_in on a surface voxel");
    let n_out = Vec3::Z;
    let step = bake.grid.voxel_size / 32.0;
    let samples = (0.9 / step) as usize;
    let mut taus = Vec::new();
    for k in 0..=samples {
        let x_out = DVec3::new(-0.45 + k as f64 * step, 0.03, 0.5);
        let Some(s_out) = surface_id_at(&bake, &ids, x_out) else {
            continue;
        };
        lengths.fill(0.0);
        exact.lengths(
            x_in + DVec3::Z * inset,
            x_out - DVec3::Z * inset,
            &mut lengths,
            &mut scratch,
        );
        let truth = (sigma * lengths[0]).x;
        let tau = |l: Lookup| {
            let stencil = lookup.stencil(l, x_out.as_vec3(), n_out, s_out);
            let t = lookup.tau(
                &media,
                &stencil,
                s_in,
                (x_in.as_vec3(), x_out.as_vec3()),
                jelly,
            );
            t.x as f64
        };
        taus.push((truth, tau(Lookup::Nearest), tau(Lookup::Smooth)));
    }
    assert!(taus.len() > samples * 9 / 10, "{} samples", taus.len());
    let rms = |f: fn(&(f64, f64, f64)) -> f64| {
        (taus.iter().map(|t| (f(t) - t.0).powi(2)).sum::<f64>() / taus.len() as f64).sqrt()
    };
    let max_step = |f: fn(&(f64, f64, f64)) -> f64| {
        taus.windows(2)
            .map(|w| (f(&w[1]) - f(&w[0])).abs())
            .fold(0.0, f64::max)
    };
    let (rms_nearest, rms_smooth) = (rms(|t| t.1), rms(|t| t.2));
    let (jump_truth, jump_nearest, jump_smooth) =
        (max_step(|t| t.0), max_step(|t| t.1), max_step(|t| t.2));
    eprintln!(
        "{} samples: rms tau error nearest {rms_nearest:.4}, smooth {rms_smooth:.4}; largest step \
         truth {jump_truth:.4}, nearest {jump_nearest:.4}, smooth {jump_smooth:.4}",
        taus.len()
    );
    // Closer to the actual path: at least a third less RMS error.
    assert!(
        rms_smooth < 0.67 * rms_nearest,
        "rms smooth {rms_smooth} nearest {rms_nearest}"
    );
    // Continuous: no step over 1/32 voxel larger than 4x the truth's own (the truth's tau
    // changes steeply at the cavity's silhouette), while the nearest lookup jumps at voxel
    // boundaries by several times that.
    assert!(
        jump_smooth < 4.0 * jump_truth,
        "smooth step {jump_smooth} truth {jump_truth}"
    );
    assert!(
        jump_nearest > 4.0 * jump_smooth,
        "nearest {jump_nearest} smooth {jump_smooth}: the sweep does not show the staircase"
    );
}

/// A cup: a unit glass box holding a void open at the top, its walls `wall` thick.
fn thin_walled_cup(wall: f64) -> Scene {
    let inner: Mesh = {
        let mut m = shapes::cube(DVec3::ZERO, 1.0);
        let (bottom, top) = (-0.5 + wall, 0.75);
        for p in &mut m.positions {
            *p = DVec3::new(
                p.x * (1.0 - 2.0 * wall),
                (bottom + top) / 2.0 + p.y * (top - bottom),
                p.z * (1.0 - 2.0 * wall),
            );
        }
        m
    };
    let medium = |name: &str, mesh, sigma_t, is_void| Medium {
        name: String::from(name),
        mesh,
        sigma_t,
        ior: if is_void { 1.0 } else { 1.5 },
        roughness: vnm_bake::DEFAULT_ROUGHNESS,
        scatter: vnm_bake::DEFAULT_SCATTER,
        is_void,
    };
    Scene {
        name: "thin-walled cup".into(),
        media: vec![
            medium("glass", shapes::cube(DVec3::ZERO, 1.0), [2.0; 3], false),
            medium("inside", inner, [0.0; 3], true),
        ],
        warnings: vec![],
        opaque: Vec::new(),
        lights: Vec::new(),
        cameras: Vec::new(),
    }
}

/// On the outer face of a wall thinner than a voxel, every row the smooth lookup blends belongs
/// to an endpoint on that outer sheet: none from the inner sheet, although the dual-grid cells
/// around the points hold such endpoints (the filter has something to do).
#[test]
fn smooth_lookup_does_not_blend_across_a_thin_wall() {
    let res = 16;
    // Voxel size of the cup's grid: its bounds are 1.25 along y (the void's top pokes out), with
    // 0.75 voxel of padding on each side.
    let voxel = 1.25 / (res as f64 - 1.5);
    let wall = 0.58 * voxel;
    let bake = common::bake(thin_walled_cup(wall), res);
    assert!((bake.grid.voxel_size - voxel).abs() < 1e-6 * voxel);
    let ids = bake.voxel_surface_ids();
    let lookup = LutLookup::new(&bake);
    let (mut points, mut cells_with_inner, mut fallbacks) = (0, 0, 0);
    // The four side walls and the bottom: their sheets sit at different depths within their
    // voxels, and on the bottom the inner sheet falls in the voxel below the outer sheet's.
    for n in [DVec3::X, -DVec3::X, DVec3::Z, -DVec3::Z, -DVec3::Y] {
        let depth = |p: Vec3| p.as_dvec3().dot(n);
        let on_outer = |p: Vec3| (depth(p) - 0.5).abs() < 1e-3 * voxel;
        let on_inner = |p: Vec3| (depth(p) - (0.5 - wall)).abs() < 1e-3 * voxel;
        let (u, v) = if n.y != 0.0 {
            (DVec3::X, DVec3::Z)
        } else {
            (n.cross(DVec3::Y), DVec3::Y)
        };
        for iu in 0..24 {
            for iv in 0..24 {
                let x = n * 0.5
                    + u * (-0.4 + 0.8 * iu as f64 / 23.0)
                    + v * (-0.4 + 0.8 * iv as f64 / 23.0);
                let Some(s_out) = surface_id_at(&bake, &ids, x) else {
                    continue;
                };
                points += 1;
                // The eight dual-cell voxels the stencil starts from.
                let base = (bake.grid.to_grid(x) - DVec3::splat(0.5)).floor();
                let inner_in_cell = (0..8).any(|c| {
                    let corner = DVec3::new((c & 1) as f64, ((c >> 1) & 1) as f64, (c >> 2) as f64);
                    let g = base + corner;
                    let id = ids[bake.grid.linear([g.x as u32, g.y as u32, g.z as u32])];
                    id != SENTINEL && on_inner(Vec3::from(bake.surface_points[id as usize]))
                });
                cells_with_inner += inner_in_cell as usize;
                let stencil = lookup.stencil(Lookup::Smooth, x.as_vec3(), n.as_vec3(), s_out);
                let sum: f32 = stencil.entries().map(|e| e.2).sum();
                assert!((sum - 1.0).abs() < 1e-5, "weights sum to {sum}");
                // With nothing on the sheet, s_out's own row alone (the nearest lookup).
                let fallback = stencil.count == 1 && stencil.ids[0] == s_out;
                fallbacks += (fallback && !on_outer(stencil.points[0])) as usize;
                for (id, p, w) in stencil.entries() {
                    assert!(
                        on_outer(p) || fallback,
                        "at {x}: entry {id} (weight {w}) lies at {p}, not on the outer sheet"
                    );
                }
            }
        }
    }
    eprintln!(
        "{points} points on the outer sheet, {cells_with_inner} with an inner-sheet endpoint in \
         their dual cell, {fallbacks} left with their own inner-sheet row"
    );
    assert!(points > 400, "{points} points");
    assert!(
        cells_with_inner * 10 > points,
        "only {cells_with_inner} of {points} cells hold an inner-sheet endpoint"
    );
    assert!(fallbacks * 20 < points, "{fallbacks} of {points} fall back");
}

/// The smooth stencil's first-order correction (`correct_stencil` in shaders/gather.wgsl): its
/// weights still sum to 1 and a linear function of the endpoints along the surface blends to
/// its value at x_out: `sum_j w_j (p_j - x_out) . u = 0` for u in x_out's tangent plane. Points
/// from rays through the surface. On the faceted sphere (res 16) trilinear weights alone leave
/// the weighted endpoint 0.125 voxel from x_out along the surface at p95 and 0.23 at most (the
/// endpoints are not the voxel centres); corrected: within 0.02 voxel at p95 and 0.05 at most
/// (measured 0.008 and 0.022: the ridge of 0.01 voxel² keeps a little of the offset). On the
/// cube's flat faces, away from the edges (where the rows across belong to the other face),
/// within 0.001 voxel (there the endpoints are the voxel centres' projections, so trilinear
/// weights are already exact: the correction must not spoil that).
#[test]
fn smooth_stencil_blends_linear_variation_exactly() {
    for (name, scene) in [
        ("cube", scenes::cube_cavity(true)),
        ("spheres", scenes::nested_spheres()),
    ] {
        let bake = common::bake(scene, 16);
        let ids = bake.voxel_surface_ids();
        let lookup = LutLookup::new(&bake);
        let tracer = vnm_bake::MeshTracer::from_bake(&bake).expect("tracer");
        let voxel = bake.grid.voxel_size;
        let mut offsets = Vec::new();
        let count = 2000;
        for k in 0..count {
            // Fibonacci directions; rays from outside towards the centre, slightly off it.
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / count as f64;
            let a = k as f64 * 2.399_963_229_728_653;
            let r = (1.0 - z * z).sqrt();
            let dir = -DVec3::new(r * a.cos(), z, r * a.sin());
            let origin = -dir * 3.0 + DVec3::new(0.013, -0.021, 0.017);
            let Some(hit) = tracer.first_hit(origin, dir) else {
                continue;
            };
            let n = if hit.normal.dot(dir) > 0.0 {
                -hit.normal
            } else {
                hit.normal
            };
            let Some(s_out) = surface_id_at(&bake, &ids, hit.point) else {
                continue;
            };
            let x = hit.point.as_vec3();
            // Away from the cube's edges (within 1.5 voxels of one, the rows across the edge
            // belong to the other face: no endpoint on this side to extrapolate from).
            let near_edge = name == "cube"
                && hit
                    .point
                    .to_array()
                    .iter()
                    .filter(|c| c.abs() > 0.5 - 1.5 * voxel)
                    .count()
                    > 1;
            if near_edge {
                continue;
            }
            let stencil = lookup.stencil(Lookup::Smooth, x, n.as_vec3(), s_out);
            let sum: f32 = stencil.entries().map(|e| e.2).sum();
            assert!(
                (sum - 1.0).abs() < 1e-4,
                "{name} at {x}: weights sum to {sum}"
            );
            if stencil.count < 2 {
                continue;
            }
            let mean: Vec3 = stencil.entries().map(|(_, p, w)| w * p).sum();
            let d = (mean - x).as_dvec3();
            let tangential = (d - n * d.dot(n)).length() / voxel;
            offsets.push(tangential);
        }
        offsets.sort_by(f64::total_cmp);
        let p95 = offsets[offsets.len() * 95 / 100];
        let max = offsets[offsets.len() - 1];
        eprintln!(
            "{name}: {} stencils, tangential offset of the weighted endpoint p50 {:.4}, p95 \
             {p95:.4}, max {max:.4} voxel",
            offsets.len(),
            offsets[offsets.len() / 2]
        );
        assert!(
            offsets.len() > count / 2,
            "{name}: {} stencils",
            offsets.len()
        );
        let (p95_limit, max_limit) = if name == "cube" {
            (1e-3, 1e-3)
        } else {
            (0.02, 0.05)
        };
        assert!(p95 < p95_limit, "{name}: p95 tangential offset {p95} voxel");
        assert!(
            max < max_limit,
            "{name}: largest tangential offset {max} voxel"
        );
    }
}

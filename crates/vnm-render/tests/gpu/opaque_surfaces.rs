//! Opaque surfaces around a translucent object on the headless adapter: a slab's coloured shadow
//! on an opaque floor against its analytic value, the ground pass on opaque surfaces against
//! its CPU twin, an opaque sheet taking the light from the part of the slab it shadows (against
//! the reference), an opaque sheet in front of the slab hiding it, a frame without opaque
//! surfaces unchanged by having had them, and a textured floor against the reference.

use crate::common;

use glam::{DVec3, Vec3};
use vnm_bake::{Mesh, OpaqueMaterial, OpaqueSurface};
use vnm_render::model::turn::{yaw, Turn, NO_TURN};
use vnm_render::{cpu, EnvMap, PrefilteredEnv};

const SIZE: u32 = 96;
/// Slab thickness and extinction.
const THICKNESS: f64 = 0.25;
const SIGMA_T: [f32; 3] = [1.0, 2.0, 4.0];
/// The slab's underside lies this high above the floor (y = 0).
const LIFT: f64 = 1.5;

/// A slab 2 x 0.25 x 2, its underside `LIFT` above the origin.
fn slab() -> std::sync::Arc<vnm_bake::Bake> {
    slab_at(DVec3::ZERO)
}

/// A horizontal square `[x0, x1] x [z0, z1]` at height `y`, facing up, of `material`.
fn sheet(
    name: &str,
    y: f64,
    (x0, x1): (f64, f64),
    (z0, z1): (f64, f64),
    material: OpaqueMaterial,
) -> OpaqueSurface {
    let p = |x, z| DVec3::new(x, y, z);
    OpaqueSurface {
        name: name.into(),
        mesh: Mesh {
            positions: vec![p(x0, z0), p(x1, z0), p(x1, z1), p(x0, z1)],
            normals: vec![Vec3::Y; 4],
            triangles: vec![[0, 2, 1], [0, 3, 2]],
        },
        material,
        texture: None,
    }
}

const CLAY: OpaqueMaterial = OpaqueMaterial {
    base_color: [0.7, 0.6, 0.5],
    metallic: 0.0,
    roughness: 0.8,
};

fn floor() -> OpaqueSurface {
    sheet("floor", 0.0, (-6.0, 6.0), (-6.0, 6.0), CLAY)
}

/// The floor and a metal step on it, beside the slab.
fn floor_and_step() -> [OpaqueSurface; 2] {
    let metal = OpaqueMaterial {
        base_color: [0.9, 0.7, 0.3],
        metallic: 1.0,
        roughness: 0.3,
    };
    [floor(), sheet("step", 0.3, (-1.0, 3.0), (1.5, 3.0), metal)]
}

/// Light from behind (-z) at 45°, camera in front and above: the slab's shadow falls on the
/// floor towards the camera, in view beside the slab.
fn settings(bake: &vnm_bake::Bake) -> vnm_render::RenderSettings {
    let mut s = common::settings(bake, SIZE, 256);
    s.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(180.0, 45.0));
    s.camera_dir = vnm_render::direction_from_az_el(0.0, 50.0);
    s.zoom = 0.45;
    s.shadow_map = 512;
    s
}

#[test]
fn a_slabs_shadow_on_an_opaque_floor_is_its_analytic_transmittance() {
    let bake = slab();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    r.set_opaque(&[floor()]).expect("opaque");
    let s = settings(&bake);
    let frame = common::render(&mut r, &s);
    let l = s.light.towards(glam::Vec3::ZERO);
    // The light crosses the slab at 45°: T = Ft(1.5, cos 45°)^2 exp(-sigma_t d / sin 45°).
    let cos = l.y;
    let ft = vnm_render::model::optics::fresnel_transmittance(1.5, cos);
    let chord = THICKNESS as f32 / cos;
    let expected_t = Vec3::from(SIGMA_T).map(|c| ft * ft * (-c * chord).exp());
    let material = frame.opaque_materials[0];
    let (w, h) = (frame.width, frame.height);
    let (mut inside, mut outside) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let pos = frame.camera_position[i];
            if pos[3] > -0.5 {
                continue;
            }
            let p = Vec3::from_slice(&pos[..3]);
            assert!(p.y.abs() < 1e-3, "an opaque pixel off the floor: {p}");
            // Where the light ray from the floor point crosses the slab's mid-plane.
            let q = p + l * ((LIFT as f32 + 0.5 * THICKNESS as f32) / l.y);
            let n = Vec3::from_slice(&frame.camera_normal[i][..3]);
            let v = frame.params.frame.camera_position - p;
            let lit = vnm_render::model::specular::opaque_reflectance(n, v, l, &material)
                * Vec3::from(s.irradiance);
            let g = Vec3::from_slice(&frame.ground[i][..3]);
            // Two voxels (0.25) from the slab's edges on either side.
            if q.x.abs().max(q.z.abs()) < 0.75 {
                let want = lit * expected_t;
                let err = ((g - want).abs() / want).max_element();
                assert!(
                    err < 0.01,
                    "under the slab at {p}: {g} vs {want} ({err:.4})"
                );
                inside += 1;
            } else if q.x.abs().max(q.z.abs()) > 1.25 {
                let err = ((g - lit).abs() / lit).max_element();
                assert!(err < 1e-3, "in the open at {p}: {g} vs {lit}");
                outside += 1;
            }
        }
    }
    eprintln!("shadow: {inside} px under the slab, {outside} px in the open; T = {expected_t}");
    assert!(inside > 100 && outside > 100, "{inside} / {outside}");
}

#[test]
fn the_ground_pass_on_opaque_surfaces_matches_its_twin() {
    let bake = slab();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let env = PrefilteredEnv::new(&EnvMap::studio());
    r.set_environment(&env);
    // A floor, a metal step on it and the ground plane (just under the slab, so it hides the
    // floor near the slab and fades out over it further away).
    r.set_opaque(&floor_and_step()).expect("opaque");
    let mut s = settings(&bake);
    s.environment = true;
    s.background = true;
    s.ground = true;
    let frame = common::render(&mut r, &s);
    let twin = cpu::ground_twin(&bake, &frame, None, env.diffuse(Vec3::Y));
    let (mut worst, mut opaque, mut faded) = (0.0f32, 0, 0);
    for (i, (g, t)) in frame.ground.iter().zip(&twin).enumerate() {
        for c in 0..4 {
            worst = worst.max((g[c] - t[c]).abs() / t[c].abs().max(1e-3));
        }
        if frame.camera_position[i][3] < -0.5 {
            opaque += 1;
            faded += (t[3] == 1.0 && frame.ground_shadow[i][3] == 1.0) as usize;
        }
    }
    eprintln!("ground vs twin: {opaque} opaque px, max rel err {worst:.2e}");
    assert!(opaque > 1000 && faded > 0, "{opaque} {faded}");
    assert!(worst < 1e-3, "max rel err {worst}");
    // The environment's reflection on them: the metal step reflects the studio, the clay floor
    // a little; the twin samples the same prefiltered maps (f16 on the GPU, bilinear).
    let env_twin = cpu::environment_twin(&frame, &env);
    let (mut sum, mut count, mut env_worst, mut metal) = (0.0f32, 0, 0.0f32, 0.0f32);
    for (i, (g, t)) in frame.environment.iter().zip(&env_twin).enumerate() {
        if frame.camera_position[i][3] >= -0.5 {
            continue;
        }
        assert_eq!(
            g[3], 1.0,
            "an opaque pixel's environment term is a surface term"
        );
        let err = (0..3)
            .map(|c| (g[c] - t[c]).abs() / t[c].abs().max(1e-3))
            .fold(0.0f32, f32::max);
        sum += err;
        count += 1;
        env_worst = env_worst.max(err);
        if frame.camera_position[i][3] < -1.5 {
            metal = metal.max(g[0]);
        }
    }
    let mean = sum / count as f32;
    eprintln!("environment on opaque surfaces vs twin: mean {mean:.2e}, max {env_worst:.2e}");
    assert!(
        mean < 2e-3 && env_worst < 1e-2,
        "mean {mean}, max {env_worst}"
    );
    assert!(metal > 0.1, "the metal reflects the environment: {metal}");
    // What the image shows there: the ground pass's shading plus the reflection.
    let shown = frame.background().expect("opaque surfaces are shown");
    for (i, b) in shown.iter().enumerate() {
        if frame.camera_position[i][3] < -0.5 {
            let want = [0, 1, 2].map(|c| frame.ground[i][c] + frame.environment[i][c]);
            assert_eq!(&b[..3], &want[..], "pixel {i}");
        }
    }
}

#[test]
fn an_opaque_sheet_takes_the_light_from_the_slab_it_shadows() {
    let bake = slab();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    // A sheet over the slab's x < 0 half, between it and the light.
    let above = sheet("shade", LIFT + 0.8, (-3.0, 0.0), (-4.0, 2.0), CLAY);
    r.set_opaque(std::slice::from_ref(&above)).expect("opaque");
    let mut s = settings(&bake);
    s.camera_dir = vnm_render::direction_from_az_el(0.0, 20.0);
    s.zoom = 1.0;
    s.reflect = false;
    let frame = common::render(&mut r, &s);
    let (reference, _) = cpu::reference_with_opaque(&bake, &[above], &s, 64).expect("reference");
    let reference = reference.radiance_rgba();
    let (w, h) = (frame.width, frame.height);
    let (mut dark, mut lit) = (Vec::new(), Vec::new());
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            if frame.radiance[i][3] < 0.5 || reference[i][3] < 0.5 {
                continue;
            }
            let px = frame.camera_position[i][0];
            let (g, r) = (frame.radiance[i][0], reference[i][0]);
            // Two voxels from the shadow's edge (the sheet's edge projects to x = 0 along the
            // light, which runs in y and z only).
            if px < -0.25 {
                dark.push((g, r));
            } else if px > 0.25 {
                lit.push((g, r));
            }
        }
    }
    let peak = lit.iter().map(|(g, _)| *g).fold(0.0f32, f32::max);
    let worst_dark = dark.iter().map(|(g, r)| g.max(*r)).fold(0.0f32, f32::max);
    eprintln!(
        "{} dark px (at most {worst_dark:.2e}), {} lit px (peak {peak:.3})",
        dark.len(),
        lit.len()
    );
    assert!(dark.len() > 200 && lit.len() > 200);
    assert!(peak > 0.05, "the lit half is lit: {peak}");
    assert!(
        worst_dark <= 1e-6 * peak,
        "the shaded half gets no light: {worst_dark}"
    );
    // The lit half as the reference has it (the 21-tap kernel against its converged integral).
    let (mut diff, mut norm) = (0.0f64, 0.0f64);
    for (g, r) in &lit {
        diff += (*g as f64 - *r as f64).powi(2);
        norm += (*r as f64).powi(2);
    }
    let rel = (diff / norm).sqrt();
    eprintln!("lit half against the reference: rel RMS {rel:.4}");
    assert!(rel < 0.05, "rel RMS {rel}");
    // The highlight on the slab is shadowed by the sheet too: the reflect pass against its twin,
    // nothing on the shaded half, something on the lit half.
    s.reflect = true;
    let frame = common::render(&mut r, &s);
    let twin = cpu::reflect_twin(&frame);
    let (mut shaded_max, mut lit_max) = (0.0f32, 0.0f32);
    for (i, (g, t)) in frame.reflect.iter().zip(&twin).enumerate() {
        for c in 0..3 {
            assert!(
                (g[c] - t[c]).abs() <= 1e-3 * t[c].abs().max(1e-3),
                "px {i}: {g:?} vs {t:?}"
            );
        }
        if frame.camera_position[i][3] > 0.5 {
            let x = frame.camera_position[i][0];
            if x < -0.25 {
                shaded_max = shaded_max.max(g[0]);
            } else if x > 0.25 {
                lit_max = lit_max.max(g[0]);
            }
        }
    }
    eprintln!("highlight: shaded half max {shaded_max}, lit half max {lit_max}");
    assert!(shaded_max == 0.0 && lit_max > 0.0, "{shaded_max} {lit_max}");
}

#[test]
fn an_opaque_sheet_in_front_hides_the_slab_and_removing_it_restores_the_frame() {
    let bake = slab();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let mut s = settings(&bake);
    s.camera_dir = vnm_render::direction_from_az_el(0.0, 20.0);
    s.zoom = 1.0;
    let before = common::render(&mut r, &s);
    let covered = |f: &vnm_render::FrameData| f.radiance.iter().filter(|p| p[3] > 0.5).count();
    // A vertical sheet between the camera and the slab's right half (x > 0), facing +z.
    let wall = OpaqueSurface {
        name: "wall".into(),
        mesh: Mesh {
            positions: [[0.0, -1.0], [4.0, -1.0], [4.0, 4.0], [0.0, 4.0]]
                .map(|[x, y]| DVec3::new(x, y, 2.0))
                .to_vec(),
            normals: vec![Vec3::Z; 4],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        },
        material: CLAY,
        texture: None,
    };
    r.set_opaque(std::slice::from_ref(&wall)).expect("opaque");
    let hidden = common::render(&mut r, &s);
    let (reference, _) = cpu::reference_with_opaque(&bake, &[wall], &s, 4).expect("reference");
    let mut disagree = 0;
    for (i, p) in hidden.radiance.iter().enumerate() {
        let on_wall = hidden.camera_position[i][3] < -0.5;
        if on_wall {
            assert!(p[3] < 0.5, "the slab shows through the wall at {i}");
            assert_eq!(hidden.background().unwrap()[i][3], 1.0, "the wall is drawn");
        }
        disagree += ((p[3] > 0.5) != (reference.pixels[i].mask > 0.5)) as usize;
    }
    let (n_before, n_hidden) = (covered(&before), covered(&hidden));
    eprintln!("slab pixels: {n_before} before, {n_hidden} behind the wall, {disagree} differ from the reference");
    assert!(n_hidden < n_before * 3 / 4 && n_hidden > n_before / 4);
    // Only silhouette pixels may differ (the raster against the ray cast).
    assert!(disagree * 50 < n_hidden, "{disagree} pixels disagree");
    r.set_opaque(&[]).expect("none");
    let after = common::render(&mut r, &s);
    assert_eq!(after.shaded(), before.shaded(), "bit for bit");
    assert_eq!(after.background(), before.background());
}

/// The slab of [`slab`] baked `by` away.
fn slab_at(by: DVec3) -> std::sync::Arc<vnm_bake::Bake> {
    let mesh = vnm_bake::shapes::cuboid(
        DVec3::new(-1.0, LIFT, -1.0) + by,
        DVec3::new(1.0, LIFT + THICKNESS, 1.0) + by,
        1,
    );
    let scene = vnm_bake::Scene {
        name: "slab".into(),
        media: vec![vnm_bake::Medium {
            name: "slab".into(),
            mesh,
            sigma_t: SIGMA_T,
            ior: 1.5,
            roughness: 0.5,
            scatter: vnm_bake::DEFAULT_SCATTER,
            is_void: false,
        }],
        ..Default::default()
    };
    common::bake(scene, 16)
}

#[test]
fn moving_an_object_gives_the_pixels_of_baking_it_in_place() {
    let by = DVec3::new(0.5, 0.25, -0.75);
    let (here, there) = (slab(), slab_at(by));
    let (Some(mut moved), Some(mut baked)) = (common::renderer(&here), common::renderer(&there))
    else {
        return;
    };
    let step = sheet("step", 0.3, (-1.0, 3.0), (1.5, 3.0), CLAY);
    moved.set_opaque(&[floor(), step.clone()]).expect("opaque");
    baked.set_opaque(&[floor(), step]).expect("opaque");
    let mut s = settings(&here);
    s.object_offset = by.as_vec3();
    let a = common::render(&mut moved, &s);
    let b = common::render(&mut baked, &settings(&there));
    // The object's radiance and what surrounds it: the same view of the same scene, up to the
    // rounding of positions a translation changes (and so of voxel boundaries).
    let (mean, p99, n) = common::relative_error(&a.shaded(), &b.shaded());
    let (bg_a, bg_b) = (a.background().unwrap(), b.background().unwrap());
    let (bg_mean, bg_p99, bg_n) = common::relative_error(&bg_a, &bg_b);
    eprintln!("moved vs baked in place: object {n} px mean {mean:.2e} p99 {p99:.2e}; around it {bg_n} px mean {bg_mean:.2e} p99 {bg_p99:.2e}");
    assert!(n > 500 && bg_n > 2000, "{n} {bg_n}");
    // (Measured: 6e-7 and 1e-5 on the object, 6e-8 and 1e-6 around it.)
    assert!(mean < 1e-4 && p99 < 1e-3, "object: mean {mean} p99 {p99}");
    assert!(
        bg_mean < 1e-4 && bg_p99 < 1e-3,
        "around: mean {bg_mean} p99 {bg_p99}"
    );
    // Moving an opaque surface is moving its vertices: the step moved by d equals the step
    // built there, bit for bit.
    let d = glam::Vec3::new(-0.5, 0.0, 0.25);
    let mut s = settings(&here);
    s.opaque_offsets = vec![glam::Vec3::ZERO, d];
    let offset = common::render(&mut moved, &s);
    let shifted = sheet("step", 0.3, (-1.5, 2.5), (1.75, 3.25), CLAY);
    moved.set_opaque(&[floor(), shifted]).expect("opaque");
    let built = common::render(&mut moved, &settings(&here));
    assert_eq!(offset.background(), built.background());
    assert_eq!(offset.shaded(), built.shaded());
}

/// A slab with a small cube on one end (asymmetric under a turn), each its own medium, turned by
/// `by` about `pivot` (as the scene TOML's `rotate` turns a mesh at import).
fn slab_and_cube(by: Turn, pivot: DVec3) -> vnm_bake::Scene {
    let rotation = vnm_render::model::turn::turn_matrix(by);
    let turn = |mut mesh: Mesh| {
        for p in &mut mesh.positions {
            *p = rotation * (*p - pivot) + pivot;
        }
        mesh
    };
    let medium = |name: &str, mesh: Mesh, sigma_t: [f32; 3]| vnm_bake::Medium {
        name: name.into(),
        mesh: turn(mesh),
        sigma_t,
        ior: 1.5,
        roughness: 0.4,
        scatter: vnm_bake::DEFAULT_SCATTER,
        is_void: false,
    };
    vnm_bake::Scene {
        name: "slab and cube".into(),
        media: vec![
            medium(
                "slab",
                vnm_bake::shapes::cuboid(
                    DVec3::new(-1.0, 1.5, -0.5),
                    DVec3::new(1.0, 1.75, 0.5),
                    1,
                ),
                SIGMA_T,
            ),
            medium(
                "cube",
                vnm_bake::shapes::cuboid(
                    DVec3::new(0.4, 1.75, -0.3),
                    DVec3::new(1.0, 2.35, 0.3),
                    1,
                ),
                [6.0, 3.0, 1.0],
            ),
        ],
        ..Default::default()
    }
}

#[test]
fn turning_an_object_gives_the_pixels_of_baking_it_turned() {
    // About the vertical: a quarter turn maps the grid onto itself, so the pixels are the
    // same to rounding (measured 3.5e-6 and 5.4e-5 on the object, 5.6e-8 and 1.8e-7 around
    // it; the light camera's up differs, so the taps do). Off the vertical the environment,
    // the camera's up and the floor turn into the object's frame, and the grid turns off its
    // axes: the bake turned voxelizes the slab otherwise, a difference that falls with the
    // voxel (3.9 % mean on the object at res 20, 2.2 % at res 40); around it 7.9e-4 mean.
    let cases: [(Turn, [f64; 4]); 2] = [
        (yaw(90.0), [1e-3, 1e-2, 1e-4, 1e-3]),
        ([35.0, 20.0, -25.0], [8e-2, 0.5, 3e-3, 5e-2]),
    ];
    for (by, bounds) in cases {
        turned_against_baked(by, bounds);
    }
}

/// The slab and cube turned by `by` without a re-bake against them baked turned: the mean and
/// 99th-percentile relative differences on the object and around it within `bounds`.
fn turned_against_baked(by: Turn, [mean_on, p99_on, mean_around, p99_around]: [f64; 4]) {
    let here = common::bake(slab_and_cube(NO_TURN, DVec3::ZERO), 20);
    let pivot = vnm_render::model::view::bounding_sphere(&here.mesh.positions).0;
    let there = common::bake(slab_and_cube(by, pivot.as_dvec3()), 20);
    let (Some(mut turned), Some(mut baked)) = (common::renderer(&here), common::renderer(&there))
    else {
        return;
    };
    let env = PrefilteredEnv::new(&EnvMap::studio());
    for r in [&mut turned, &mut baked] {
        r.set_environment(&env);
        r.set_opaque(&[floor()]).expect("opaque");
    }
    // One camera in the scene for both (a bake turned off the vertical has other bounds, and
    // the orbit camera frames a bake's bounds).
    let (centre, radius) = vnm_render::model::view::bounding_sphere(&here.mesh.positions);
    let pose = vnm_render::CameraPose::orbit(
        vnm_render::direction_from_az_el(20.0, 30.0),
        (centre, radius),
        (SIZE, SIZE),
        0.6,
    );
    let look = |bake: &vnm_bake::Bake| {
        let mut s = common::settings(bake, SIZE, 256);
        s.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(150.0, 40.0));
        s.camera_pose = Some(pose);
        s.environment = true;
        s.background = true;
        s.env_rotation = 30.0;
        s.shadow_map = 512;
        s
    };
    let mut s = look(&here);
    s.object_turn = by;
    let a = common::render(&mut turned, &s);
    let b = common::render(&mut baked, &look(&there));
    let (mean, p99, n) = common::relative_error(&a.shaded(), &b.shaded());
    let (bg_mean, bg_p99, bg_n) =
        common::relative_error(&a.background().unwrap(), &b.background().unwrap());
    eprintln!("turned {by:?} vs baked turned: object {n} px mean {mean:.2e} p99 {p99:.2e}; around it {bg_n} px mean {bg_mean:.2e} p99 {bg_p99:.2e}");
    assert!(n > 500 && bg_n > 2000, "{by:?}: {n} {bg_n}");
    assert!(
        mean < mean_on && p99 < p99_on,
        "{by:?}: object: mean {mean} p99 {p99}"
    );
    assert!(
        bg_mean < mean_around && bg_p99 < p99_around,
        "{by:?}: around: mean {bg_mean} p99 {bg_p99}"
    );
}

#[test]
fn turning_an_opaque_surface_gives_the_pixels_of_building_it_turned() {
    let bake = slab();
    let (Some(mut turned), Some(mut built)) = (common::renderer(&bake), common::renderer(&bake))
    else {
        return;
    };
    let metal = OpaqueMaterial {
        base_color: [0.9, 0.7, 0.3],
        metallic: 1.0,
        roughness: 0.3,
    };
    // A step beside the slab, turned 90° about the vertical through its centre (2.25 x 1.5):
    // from x in [1.5, 3], z in [-1, 3] to x in [0.25, 4.25], z in [0.25, 1.75].
    let step = sheet("step", 0.3, (1.5, 3.0), (-1.0, 3.0), metal);
    turned.set_opaque(&[floor(), step.clone()]).expect("opaque");
    let (s, c) = 90f64.to_radians().sin_cos();
    let mut by_hand = step.clone();
    let pivot = DVec3::new(2.25, 0.3, 1.0);
    for p in &mut by_hand.mesh.positions {
        let d = *p - pivot;
        *p = DVec3::new(c * d.x + s * d.z, d.y, c * d.z - s * d.x) + pivot;
    }
    built.set_opaque(&[floor(), by_hand]).expect("opaque");
    let mut s_turned = settings(&bake);
    s_turned.opaque_turns = vec![NO_TURN, yaw(90.0)];
    let s_built = settings(&bake);
    let a = common::render(&mut turned, &s_turned);
    let b = common::render(&mut built, &s_built);
    assert_eq!(a.ground, b.ground, "the opaque surfaces' shading");
    assert_eq!(a.radiance, b.radiance, "the object under their shadow");
    // And the turn shows: the step unturned is another picture.
    let mut plain = s_turned.clone();
    plain.opaque_turns.clear();
    let c = common::render(&mut turned, &plain);
    assert_ne!(c.ground, a.ground);
    // A turn that is not a number is refused, naming it.
    plain.opaque_turns = vec![[f32::NAN, 0.0, 0.0]];
    let e = turned.render(&plain).expect_err("a NaN turn").to_string();
    assert!(e.contains("turn"), "{e}");
}

#[test]
fn the_reference_shades_the_opaque_surfaces_as_the_ground_pass_does() {
    let bake = slab();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let env = PrefilteredEnv::new(&EnvMap::studio());
    r.set_environment(&env);
    let surfaces = floor_and_step();
    r.set_opaque(&surfaces).expect("opaque");
    let mut s = settings(&bake);
    s.environment = true;
    s.background = true;
    let frame = common::render(&mut r, &s);
    let gpu = frame.background().expect("opaque surfaces are shown");
    let reference = cpu::reference_surroundings(&bake, &surfaces, &s, Some(&env)).expect("ref");
    // Over the opaque surfaces: the GPU's shadow map and VNM shadow against exact rays, its f16
    // environment maps against the same maps sampled on the CPU.
    let (mut errors, mut shadowed) = (Vec::new(), 0);
    for (i, (g, c)) in gpu.iter().zip(&reference).enumerate() {
        if frame.camera_position[i][3] >= -0.5 {
            continue;
        }
        assert_eq!(
            c[3], 1.0,
            "pixel {i}: the reference sees an opaque surface too"
        );
        let (g, c) = (Vec3::from_slice(&g[..3]), Vec3::from_slice(&c[..3]));
        errors.push(((g - c).length() / c.length().max(1e-3)) as f64);
        shadowed += (frame.ground_shadow[i][1] < 0.9) as usize;
    }
    errors.sort_by(f64::total_cmp);
    let n = errors.len();
    let mean = errors.iter().sum::<f64>() / n as f64;
    let median = errors[n / 2];
    eprintln!(
        "opaque surfaces against the reference: {n} px ({shadowed} in a shadow), mean {mean:.4}, \
         median {median:.4}, p90 {:.4}",
        errors[n * 9 / 10]
    );
    assert!(n > 1000 && shadowed > 100, "{n} {shadowed}");
    // Measured: mean 4e-4, median 0 (the shadows' edges: the shadow map's texels).
    assert!(mean < 5e-3 && median < 1e-3, "mean {mean}, median {median}");
    // Off the opaque surfaces and the object: the background, the same environment.
    for (i, (g, c)) in gpu.iter().zip(&reference).enumerate() {
        if frame.camera_position[i][3].abs() < 0.5 {
            let d = (Vec3::from_slice(&g[..3]) - Vec3::from_slice(&c[..3])).abs();
            assert!(
                d.max_element() < 2e-2,
                "background pixel {i}: {g:?} against {c:?}"
            );
        }
    }
}

/// An 8 x 8 checker of two colours (sRGB codes), repeating.
fn checker() -> std::sync::Arc<vnm_bake::TextureImage> {
    let mut pixels = Vec::new();
    for y in 0..8 {
        for x in 0..8 {
            let c = if (x + y) % 2 == 0 {
                [230, 60, 40]
            } else {
                [40, 90, 220]
            };
            pixels.extend([c[0], c[1], c[2], 255]);
        }
    }
    let wrap = [vnm_bake::TextureWrap::Repeat; 2];
    std::sync::Arc::new(vnm_bake::TextureImage::new("checker".into(), 8, 8, pixels, wrap).unwrap())
}

#[test]
fn a_textured_floor_shades_as_the_reference_samples_its_image() {
    let bake = slab();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let env = PrefilteredEnv::new(&EnvMap::studio());
    r.set_environment(&env);
    // The floor's 12 x 12 units carry the checker twice each way (5 px a texel or so: the GPU
    // samples level 0, as the reference does), white-factored; the metal step has none.
    let [mut floor, step] = floor_and_step();
    floor.material.base_color = [1.0; 3];
    let uvs = floor
        .mesh
        .positions
        .iter()
        .map(|p| [(p.x as f32 + 6.0) / 6.0, (p.z as f32 + 6.0) / 6.0])
        .collect();
    floor.texture = Some(vnm_bake::SurfaceTexture {
        image: checker(),
        uvs,
    });
    let surfaces = [floor, step];
    r.set_opaque(&surfaces).expect("opaque");
    let mut s = settings(&bake);
    s.environment = true;
    s.background = true;
    let frame = common::render(&mut r, &s);
    let gpu = frame.background().expect("opaque surfaces are shown");
    let reference = cpu::reference_surroundings(&bake, &surfaces, &s, Some(&env)).expect("ref");
    let (mut errors, mut reds, mut blues) = (Vec::new(), 0, 0);
    for (i, (g, c)) in gpu.iter().zip(&reference).enumerate() {
        if frame.camera_position[i][3] >= -0.5 {
            continue;
        }
        let (g, c) = (Vec3::from_slice(&g[..3]), Vec3::from_slice(&c[..3]));
        errors.push(((g - c).length() / c.length().max(1e-3)) as f64);
        if frame.camera_position[i][3] > -1.5 {
            reds += (c.x > 2.0 * c.z) as usize;
            blues += (c.z > 2.0 * c.x) as usize;
        }
    }
    errors.sort_by(f64::total_cmp);
    let n = errors.len();
    let mean = errors.iter().sum::<f64>() / n as f64;
    let median = errors[n / 2];
    eprintln!(
        "textured floor against the reference: {n} px ({reds} red, {blues} blue), mean \
         {mean:.4}, median {median:.4}, p90 {:.4}",
        errors[n * 9 / 10]
    );
    // Both squares of the checker in view, in numbers.
    assert!(reds > 500 && blues > 500, "{reds} red, {blues} blue");
    // Measured: 3.4e-3 mean, 3.1e-3 median. The GPU keeps the texel as 8-bit sRGB (half a code,
    // about 0.2 %); the shadow map's texels differ at the shadows' edges, as for the untextured
    // floor. (With lavapipe's 16x anisotropic filtering, 5.9 % mean: it blurs magnified texels.)
    assert!(mean < 1e-2 && median < 5e-3, "mean {mean}, median {median}");
    // The twin reads the same texel from the G-buffer.
    let twin = cpu::ground_twin(&bake, &frame, None, env.diffuse(Vec3::Y));
    let worst = common::max_relative_difference(&frame.ground, &twin);
    assert!(worst < 1e-3, "ground vs twin: max rel err {worst}");
}

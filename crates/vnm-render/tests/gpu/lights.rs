//! Point and spot lights on the headless adapter: the inverse square through a slab (GPU, twin
//! and reference), a spot's cone, the gather against its twin and the reference under a point
//! light, and the lights that are refused.

use crate::common;

use glam::{DVec3, Vec3};
use vnm_render::{cpu, Light, Lookup, RenderSettings};

/// A slab 2 x 0.25 x 2 centred on the origin (top face at y = 0.125), sigma_t (1, 2, 4).
fn slab() -> std::sync::Arc<vnm_bake::Bake> {
    let mesh = vnm_bake::shapes::cuboid(
        DVec3::new(-1.0, -0.125, -1.0),
        DVec3::new(1.0, 0.125, 1.0),
        1,
    );
    let scene = vnm_bake::Scene {
        name: "slab".into(),
        media: vec![vnm_bake::Medium {
            name: "slab".into(),
            mesh,
            sigma_t: [1.0, 2.0, 4.0],
            ior: 1.5,
            roughness: 0.5,
            scatter: vnm_bake::DEFAULT_SCATTER,
            is_void: false,
        }],
        ..Default::default()
    };
    common::bake(scene, 16)
}

/// The transmission term alone (no reflection, no environment), smooth lookup.
fn settings(bake: &vnm_bake::Bake, size: u32, light: Light) -> RenderSettings {
    let mut s = common::settings(bake, size, 512);
    s.reflect = false;
    s.lookup = Lookup::Smooth;
    s.light = light;
    s
}

/// Mean red radiance over the pixels whose position lies within `r` of `centre` (x and z) on
/// the face at height `y` (within a hundredth).
fn mean_near(frame: &vnm_render::FrameData, radiance: &[[f32; 4]], y: f32, r: f32) -> (f64, usize) {
    let (mut sum, mut n) = (0.0f64, 0usize);
    for (p, l) in frame.camera_position.iter().zip(radiance) {
        if p[3] > 0.5 && (p[1] - y).abs() < 1e-2 && p[0].hypot(p[2]) < r {
            sum += l[0] as f64;
            n += 1;
        }
    }
    (sum / n.max(1) as f64, n)
}

#[test]
fn a_point_light_twice_as_far_gives_a_quarter_of_the_light_through_a_slab() {
    let bake = slab();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    // The light above the slab's centre at d and 2d from its top face, the camera below: the
    // light reaching the underside's centre has crossed the slab along its normal.
    let d = 1.5f32;
    let at = |h: f32| Light::Point {
        position: Vec3::new(0.0, 0.125 + h, 0.0),
        range: None,
    };
    let mut means = Vec::new();
    for h in [d, 2.0 * d] {
        let mut s = settings(&bake, 64, at(h));
        s.camera_dir = vnm_render::direction_from_az_el(0.0, -89.0);
        let frame = common::render(&mut r, &s);
        let twin = cpu::gather_twin(&bake, &frame);
        let (gpu, n) = mean_near(&frame, &frame.radiance, -0.125, 0.15);
        let (cpu_twin, _) = mean_near(&frame, &twin, -0.125, 0.15);
        let reference = cpu::reference(&bake, &s, 64).expect("reference");
        let (exact, m) = mean_near(&frame, &reference, -0.125, 0.15);
        eprintln!("light {h} above: {n} px, GPU {gpu:.5e}, twin {cpu_twin:.5e}, reference {exact:.5e} ({m} px)");
        assert!(n > 20 && m > 20, "{n} / {m} pixels under the light");
        means.push((gpu, cpu_twin, exact));
    }
    for (what, ratio) in [
        ("GPU", means[0].0 / means[1].0),
        ("twin", means[0].1 / means[1].1),
        ("reference", means[0].2 / means[1].2),
    ] {
        // The inverse square across the slab's top face, within 2 %: (d + 0.25)^2 scaling of
        // the path to the underside is not part of it, as the light enters at the top.
        assert!(
            (ratio / 4.0 - 1.0).abs() < 0.02,
            "{what}: ratio {ratio}, expected 4"
        );
    }
}

#[test]
fn a_point_light_near_the_cube_matches_the_twin_and_the_reference() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 16);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    // The same direction from the cube's centre: parallel, and from a point three radii out
    // (its rays spread by 39° over the cube).
    let (centre, radius) = vnm_render::model::view::bounding_sphere(&bake.mesh.positions);
    let towards = vnm_render::direction_from_az_el(45.0, 32.0);
    let mut errors = Vec::new();
    for light in [
        Light::Directional(towards),
        Light::Point {
            position: centre + towards * (3.0 * radius),
            range: None,
        },
    ] {
        let s = settings(&bake, 64, light);
        let frame = common::render(&mut r, &s);
        let twin = cpu::gather_twin(&bake, &frame);
        let (mean, p99, n) = common::relative_error(&frame.radiance, &twin);
        let reference = cpu::reference(&bake, &s, 256).expect("reference");
        let (rmean, rp99, rn) = common::relative_error(&frame.radiance, &reference);
        eprintln!(
            "{}: twin {n} px mean {mean:.2e} p99 {p99:.2e}; reference {rn} px mean {rmean:.2e} \
             p99 {rp99:.2e}",
            light.type_name()
        );
        // The twin: the same f32 formulas, only rounding differs.
        assert!(
            n > 1500 && mean < 1e-5 && p99 < 1e-4,
            "{light:?} against its twin"
        );
        errors.push((rmean, rp99));
    }
    // The reference: the 21-tap kernel's quadrature against 256 taps. A point light's
    // falloff and spreading rays add to it (measured 2.0e-3 against 1.4e-3; at two radii out
    // 3.2e-3): no worse than twice the directional light's.
    let ((dir_mean, _), (point_mean, point_p99)) = (errors[0], errors[1]);
    assert!(
        point_mean < 2.0 * dir_mean && point_p99 < 1.5e-2,
        "point light: mean {point_mean:.2e} (directional {dir_mean:.2e}), p99 {point_p99:.2e}"
    );
}

#[test]
fn a_spot_gives_no_light_outside_its_cone() {
    let bake = slab();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    // A spot 2 above the top face's centre, pointing down with a 12° cone (0.85 across on
    // the face), seen from above.
    let (height, inner, outer) = (2.0f32, 8.0f32, 12.0f32);
    let spot = Light::Spot {
        position: Vec3::new(0.0, 0.125 + height, 0.0),
        axis: -Vec3::Y,
        inner_deg: inner,
        outer_deg: outer,
        range: None,
    };
    let mut s = settings(&bake, 96, spot);
    s.camera_dir = vnm_render::direction_from_az_el(0.0, 89.0);
    let frame = common::render(&mut r, &s);
    let twin = cpu::gather_twin(&bake, &frame);
    let (mean, p99, n) = common::relative_error(&frame.radiance, &twin);
    assert!(
        n > 1000 && mean < 1e-5 && p99 < 1e-4,
        "against the twin: {mean} {p99} {n}"
    );
    // A pixel gathers light from up to one kernel radius away: outside the cone by more, none.
    let cone = height * outer.to_radians().tan();
    let (mut dark, mut lit) = (0usize, 0usize);
    for (p, l) in frame.camera_position.iter().zip(&frame.radiance) {
        if p[3] <= 0.5 || (p[1] - 0.125).abs() > 1e-2 {
            continue;
        }
        let off_axis = p[0].hypot(p[2]);
        if off_axis > cone + s.radius {
            assert_eq!(l[..3], [0.0; 3], "lit outside the cone at {p:?}");
            dark += 1;
        } else if off_axis < height * inner.to_radians().tan() - s.radius {
            assert!(l[0] > 0.0, "dark inside the inner cone at {p:?}");
            lit += 1;
        }
    }
    assert!(dark > 1000 && lit > 20, "{dark} dark and {lit} lit pixels");
}

#[test]
fn lights_the_renderer_cannot_take_are_refused_with_a_reason() {
    let bake = slab();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let inside = settings(
        &bake,
        32,
        Light::Point {
            position: Vec3::new(0.2, 0.0, 0.0),
            range: None,
        },
    );
    let e = r
        .render(&inside)
        .expect_err("a light inside the object")
        .to_string();
    assert!(e.contains("point light") && e.contains("inside"), "{e}");
    let mut wide = inside.clone();
    wide.light = Light::Spot {
        position: Vec3::new(0.0, 3.0, 0.0),
        axis: -Vec3::Y,
        inner_deg: 50.0,
        outer_deg: 40.0,
        range: None,
    };
    let e = r.render(&wide).expect_err("inner over outer").to_string();
    assert!(e.contains("spot light") && e.contains("inner"), "{e}");
    // A second light inside the object fails the frame after the first light's passes ran:
    // nothing is left half done, the next frame is a fresh renderer's.
    wide.light = Light::default();
    let good = common::render(&mut r, &wide);
    let mut two = wide.clone();
    two.extra_lights = vec![(
        Light::Point {
            position: Vec3::new(0.2, 0.0, 0.0),
            range: None,
        },
        [1.0; 3],
    )];
    let e = r
        .render(&two)
        .expect_err("a second light inside")
        .to_string();
    assert!(e.contains("inside"), "{e}");
    let after = common::render(&mut r, &wide);
    assert_eq!(after.radiance, good.radiance, "the frame after the refusal");
}

/// A horizontal opaque square `[x0, x1] x [z0, z1]` at height `y`, facing up.
fn sheet(
    name: &str,
    y: f64,
    (x0, x1): (f64, f64),
    (z0, z1): (f64, f64),
) -> vnm_bake::OpaqueSurface {
    let p = |x, z| DVec3::new(x, y, z);
    vnm_bake::OpaqueSurface {
        name: name.into(),
        mesh: vnm_bake::Mesh {
            positions: vec![p(x0, z0), p(x1, z0), p(x1, z1), p(x0, z1)],
            normals: vec![Vec3::Y; 4],
            triangles: vec![[0, 2, 1], [0, 3, 2]],
        },
        material: vnm_bake::OpaqueMaterial {
            base_color: [0.7, 0.6, 0.5],
            metallic: 0.0,
            roughness: 0.8,
        },
        texture: None,
    }
}

#[test]
fn opaque_surfaces_under_point_and_spot_lights_match_their_twin_and_cast_projected_shadows() {
    let bake = slab();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    // A floor 1 under the slab and a sheet at y = 1 over x in [1.5, 2.5]: from a light at
    // (0, 3, 0) its shadow on the floor is the sheet scaled by 2 about the light's foot,
    // x in [3, 5] and z in [-1, 1].
    let floor = sheet("floor", -1.0, (-6.0, 6.0), (-6.0, 6.0));
    let shade = sheet("shade", 1.0, (1.5, 2.5), (-0.5, 0.5));
    r.set_opaque(&[floor, shade]).expect("opaque");
    let at = Vec3::new(0.0, 3.0, 0.0);
    for light in [
        Light::Point {
            position: at,
            range: None,
        },
        Light::Spot {
            position: at,
            axis: Vec3::new(0.5, -1.0, 0.0).normalize(),
            inner_deg: 50.0,
            outer_deg: 70.0,
            range: None,
        },
    ] {
        let mut s = settings(&bake, 96, light);
        s.camera_dir = vnm_render::direction_from_az_el(0.0, 60.0);
        s.zoom = 0.3;
        s.shadow_map = 512;
        // Both lights lie inside the sphere around the floor: the point light's shadow map is
        // a cube, the spot's its cone.
        let frame = common::render(&mut r, &s);
        assert_eq!(
            frame.params.frame.shadow_cube_far > 0.0,
            light.type_name() == "point"
        );
        let twin = cpu::ground_twin(&bake, &frame, None, Vec3::ZERO);
        let mut worst = 0.0f32;
        for (g, t) in frame.ground.iter().zip(&twin) {
            for c in 0..3 {
                worst = worst.max((g[c] - t[c]).abs() / t[c].abs().max(1e-3));
            }
        }
        let (mut shadowed, mut lit) = (0usize, 0usize);
        for (p, t) in frame.camera_position.iter().zip(&frame.ground_shadow) {
            if p[3] > -0.5 || (p[1] + 1.0).abs() > 1e-3 {
                continue;
            }
            let (x, z) = (p[0], p[2]);
            if (3.2..4.8).contains(&x) && z.abs() < 0.8 {
                assert_eq!(t[..3], [0.0; 3], "lit in the sheet's shadow at {p:?}");
                shadowed += 1;
            } else if (1.6..2.8).contains(&x) && z.abs() > 1.2 && z.abs() < 2.0 {
                assert_eq!(t[..3], [1.0; 3], "shadowed in the open at {p:?}");
                lit += 1;
            }
        }
        eprintln!(
            "{}: ground vs twin max rel err {worst:.2e}; {shadowed} shadowed, {lit} lit floor px",
            light.type_name()
        );
        assert!(
            worst < 1e-3,
            "{light:?}: ground pass against its twin: {worst}"
        );
        assert!(shadowed > 50 && lit > 50, "{shadowed} shadowed, {lit} lit");
    }
}

#[test]
fn two_lights_together_are_each_alone_summed() {
    let bake = slab();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    r.set_opaque(&[sheet("floor", -1.0, (-6.0, 6.0), (-6.0, 6.0))])
        .expect("opaque");
    let a = (
        Light::Spot {
            position: Vec3::new(1.0, 3.0, 0.5),
            axis: Vec3::new(-0.3, -1.0, -0.2).normalize(),
            inner_deg: 20.0,
            outer_deg: 35.0,
            range: None,
        },
        [4.0, 3.0, 2.0],
    );
    let b = (
        Light::Directional(vnm_render::direction_from_az_el(200.0, 40.0)),
        [1.0, 1.5, 2.0],
    );
    let mut s = settings(&bake, 64, a.0);
    s.irradiance = a.1;
    s.reflect = true;
    s.camera_dir = vnm_render::direction_from_az_el(20.0, 35.0);
    s.zoom = 0.5;
    let alone = |light: (Light, [f32; 3]), r: &mut vnm_render::Renderer| {
        let mut one = s.clone();
        (one.light, one.irradiance) = light;
        common::render(r, &one)
    };
    let (fa, fb) = (alone(a, &mut r), alone(b, &mut r));
    let mut both = s.clone();
    both.extra_lights = vec![b];
    let f = common::render(&mut r, &both);
    let mut worst = 0.0f32;
    let mut lit = 0usize;
    for (what, got, one, two) in [
        ("radiance", &f.radiance, &fa.radiance, &fb.radiance),
        ("reflect", &f.reflect, &fa.reflect, &fb.reflect),
        ("ground", &f.ground, &fa.ground, &fb.ground),
    ] {
        let peak = one
            .iter()
            .chain(two.iter())
            .flat_map(|p| p[..3].iter().copied())
            .fold(0.0f32, f32::max);
        for ((g, x), y) in got.iter().zip(one).zip(two) {
            for c in 0..3 {
                let sum = x[c] + y[c];
                worst = worst.max((g[c] - sum).abs() / sum.abs().max(1e-3 * peak));
                lit += (x[c] > 0.0 && y[c] > 0.0) as usize;
            }
            assert_eq!(g[3], x[3], "{what}: coverage is the first light's");
        }
    }
    eprintln!("two lights against each alone: max rel err {worst:.2e}, {lit} channels lit by both");
    assert!(lit > 3000, "{lit}");
    // The same f32 sums (each light's term added to those before).
    assert!(worst < 1e-4, "max rel err {worst}");
    // The reference sums them too: the GPU's pair is as near it as the first light's alone.
    let reference = cpu::reference_among(&bake, r.opaque_surfaces(), &both, 64).expect("reference");
    let (mean, _, n) = common::relative_error(&f.radiance, &reference);
    eprintln!("two lights against the reference: {n} px, mean rel err {mean:.2e}");
    assert!(n > 200 && mean < 1e-2, "{mean}");
}

/// The light cell table under a point light three radii from the bottle (res 30, 64²): its
/// rays start at the light; the GPU reads it as the twin does, it beats the smooth lookup
/// against the reference as it does under parallel light (light_cells.rs: at most 80 % of the
/// smooth lookup's mean relative error), and it is no worse than twice the directional light's
/// error.
#[test]
fn the_cell_table_under_a_point_light_matches_its_twin_and_beats_the_smooth_lookup() {
    let bake = common::bake_bundled("bottle_wine.glb", &common::options(30));
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let (centre, radius) = vnm_render::model::view::bounding_sphere(&bake.mesh.positions);
    let d = 3.0 * radius;
    let light = Light::Point {
        position: centre + vnm_render::direction_from_az_el(200.0, 30.0) * d,
        range: None,
    };
    let at = |lookup| {
        let mut s = common::settings(&bake, 64, 512);
        s.light = light;
        s.irradiance = [std::f32::consts::PI * d * d; 3];
        s.lookup = lookup;
        s
    };
    let frame = common::render(&mut r, &at(Lookup::Cells));
    let table = r.cell_table().expect("a cells frame builds the table");
    common::assert_cells_match_twin(&bake, &frame, table, "point-light cells");
    let reference = cpu::reference(&bake, &at(Lookup::Smooth), 256).expect("reference");
    let (cells, _, _) = common::relative_error(&frame.radiance, &reference);
    let smooth = common::render(&mut r, &at(Lookup::Smooth)).radiance;
    let (smooth, _, _) = common::relative_error(&smooth, &reference);
    eprintln!("point light against the reference: cells {cells:.4}, smooth {smooth:.4}");
    assert!(cells < 0.8 * smooth, "cells {cells} vs smooth {smooth}");
    // No worse than twice the directional light's from the same side (measured 4.7 % against
    // 5.0 %).
    let mut parallel = at(Lookup::Cells);
    parallel.light = Light::Directional(vnm_render::direction_from_az_el(200.0, 30.0));
    parallel.irradiance = [std::f32::consts::PI; 3];
    let reference = cpu::reference(&bake, &parallel, 256).expect("reference");
    let frame = common::render(&mut r, &parallel).radiance;
    let (directional, _, _) = common::relative_error(&frame, &reference);
    eprintln!("directional light against the reference: cells {directional:.4}");
    assert!(
        cells < 2.0 * directional,
        "point {cells} vs directional {directional}"
    );
}

/// A light bake under a point light: the tau table's footprints follow the perspective (as wide
/// as the kernel where the object is nearest the light), so the picture is the full LUT's
/// (light_table.rs's bound: 1e-4 mean relative error) and no tap falls back; with a second
/// light, each has its own table.
#[test]
fn a_light_bake_under_a_point_light_renders_the_full_luts_picture() {
    let bake = |lut| {
        let scene = vnm_bake::scenes::cube_cavity(true)
            .validate(std::path::Path::new("cube_cavity"))
            .expect("valid scene");
        let options = vnm_bake::BakeOptions {
            lut,
            ..common::options(14)
        };
        common::bake_once::bake_once(&scene, &options)
    };
    let (full, light) = (
        bake(vnm_bake::LutMode::Full),
        bake(vnm_bake::LutMode::Light),
    );
    let (Some(mut rf), Some(mut rl)) = (common::renderer(&full), common::renderer(&light)) else {
        return;
    };
    let (centre, radius) = vnm_render::model::view::bounding_sphere(&full.mesh.positions);
    let point = Light::Point {
        position: centre + vnm_render::direction_from_az_el(120.0, 40.0) * (2.5 * radius),
        range: None,
    };
    let s = settings(&full, 64, point);
    let expected = common::render(&mut rf, &s);
    let frame = common::render(&mut rl, &s);
    let (mean, p99, n) = common::relative_error(&frame.radiance, &expected.radiance);
    let pairs = rl.tau_table().expect("a light bake's table").pair_count();
    eprintln!(
        "point-light light bake vs full LUT: {n} px, mean {mean:.2e}, p99 {p99:.2e}, {pairs} pairs"
    );
    assert!(n > 1000 && mean < 1e-4 && p99 < 1e-3, "{mean} {p99} {n}");
    assert_eq!(rl.tau_fallbacks().unwrap(), 0, "a normal frame falls back");
    // A second light traces its own table: both together are the full LUT's picture too, and
    // a frame that moves only the second light keeps the first one's table.
    let mut two = s.clone();
    two.extra_lights = vec![(Light::default(), [1.0; 3])];
    let expected = common::render(&mut rf, &two);
    let frame = common::render(&mut rl, &two);
    let (mean, p99, n) = common::relative_error(&frame.radiance, &expected.radiance);
    eprintln!("two lights, light bake vs full LUT: {n} px, mean {mean:.2e}, p99 {p99:.2e}");
    assert!(n > 1000 && mean < 1e-4 && p99 < 1e-3, "{mean} {p99} {n}");
    assert_eq!(
        rl.tau_fallbacks().unwrap(),
        0,
        "the second light's gather falls back"
    );
    let mut moved = two.clone();
    moved.extra_lights[0].0 = Light::Directional(vnm_render::direction_from_az_el(60.0, 50.0));
    let timings = rl.render(&moved).expect("render");
    let tables = timings
        .passes
        .iter()
        .filter(|(p, _)| *p == "tau table")
        .count();
    assert_eq!(
        tables, 1,
        "only the moved light's table: {:?}",
        timings.passes
    );
}

/// With the cell table, each of a frame's lights reads its own: the bottle lit by the default
/// directional light and a point light together is each alone summed (each alone builds the
/// table as a frame's first light), and the second light's table is kept for the next frame.
#[test]
fn each_light_reads_its_own_cell_table() {
    let bake = common::bake_bundled("bottle_wine.glb", &common::options(30));
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let (centre, radius) = vnm_render::model::view::bounding_sphere(&bake.mesh.positions);
    let d = 3.0 * radius;
    let point = (
        Light::Point {
            position: centre + vnm_render::direction_from_az_el(60.0, 20.0) * d,
            range: None,
        },
        [std::f32::consts::PI * d * d; 3],
    );
    let mut s = common::settings(&bake, 64, 512);
    s.lookup = Lookup::Cells;
    s.reflect = false;
    let alone = |light: (Light, [f32; 3]), r: &mut vnm_render::Renderer| {
        let mut one = s.clone();
        (one.light, one.irradiance) = light;
        common::render(r, &one).radiance
    };
    let (a, b) = (alone((s.light, s.irradiance), &mut r), alone(point, &mut r));
    let mut both = s.clone();
    both.extra_lights = vec![point];
    let timings = r.render(&both).expect("render");
    let built = timings
        .passes
        .iter()
        .filter(|(p, _)| *p == "light cells")
        .count();
    let f = r.read_frame().expect("read back");
    let mut worst = 0.0f32;
    for ((g, x), y) in f.radiance.iter().zip(&a).zip(&b) {
        for c in 0..3 {
            let sum = x[c] + y[c];
            worst = worst.max((g[c] - sum).abs() / sum.abs().max(1e-4));
        }
    }
    eprintln!("two lights with cells against each alone: max rel err {worst:.2e}");
    assert!(worst < 1e-5, "max rel err {worst}");
    // The first light's table was already built; the second's is built now, and kept.
    assert!(built >= 1, "{:?}", timings.passes);
    let again = r.render(&both).expect("render");
    assert!(
        !again.passes.iter().any(|(p, _)| *p == "light cells"),
        "{:?}",
        again.passes
    );
    let f2 = r.read_frame().expect("read back");
    assert_eq!(
        f.radiance, f2.radiance,
        "the kept table gives the same frame"
    );
}

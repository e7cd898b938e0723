//! The ground plane on the headless adapter: the ground pass against its CPU twin, its shadow
//! transmittance against the exact one traced through the meshes, the bottle's shadow red, a
//! point outside the shadow unshadowed, and frames without the ground unchanged.

use crate::common;

use glam::Vec3;
use vnm_render::{cpu, EnvMap, PrefilteredEnv, RenderSettings};

const SIZE: u32 = 64;

fn bottle() -> std::sync::Arc<vnm_bake::Bake> {
    common::bake_bundled("bottle_wine.glb", &common::options(32))
}

fn bottle_light_bake() -> std::sync::Arc<vnm_bake::Bake> {
    let options = vnm_bake::BakeOptions {
        lut: vnm_bake::LutMode::Light,
        ..common::options(32)
    };
    common::bake_bundled("bottle_wine.glb", &options)
}

fn settings(bake: &vnm_bake::Bake) -> vnm_render::RenderSettings {
    let mut s = common::settings(bake, SIZE, 256);
    // Light from behind and above, camera high: the shadow falls towards the camera.
    s.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(200.0, 35.0));
    s.camera_dir = vnm_render::direction_from_az_el(20.0, 40.0);
    s.zoom = 0.6;
    s.ground = true;
    s.environment = true;
    s.background = true;
    s
}

#[test]
fn ground_pass_matches_its_twin_and_the_bottle_casts_a_red_shadow() {
    let bake = bottle();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let env = PrefilteredEnv::new(&EnvMap::studio());
    r.set_environment(&env);
    let s = settings(&bake);
    let frame = common::render(&mut r, &s);
    assert!(frame
        .ground
        .iter()
        .flatten()
        .all(|c| c.is_finite() && *c >= 0.0));
    // Same maps read back, same f32 formulas: rounding only.
    let twin = cpu::ground_twin(&bake, &frame, None, env.diffuse(Vec3::Y));
    let (mut worst, mut on_plane) = (0.0f32, 0);
    for (g, t) in frame.ground.iter().zip(&twin) {
        for c in 0..4 {
            worst = worst.max((g[c] - t[c]).abs() / t[c].abs().max(1e-3));
        }
        on_plane += (t[3] > 0.0) as usize;
    }
    eprintln!("ground vs twin: {on_plane} px on the plane, max rel err {worst:.2e}");
    assert!(on_plane > SIZE as usize * SIZE as usize / 4, "{on_plane}");
    assert!(worst < 1e-3, "max rel err {worst}");

    // The shadow: pixels whose transmittance is below 0.9, against the exact tracer.
    let (w, h) = (frame.width, frame.height);
    let mut points = Vec::new();
    let mut vnm = Vec::new();
    let mut lit = None;
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let t = frame.ground_shadow[i];
            // The floor the camera sees (on the object's pixels the ground pass shades what
            // lies behind it).
            if t[3] < 0.5 || frame.camera_position[i][3] > 0.5 {
                continue;
            }
            let Some((p, _)) = cpu::floor_point(&bake, &frame.params, (w, h), (x, y)) else {
                continue;
            };
            if t[..3].iter().any(|c| *c < 0.9) {
                points.push(p);
                vnm.push(Vec3::new(t[0], t[1], t[2]));
            } else if lit.is_none() && t[..3] == [1.0; 3] {
                lit = Some(p);
            }
        }
    }
    assert!(points.len() > 20, "{} shadowed pixels", points.len());
    let exact = cpu::exact_shadows(&bake, &frame.params, &points).expect("exact");
    // A shadow of red wine: R transmitted clearly more than G and B, in both.
    let mean = |v: &[Vec3]| v.iter().sum::<Vec3>() / v.len() as f32;
    let (m_vnm, m_exact) = (mean(&vnm), mean(&exact));
    eprintln!("mean shadow transmittance: vnm {m_vnm}, exact {m_exact}");
    for m in [m_vnm, m_exact] {
        assert!(m.x > 2.0 * m.y && m.x > 2.0 * m.z, "not red: {m}");
    }
    // Per point: within 0.1 (absolute) for 90 % of the shadow, the mean within 0.03 (the
    // LUT's straight chords between voxel endpoints at 32 voxels against the meshes; the
    // edges of the shadow, a texel wide, differ most).
    let mut errs: Vec<f32> = vnm
        .iter()
        .zip(&exact)
        .map(|(a, b)| (*a - *b).abs().max_element())
        .collect();
    errs.sort_by(f32::total_cmp);
    let p90 = errs[errs.len() * 9 / 10];
    let mean_err = (m_vnm - m_exact).abs().max_element();
    eprintln!("shadow vs exact: p90 {p90:.3}, mean difference {mean_err:.3}");
    assert!(p90 < 0.1 && mean_err < 0.03, "p90 {p90}, mean {mean_err}");
    // A floor point outside the shadow: unshadowed in both.
    let lit = lit.expect("a lit floor point");
    assert_eq!(cpu::shadow_from_maps(&bake, &frame, None, lit), Vec3::ONE);
    assert_eq!(
        cpu::exact_shadows(&bake, &frame.params, &[lit]).unwrap()[0],
        Vec3::ONE
    );
}

#[test]
fn frames_without_the_ground_are_unchanged() {
    let bake = bottle();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let mut plain = settings(&bake);
    plain.ground = false;
    let before = common::render(&mut r, &plain);
    assert!(before.ground.is_empty() && before.light_exit_id.is_empty());
    let with = common::render(&mut r, &settings(&bake));
    // The ground lies behind the object: its transmission term does not change, and neither
    // do its pixels where nothing is seen through.
    assert_eq!(with.radiance, before.radiance);
    let opaque_look = |s: &RenderSettings| RenderSettings {
        see_through: false,
        ..s.clone()
    };
    let before_seen = common::render(&mut r, &opaque_look(&plain));
    let with_seen = common::render(&mut r, &opaque_look(&settings(&bake)));
    assert_eq!(with_seen.shaded(), before_seen.shaded());
    // The clear glass shows the floor through it.
    assert_ne!(with.shaded(), before.shaded());
    let behind = with.background().unwrap();
    let flat = before.background().unwrap();
    assert_ne!(behind, flat, "the ground shows");
    let after = common::render(&mut r, &plain);
    assert_eq!(after.background(), before.background(), "bit for bit");
    // Without the environment, the ground and the see-through term (the glass would see
    // black), nothing is drawn behind the object and the image is the gather's.
    let mut bare = plain.clone();
    bare.background = false;
    bare.environment = false;
    bare.reflect = false;
    bare.see_through = false;
    let frame = common::render(&mut r, &bare);
    assert!(frame.background().is_none());
    assert_eq!(frame.shaded(), frame.radiance);
}

/// A light bake's ground reads its light-space table (row s_exit at s_enter): the same shadow as
/// the full LUT's (the entries are the LUT's where the endpoints agree), and its twin reading
/// the renderer's table.
#[test]
fn a_light_bake_casts_the_full_luts_shadow() {
    let (full, light) = (bottle(), bottle_light_bake());
    let (Some(mut rf), Some(mut rl)) = (common::renderer(&full), common::renderer(&light)) else {
        return;
    };
    let env = PrefilteredEnv::new(&EnvMap::studio());
    rf.set_environment(&env);
    rl.set_environment(&env);
    let s = settings(&full);
    let expected = common::render(&mut rf, &s);
    let frame = common::render(&mut rl, &s);
    let twin = cpu::ground_twin(&light, &frame, rl.tau_table(), env.diffuse(Vec3::Y));
    let (mut shadowed, mut worst_full, mut worst_twin) = (0, 0.0f32, 0.0f32);
    for (g, f) in frame.ground_shadow.iter().zip(&expected.ground_shadow) {
        if f[3] < 0.5 {
            continue;
        }
        shadowed += f[..3].iter().any(|c| *c < 0.9) as usize;
        for c in 0..3 {
            worst_full = worst_full.max((g[c] - f[c]).abs());
        }
    }
    for (g, t) in frame.ground.iter().zip(&twin) {
        for c in 0..4 {
            worst_twin = worst_twin.max((g[c] - t[c]).abs() / t[c].abs().max(1e-3));
        }
    }
    eprintln!(
        "light bake's shadow: {shadowed} shadowed px, max |T - T_full| {worst_full:.2e}, \
         max rel err against its twin {worst_twin:.2e}"
    );
    assert!(shadowed > 20, "{shadowed}");
    // One 16-bit step of a few entries where an f32 endpoint moves a crossing: far below 1e-3.
    assert!(worst_full < 1e-3, "{worst_full}");
    assert!(worst_twin < 1e-3, "{worst_twin}");
}

#[test]
fn a_bottle_turned_off_the_vertical_stands_on_a_level_plane() {
    let bake = bottle();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let env = PrefilteredEnv::new(&EnvMap::studio());
    r.set_environment(&env);
    let mut s = settings(&bake);
    s.object_turn = [25.0, 40.0, 15.0];
    let frame = common::render(&mut r, &s);
    // The plane lies across the object's frame: the pass and its twin agree on it.
    let twin = cpu::ground_twin(&bake, &frame, None, env.diffuse(Vec3::Y));
    let worst = common::max_relative_difference(&frame.ground, &twin);
    assert!(worst < 1e-3, "ground vs twin: max rel err {worst}");
    // In the scene it is level, under the bottle's lowest point as turned.
    let placement = frame.params.placement;
    let lowest = bake
        .mesh
        .positions
        .iter()
        .map(|p| placement.scene_point(Vec3::from(*p)).y)
        .fold(f32::INFINITY, f32::min);
    let (w, h) = (frame.width, frame.height);
    let heights: Vec<f32> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter_map(|(x, y)| cpu::floor_point(&bake, &frame.params, (w, h), (x, y)))
        .map(|(p, _)| placement.scene_point(p).y)
        .collect();
    let (lo, hi) = heights
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), y| {
            (a.min(*y), b.max(*y))
        });
    let radius = frame.params.object_sphere.1;
    eprintln!(
        "{} floor px at scene heights {lo}..{hi}, the bottle's lowest {lowest}",
        heights.len()
    );
    assert!(heights.len() > (w * h / 4) as usize, "{}", heights.len());
    assert!(hi - lo < 1e-4 * radius, "{lo}..{hi}: not level");
    assert!(
        hi < lowest && lowest - hi < 2e-3 * radius,
        "{hi} against {lowest}"
    );
}

//! The environment on the headless adapter: the environment pass against its CPU twin (the
//! studio, roughness 0 to 1, ior 1 to 3, grazing views, a rotation), a constant environment
//! reflecting exactly F L, and frames without the environment staying the frames of before.

use crate::common;

use glam::Vec3;
use vnm_render::model::optics::fresnel_transmittance;
use vnm_render::{cpu, direction_from_az_el, EnvMap, PrefilteredEnv};

const SIZE: u32 = 48;

/// Largest channel error of `a` against `b` relative to `max(|b|, floor)` per pixel, over
/// every pixel (object and background), as (mean, max).
fn errors(a: &[[f32; 4]], b: &[[f32; 4]], floor: f32) -> (f32, f32) {
    let mut sum = 0.0;
    let mut worst = 0.0f32;
    for (a, b) in a.iter().zip(b) {
        assert_eq!(a[3], b[3], "coverage differs");
        let e = (0..3)
            .map(|c| (a[c] - b[c]).abs() / b[c].abs().max(floor))
            .fold(0.0f32, f32::max);
        sum += e;
        worst = worst.max(e);
    }
    (sum / a.len() as f32, worst)
}

#[test]
fn environment_pass_matches_its_cpu_twin() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 16);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let env = PrefilteredEnv::new(&EnvMap::studio());
    r.set_environment(&env);
    let cameras = [(30.0, 20.0), (-60.0, 35.0), (45.0, 89.9), (120.0, -0.01)];
    for (i, camera) in cameras.into_iter().enumerate() {
        for (roughness, ior) in [(0.0, 1.5), (0.3, 3.0), (0.6, 1.33), (1.0, 1.5), (0.5, 1.0)] {
            let mut s = common::settings(&bake, SIZE, 128);
            s.camera_dir = direction_from_az_el(camera.0, camera.1);
            s.roughness = vec![roughness; bake.media.len()];
            s.ior = vec![ior; bake.media.len()];
            s.environment = true;
            s.background = true;
            s.env_rotation = 40.0 * i as f32;
            let frame = common::render(&mut r, &s);
            let what = format!("camera {camera:?} roughness {roughness} ior {ior}");
            assert!(
                frame
                    .environment
                    .iter()
                    .flatten()
                    .all(|c| c.is_finite() && *c >= 0.0),
                "{what}: non-finite or negative"
            );
            let twin = cpu::environment_twin(&frame, &env);
            // The GPU holds the maps as 16-bit floats (relative step 2^-11) and filters with
            // the sampler's own weights: within 1 % per pixel of the twin's f32 maps, 0.2 % on
            // average (floor: 1 % of the sky's darkest radiance, 0.1).
            let (mean, worst) = errors(&frame.environment, &twin, 1e-3);
            eprintln!("{what}: mean rel err {mean:.2e}, max {worst:.2e}");
            assert!(
                mean < 2e-3 && worst < 1e-2,
                "{what}: mean {mean}, max {worst}"
            );
            if ior == 1.0 {
                let object = frame.environment.iter().filter(|p| p[3] > 0.5);
                assert!(object.flatten().take(3).all(|c| *c == 0.0 || *c == 1.0));
            }
        }
    }
}

#[test]
fn a_constant_environment_reflects_exactly_f_times_l() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 16);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    // 0.75 and 2 are exact in 16-bit floats.
    let l = Vec3::new(0.75, 2.0, 0.75);
    r.set_environment(&PrefilteredEnv::new(&EnvMap::constant(
        32,
        16,
        l.to_array(),
    )));
    for (roughness, ior) in [(0.0, 1.5), (0.25, 3.0), (0.7, 1.5), (1.0, 1.2)] {
        let mut s = common::settings(&bake, SIZE, 128);
        s.roughness = vec![roughness; bake.media.len()];
        s.ior = vec![ior; bake.media.len()];
        s.environment = true;
        s.background = true;
        let frame = common::render(&mut r, &s);
        let camera = frame.params.frame.camera_position;
        let mut n = 0;
        for (i, e) in frame.environment.iter().enumerate() {
            let e3 = Vec3::new(e[0], e[1], e[2]);
            if e[3] < 0.5 {
                assert!((e3 - l).abs().max_element() < 1e-6, "background {e3}");
                continue;
            }
            let p = frame.camera_position[i];
            let x = Vec3::new(p[0], p[1], p[2]);
            let normal = frame.camera_normal[i];
            let nrm = Vec3::new(normal[0], normal[1], normal[2]).normalize();
            let cos = nrm.dot((camera - x).normalize()).abs().min(1.0);
            let f = 1.0 - fresnel_transmittance(ior, cos);
            // f32 rounding of F and of the level blend.
            assert!(
                (e3 - l * f).abs().max_element() <= 1e-5 * 2.0,
                "roughness {roughness} ior {ior}: {e3} vs {}",
                l * f
            );
            n += 1;
        }
        assert!(n > 300, "{n} object pixels");
    }
}

#[test]
fn frames_without_the_environment_are_the_frames_of_before() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 16);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let mut s = common::settings(&bake, SIZE, 128);
    s.reflect = false;
    let before = common::render(&mut r, &s);
    assert!(before.environment.iter().flatten().all(|c| *c == 0.0));
    assert_eq!(before.shaded(), before.radiance, "the transmission alone");
    assert!(before.background().is_none());
    let mut with = s.clone();
    with.environment = true;
    with.background = true;
    let lit = common::render(&mut r, &with);
    assert_ne!(
        lit.shaded(),
        lit.radiance,
        "the environment adds to the object"
    );
    assert_eq!(
        lit.radiance, before.radiance,
        "the transmission term is untouched"
    );
    let after = common::render(&mut r, &s);
    assert_eq!(after.shaded(), before.shaded(), "bit for bit");
    let png = |f: &vnm_render::FrameData| {
        vnm_render::model::tonemap::to_srgb8_over(
            &f.shaded(),
            f.background().as_deref(),
            1.0,
            Default::default(),
        )
    };
    assert_eq!(
        png(&after),
        vnm_render::model::tonemap::to_srgb8(&before.radiance, 1.0, Default::default())
    );
    assert_ne!(png(&lit), png(&after));
}

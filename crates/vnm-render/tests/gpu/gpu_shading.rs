//! Surface shading on the headless adapter: the reflect pass against its CPU twin (roughness 0
//! to 1, ior 1 to 3, grazing light and view), and the display pass's tone map against the CPU
//! one that writes PNGs.

use crate::common;

use vnm_render::model::tonemap::{to_srgb8, ToneMap};
use vnm_render::{cpu, direction_from_az_el, DisplaySettings, Renderer};

const SIZE: u32 = 64;

#[test]
fn reflect_pass_matches_its_cpu_twin() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 16);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    // (light az/el, camera az/el): light and camera on the same side (highlights), then
    // grazing light, then a grazing view.
    let views = [
        ((10.0, 30.0), (-20.0, 20.0)),
        ((0.0, 0.05), (30.0, 20.0)),
        ((200.0, 30.0), (45.0, 89.9)),
    ];
    for (light, camera) in views {
        for (roughness, ior) in [(0.0, 1.5), (0.3, 3.0), (1.0, 1.5), (0.5, 1.0)] {
            let mut s = common::settings(&bake, SIZE, 256);
            s.light = vnm_render::Light::Directional(direction_from_az_el(light.0, light.1));
            s.camera_dir = direction_from_az_el(camera.0, camera.1);
            s.roughness = vec![roughness; bake.media.len()];
            s.ior = vec![ior; bake.media.len()];
            let frame = common::render(&mut r, &s);
            let what = format!("light {light:?} camera {camera:?} roughness {roughness} ior {ior}");
            assert!(
                frame
                    .reflect
                    .iter()
                    .flatten()
                    .all(|c| c.is_finite() && *c >= 0.0),
                "{what}: a non-finite or negative reflection"
            );
            let twin = cpu::reflect_twin(&frame);
            if ior == 1.0 {
                let peak = frame
                    .reflect
                    .iter()
                    .flat_map(|p| &p[..3])
                    .fold(0.0f32, |m, c| m.max(*c));
                assert!(peak < 1e-5, "{what}: ior 1 reflects {peak}");
                continue;
            }
            // Same inputs (the G-buffer read back), same f32 formulas: rounding only.
            let (mean, p99, n) = common::relative_error(&frame.reflect, &twin);
            eprintln!("{what}: {n} px, mean rel err {mean:.2e}, p99 {p99:.2e}");
            let ok = n > 500 && mean < 1e-5 && p99 < 1e-4;
            if !ok {
                common::write_failure("reflect-twin", &frame.reflect, &twin, SIZE);
            }
            assert!(ok, "{what}: mean {mean}, p99 {p99}, {n} px");
        }
    }
}

/// Draws the latest frame of `r` through the display pass and reads the RGBA8 sRGB pixels.
fn displayed(r: &mut Renderer, settings: &DisplaySettings) -> Vec<u8> {
    let (device, queue) = (r.device().clone(), r.queue().clone());
    common::read_display(&device, &queue, (SIZE, SIZE), |view| {
        r.display(settings, None, view).expect("display")
    })
}

#[test]
fn display_tone_map_matches_the_png_tone_map() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 16);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    for reflect in [true, false] {
        let mut s = common::settings(&bake, SIZE, 256);
        s.light = vnm_render::Light::Directional(direction_from_az_el(10.0, 30.0));
        s.camera_dir = direction_from_az_el(-20.0, 20.0);
        s.reflect = reflect;
        let frame = common::render(&mut r, &s);
        let shaded = frame.shaded();
        if !reflect {
            assert!(frame.reflect.iter().flatten().all(|c| *c == 0.0));
            assert_eq!(
                shaded, frame.radiance,
                "without reflection: the transmission alone"
            );
        }
        // Exposure 4 puts the brightest pixels on the curve's shoulder.
        for (tone_map, exposure) in [
            (ToneMap::Neutral, 1.0),
            (ToneMap::Neutral, 4.0),
            (ToneMap::Clip, 4.0),
        ] {
            let settings = DisplaySettings {
                exposure,
                tone_map,
                ..DisplaySettings::default()
            };
            let gpu = displayed(&mut r, &settings);
            let cpu = to_srgb8(&shaded, exposure, tone_map);
            let worst = gpu
                .iter()
                .zip(&cpu)
                .map(|(g, c)| (*g as i32 - *c as i32).abs())
                .max()
                .unwrap_or(0);
            // The GPU's sRGB store rounds on its own: one 8-bit step.
            assert!(
                worst <= 1,
                "reflect {reflect} {tone_map} exposure {exposure}: off by {worst} steps"
            );
        }
    }
}

/// A slab (1 x 0.1 x 1 at the origin) under a small cube (edge 0.2, centred 0.3 above it).
fn slab_under_cube() -> vnm_bake::Scene {
    use glam::DVec3;
    let mut slab = vnm_bake::shapes::cube(DVec3::ZERO, 1.0);
    for p in &mut slab.positions {
        p.y *= 0.1;
    }
    let medium = |name: &str, mesh| vnm_bake::Medium {
        name: name.into(),
        mesh,
        sigma_t: [5.0; 3],
        ior: 1.5,
        roughness: 1.0,
        scatter: vnm_bake::DEFAULT_SCATTER,
        is_void: false,
    };
    vnm_bake::Scene {
        name: "slab under cube".into(),
        media: vec![
            medium("slab", slab),
            medium(
                "cube",
                vnm_bake::shapes::cube(DVec3::new(0.0, 0.3, 0.0), 0.2),
            ),
        ],
        warnings: Vec::new(),
        opaque: Vec::new(),
        lights: Vec::new(),
        cameras: Vec::new(),
    }
}

/// Whether the ray `p + t l` (t > 0) meets the box `[-h, h] x [0.2 - g, 0.4 + g] x [-h, h]`
/// with `h = 0.1 + g` (`g` grows or, negative, shrinks the small cube).
fn meets_cube(p: [f32; 3], l: glam::Vec3, g: f32) -> bool {
    let (lo, hi) = ([-0.1 - g, 0.2 - g, -0.1 - g], [0.1 + g, 0.4 + g, 0.1 + g]);
    let (mut t0, mut t1) = (0.0f32, f32::INFINITY);
    for k in 0..3 {
        let (a, b) = ((lo[k] - p[k]) / l[k], (hi[k] - p[k]) / l[k]);
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
    }
    t0 <= t1
}

/// The highlight on the slab's top is dropped where the small cube shadows it, and only there:
/// the GPU by its light map, the reference (`add_reflection`) by ray casts, each checked
/// against the analytic shadow of the box outside a band of 0.03 (about 5 light texels) around
/// its edge; the GPU matches its twin.
#[test]
fn highlights_are_shadowed_by_the_light_map() {
    let bake = common::bake(slab_under_cube(), 24);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let mut s = common::settings(&bake, 128, 256);
    s.light = vnm_render::Light::Directional(direction_from_az_el(0.0, 60.0));
    s.camera_dir = direction_from_az_el(180.0, 45.0);
    let frame = common::render(&mut r, &s);
    let twin = cpu::reflect_twin(&frame);
    let flipped = frame
        .reflect
        .iter()
        .zip(&twin)
        .filter(|(g, c)| (g[0] > 0.0) != (c[0] > 0.0))
        .count();
    assert!(
        flipped <= 4,
        "{flipped} pixels shadowed by the GPU xor the twin"
    );
    let mut reference = cpu::reference_aovs(&bake, &s, 1).expect("reference");
    cpu::add_reflection(&mut reference, &bake, &r.params(&s).unwrap()).expect("reflection");
    let l = s.light.towards(glam::Vec3::ZERO);
    for (what, positions, reflect) in [
        (
            "gpu",
            frame
                .camera_position
                .iter()
                .map(|p| [p[0], p[1], p[2]])
                .collect::<Vec<_>>(),
            frame.reflect.iter().map(|p| p[0]).collect::<Vec<_>>(),
        ),
        (
            "reference",
            reference.pixels.iter().map(|p| p.position).collect(),
            reference.pixels.iter().map(|p| p.reflect[0]).collect(),
        ),
    ] {
        let (mut shadowed, mut lit) = (0, 0);
        for (p, reflect) in positions.iter().zip(reflect) {
            // The slab's top, away from its rim.
            let top = (p[1] - 0.05).abs() < 1e-4 && p[0].abs() < 0.45 && p[2].abs() < 0.45;
            if !top {
                continue;
            }
            if meets_cube(*p, l, -0.03) {
                assert_eq!(reflect, 0.0, "{what}: a highlight in the shadow at {p:?}");
                shadowed += 1;
            } else if !meets_cube(*p, l, 0.03) {
                assert!(reflect > 0.0, "{what}: no highlight in the light at {p:?}");
                lit += 1;
            }
        }
        eprintln!("{what}: {shadowed} shadowed and {lit} lit pixels of the slab's top checked");
        assert!(
            shadowed > 50 && lit > 300,
            "{what}: {shadowed} shadowed, {lit} lit"
        );
    }
}

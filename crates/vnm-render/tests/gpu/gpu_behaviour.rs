//! Behaviour of the methods on the headless adapter: DESIGN §4 and §6 properties.

use crate::common;

use vnm_render::{cpu, direction_from_az_el, Method, Renderer, SENTINEL};

#[test]
fn with_zero_sigma_t_vnm_and_tsm_agree() {
    let bake = common::bake(vnm_bake::scenes::nested_spheres(), 16);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let mut s = common::settings(&bake, 64, 256);
    s.sigma_t = vec![[0.0; 3]; bake.media.len()];
    s.method = Method::Vnm;
    let vnm = common::render(&mut r, &s).radiance;
    s.method = Method::Tsm;
    let tsm = common::render(&mut r, &s).radiance;
    let (mean, p99, n) = common::relative_error(&vnm, &tsm);
    // exp(-0) = 1 for both: identical kernels must give identical images up to rounding.
    assert!(
        n > 300 && mean < 1e-6 && p99 < 1e-5,
        "mean {mean} p99 {p99} n {n}"
    );
}

#[test]
fn cavity_is_brighter_under_vnm_and_reference_not_under_tsm() {
    let solid = common::bake(vnm_bake::scenes::cube_cavity(false), 20);
    let hollow = common::bake(vnm_bake::scenes::cube_cavity(true), 20);
    let size = 48;
    let centre_mean = |bake: &vnm_bake::Bake, method: Option<Method>| -> f64 {
        let mut s = common::settings(bake, size, 256);
        // Camera in front (+z), light straight behind (-z): light crosses the cube through the cavity.
        s.camera_dir = direction_from_az_el(0.0, 0.0);
        s.light = vnm_render::Light::Directional(direction_from_az_el(180.0, 0.0));
        s.radius = 0.05;
        let img = match method {
            Some(m) => {
                s.method = m;
                let mut r = common::renderer(bake).expect("adapter");
                common::render(&mut r, &s).radiance
            }
            None => cpu::reference(bake, &s, 128).expect("reference"),
        };
        common::mean_radiance(&img, size, 0.25)
    };
    if common::device().is_none() {
        return;
    }
    for (method, expect_brighter) in [
        (Some(Method::Vnm), true),
        (None, true),
        (Some(Method::Tsm), false),
    ] {
        let ratio = centre_mean(&hollow, method) / centre_mean(&solid, method);
        eprintln!("{method:?}: cavity / solid = {ratio:.3}");
        if expect_brighter {
            // sigma_t ~3 over 1 unit vs over 0.4 units: about exp(1.8) = 6x; demand 2x.
            assert!(ratio > 2.0, "{method:?}: cavity/solid {ratio}");
        } else {
            // TSM sees the same straight distance through both cubes.
            assert!(
                (ratio - 1.0).abs() < 0.01,
                "{method:?}: cavity/solid {ratio}"
            );
        }
    }
}

#[test]
fn brightness_does_not_change_with_light_map_resolution() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 16);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    for method in Method::ALL {
        let mut s = common::settings(&bake, 64, 512);
        s.method = method;
        let a = common::mean_radiance(&common::render(&mut r, &s).radiance, 64, 1.0);
        s.light_map = 1024;
        let b = common::mean_radiance(&common::render(&mut r, &s).radiance, 64, 1.0);
        // Output resize on the same renderer needs no special code either.
        s.width = 96;
        s.height = 96;
        let c = common::render(&mut r, &s);
        assert_eq!(c.radiance.len(), 96 * 96);
        eprintln!("{method:?}: mean radiance 512 {a:.5}, 1024 {b:.5}");
        assert!(
            a > 0.0 && ((a - b) / b).abs() < 0.01,
            "{method:?}: 512 -> {a}, 1024 -> {b}"
        );
    }
}

fn assert_finite(what: &str, img: &[[f32; 4]]) {
    let covered = img.iter().filter(|p| p[3] > 0.5).count();
    assert!(covered > 50, "{what}: only {covered} covered pixels");
    if let Some(p) = img
        .iter()
        .find(|p| p.iter().any(|c| !c.is_finite() || *c < 0.0))
    {
        panic!("{what}: pixel {p:?}");
    }
}

/// A change to the settings of one hard case.
type Tweak = Box<dyn Fn(&mut vnm_render::RenderSettings)>;

#[test]
fn no_nan_or_inf_on_the_hard_cases() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 16);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let n = bake.media.len();
    let cases: Vec<(&str, Tweak)> = vec![
        (
            "grazing light",
            Box::new(|s| s.light = vnm_render::Light::Directional(direction_from_az_el(30.0, 0.0))),
        ),
        (
            "light along an axis",
            Box::new(|s| s.light = vnm_render::Light::Directional(direction_from_az_el(0.0, 90.0))),
        ),
        (
            "grazing view",
            Box::new(|s| s.camera_dir = direction_from_az_el(0.0, 0.0)),
        ),
        (
            "sigma_t 0",
            Box::new(move |s| s.sigma_t = vec![[0.0; 3]; n]),
        ),
        (
            "sigma_t 1e6",
            Box::new(move |s| s.sigma_t = vec![[1e6; 3]; n]),
        ),
        ("ior 1", Box::new(move |s| s.ior = vec![1.0; n])),
        ("ior 3", Box::new(move |s| s.ior = vec![3.0; n])),
        (
            "one tap, zero radius",
            Box::new(|s| {
                s.taps = 1;
                s.radius = 0.0;
            }),
        ),
    ];
    for (name, apply) in &cases {
        let mut s = common::settings(&bake, 32, 128);
        apply(&mut s);
        for method in Method::ALL {
            s.method = method;
            let frame = common::render(&mut r, &s);
            assert_finite(&format!("{name} {method:?}"), &frame.radiance);
            assert_finite(
                &format!("{name} {method:?} twin"),
                &cpu::gather_twin(&bake, &frame),
            );
        }
        assert_finite(
            &format!("{name} reference"),
            &cpu::reference(&bake, &s, 32).unwrap(),
        );
    }
}

/// Counts covered texels without a surface id in the light map and the camera G-buffer.
fn missing_ids(r: &mut Renderer, bake: &vnm_bake::Bake) -> (usize, usize, usize) {
    let mut missing = 0;
    let mut covered = 0;
    let mut frames = 0;
    for (cam, light) in [
        ((30.0, 20.0), (200.0, 30.0)),
        ((0.0, 0.0), (90.0, 0.0)),
        ((120.0, -40.0), (10.0, 70.0)),
    ] {
        let mut s = common::settings(bake, 96, 256);
        s.camera_dir = direction_from_az_el(cam.0, cam.1);
        s.light = vnm_render::Light::Directional(direction_from_az_el(light.0, light.1));
        let f = common::render(r, &s);
        for (p, id) in f
            .light_position
            .iter()
            .zip(&f.light_vnm)
            .chain(f.camera_position.iter().zip(&f.camera_id))
        {
            if p[3] > 0.5 {
                covered += 1;
                missing += (*id == SENTINEL) as usize;
            }
        }
        frames += 1;
    }
    (missing, covered, frames)
}

#[test]
fn every_rendered_point_has_a_surface_id() {
    let mut scenes = vec![
        (
            "cube_cavity (code)",
            common::bake(vnm_bake::scenes::cube_cavity(true), 16),
        ),
        (
            "nested_spheres (code)",
            common::bake(vnm_bake::scenes::nested_spheres(), 25),
        ),
    ];
    for name in ["cube_cavity.glb", "bottle_wine.glb"] {
        let path = common::bundled_path(name);
        if path.exists() {
            let bake = common::bake_bundled(name, &vnm_bake::BakeOptions::default());
            scenes.push((name, bake));
        } else {
            eprintln!(
                "note: {} is not there yet; checked only the scenes built in code",
                path.display()
            );
        }
    }
    for (name, bake) in &scenes {
        let Some(mut r) = common::renderer(bake) else {
            return;
        };
        let (missing, covered, _) = missing_ids(&mut r, bake);
        eprintln!("{name}: {missing} of {covered} covered texels lack a surface id");
        assert!(covered > 10_000, "{name}: {covered}");
        assert_eq!(
            missing, 0,
            "{name}: {missing} of {covered} rendered points lack a surface id"
        );
    }
}

#[test]
fn lut_split_across_bindings_matches_the_twin() {
    let bake = common::bake(vnm_bake::scenes::nested_spheres(), 16);
    let lut_bytes = bake.lut.byte_len();
    let binding = (lut_bytes as u64 / 5).next_multiple_of(256).max(4096);
    let Ok(d) =
        vnm_render::headless_device_with_limits(|l| l.max_storage_buffer_binding_size = binding)
    else {
        common::device();
        return;
    };
    let mut r = Renderer::new(d.device, d.queue, bake.clone()).expect("renderer");
    assert!(
        r.lut_bindings() >= 4,
        "{lut_bytes} B LUT in {} bindings of {binding}",
        r.lut_bindings()
    );
    let s = common::settings(&bake, 64, 256);
    let frame = common::render(&mut r, &s);
    let (mean, p99, n) = common::relative_error(&frame.radiance, &cpu::gather_twin(&bake, &frame));
    assert!(
        n > 300 && mean < 1e-3 && p99 < 1e-2,
        "mean {mean} p99 {p99}"
    );
}

#[test]
fn bad_settings_are_errors_not_panics() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(false), 8);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let base = common::settings(&bake, 16, 64);
    let mut cases = vec![];
    let mut s = base.clone();
    s.width = 0;
    cases.push(s);
    let mut s = base.clone();
    s.taps = 65;
    cases.push(s);
    let mut s = base.clone();
    s.sigma_t[0] = [f32::NAN, 0.0, 0.0];
    cases.push(s);
    let mut s = base.clone();
    s.light_map = 20000;
    cases.push(s);
    for s in cases {
        assert!(r.render(&s).is_err(), "{s:?}");
    }
    assert!(r.render(&base).is_ok());
}

/// The GPU-timestamp path: on a device with TIMESTAMP_QUERY every pass gets a reading and the
/// image is the same as untimed; without the feature, asking for timestamps is refused. (On
/// llvmpipe the readings themselves are wrong; this checks the plumbing, not the values.)
#[test]
fn gpu_timestamp_timing_path() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 12);
    let d = match vnm_render::headless_device_forcing_timestamps() {
        Ok(d) => d,
        Err(e) => panic!("GPU test needs an adapter: {e}"),
    };
    let has = d
        .device
        .features()
        .contains(wgpu::Features::TIMESTAMP_QUERY);
    assert_eq!(has, d.timestamps);
    let mut r = vnm_render::Renderer::new(d.device, d.queue, bake.clone()).unwrap();
    if !has {
        assert!(r.use_gpu_timestamps(true).is_err());
        return;
    }
    r.use_gpu_timestamps(true).unwrap();
    let mut s = common::settings(&bake, 48, 128);
    s.timed = true;
    let timings = r.render(&s).unwrap();
    assert_eq!(timings.timing, vnm_render::Timing::GpuTimestamps);
    let names: Vec<_> = timings.passes.iter().map(|p| p.0).collect();
    // Reflection is on by default: the reflect pass is the last. The first frame clears the
    // one-texel shadow map of a scene without opaque surfaces and writes the one-texel light
    // tint of a scene of one object; later frames do neither.
    assert_eq!(
        names,
        [
            "shadow",
            "light",
            "tap coverage",
            "camera",
            "tint",
            "gather",
            "reflect"
        ]
    );
    eprintln!("GPU timestamps (wrong on llvmpipe): {:?}", timings.passes);
    let timed = r.read_frame().unwrap().radiance;
    s.timed = false;
    r.render(&s).unwrap();
    assert_eq!(timed, r.read_frame().unwrap().radiance);
}

/// The light pass runs only when what it reads changes: a new camera, sigma_t, kernel or method
/// reuses the light maps (and gives exactly the image of a renderer that re-runs it every
/// frame); a new light direction, ior or light-map size re-runs it.
#[test]
fn light_maps_are_reused_until_the_light_changes() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 12);
    let (Some(mut r), Some(mut fresh)) = (common::renderer(&bake), common::renderer(&bake)) else {
        return;
    };
    fresh.reuse_light_maps(false);
    let mut s = common::settings(&bake, 48, 128);
    s.timed = true;
    let first = r.render(&s).unwrap();
    assert!(!first.light_reused);
    type Change = fn(&mut vnm_render::RenderSettings);
    let changes: [(&str, Change, bool); 9] = [
        ("same settings", |_| {}, true),
        (
            "camera",
            |s| s.camera_dir = vnm_render::direction_from_az_el(110.0, 5.0),
            true,
        ),
        ("sigma_t", |s| s.sigma_t[0] = [6.0, 1.0, 0.5], true),
        ("method", |s| s.method = vnm_render::Method::Tsm, true),
        ("taps", |s| s.taps = 9, true),
        // A wider kernel: larger coverage blocks from the same light maps.
        ("radius", |s| s.radius *= 4.0, true),
        (
            "light",
            |s| {
                s.light =
                    vnm_render::Light::Directional(vnm_render::direction_from_az_el(150.0, 40.0))
            },
            false,
        ),
        ("ior", |s| s.ior[0] = 1.9, false),
        ("light map", |s| s.light_map = 256, false),
    ];
    let mut levels = vec![r.params(&s).unwrap().frame.coverage_level];
    for (what, change, reused) in changes {
        change(&mut s);
        let level = r.params(&s).unwrap().frame.coverage_level;
        let t = r.render(&s).unwrap();
        let names: Vec<_> = t.passes.iter().map(|p| p.0).collect();
        assert_eq!(t.light_reused, reused, "{what}: {names:?}");
        assert_eq!(names.contains(&"light"), !reused, "{what}: {names:?}");
        // The coverage map is remade with the light maps or for a new block level.
        let new_level = levels.last() != Some(&level);
        assert_eq!(
            names.contains(&"tap coverage"),
            !reused || new_level,
            "{what}: {names:?}"
        );
        levels.push(level);
        let kept = r.read_frame().unwrap();
        fresh.render(&s).unwrap();
        let rerun = fresh.read_frame().unwrap();
        assert_eq!(kept.radiance, rerun.radiance, "{what}");
        assert_eq!(kept.light_vnm, rerun.light_vnm, "{what}");
        assert_eq!(kept.light_coverage, rerun.light_coverage, "{what}");
    }
    // The radius change gave a new level: the test saw the coverage map remade on its own.
    assert!(levels[6] > levels[5], "levels {levels:?}");
}

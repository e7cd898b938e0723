//! The see-through term: camera paths refracted through the media, against analytic answers on
//! a sphere, its CPU twin and the reference; sliders that need no new trace; and today's image
//! bit for bit where nothing is seen through.

use std::sync::Arc;

use glam::{DVec3, Vec3};
use vnm_render::{cpu, Aovs, PrefilteredEnv, RenderSettings, Renderer};

use crate::common;

const RADIUS: f64 = 0.5;
const SIGMA_T: [f32; 3] = [0.8, 1.6, 3.2];

/// One glass ball of radius 0.5 at the origin (an icosphere of 20480 faces) with `ior`.
fn ball(ior: f32) -> Arc<vnm_bake::Bake> {
    let scene = vnm_bake::Scene {
        name: format!("ball ior {ior}"),
        media: vec![vnm_bake::Medium {
            name: "glass".into(),
            mesh: vnm_bake::shapes::icosphere(DVec3::ZERO, RADIUS, 5),
            sigma_t: SIGMA_T,
            ior,
            roughness: 0.0,
            scatter: 0.0,
            is_void: false,
        }],
        ..Default::default()
    };
    common::bake(scene, 10)
}

/// Settings of a 96² frame that sees the studio environment.
fn seeing(bake: &vnm_bake::Bake) -> RenderSettings {
    let mut s = common::settings(bake, 96, 128);
    s.environment = true;
    s.background = true;
    s
}

fn studio_renderer(bake: &Arc<vnm_bake::Bake>) -> Option<(Renderer, PrefilteredEnv)> {
    let mut r = common::renderer(bake)?;
    let env = PrefilteredEnv::new(&vnm_render::EnvMap::studio());
    r.set_environment(&env);
    Some((r, env))
}

/// Per object pixel whose camera ray meets the exact sphere at an incidence below
/// `max_incidence_deg`: (the ray's incidence cosine, its distance from the centre, the pixel).
fn sphere_pixels(
    s: &RenderSettings,
    r: &Renderer,
    max_incidence_deg: f64,
) -> Vec<(f64, f64, usize)> {
    let clip_from_world = r.params(s).expect("params").frame.clip_from_world;
    let world_from_clip = clip_from_world.inverse().as_dmat4();
    let mut out = Vec::new();
    for y in 0..s.height {
        for x in 0..s.width {
            let ndc_x = (x as f64 + 0.5) / s.width as f64 * 2.0 - 1.0;
            let ndc_y = 1.0 - (y as f64 + 0.5) / s.height as f64 * 2.0;
            let near = world_from_clip.project_point3(DVec3::new(ndc_x, ndc_y, 0.0));
            let far = world_from_clip.project_point3(DVec3::new(ndc_x, ndc_y, 1.0));
            let d = (far - near).normalize();
            let b = near.dot(d);
            let miss2 = near.length_squared() - b * b;
            if miss2 >= RADIUS * RADIUS {
                continue;
            }
            let t = -b - (RADIUS * RADIUS - miss2).sqrt();
            let n = (near + d * t) / RADIUS;
            let cos_i = -n.dot(d);
            if cos_i > max_incidence_deg.to_radians().cos() {
                out.push((cos_i, miss2.sqrt(), (y * s.width + x) as usize));
            }
        }
    }
    out
}

#[test]
fn an_index_matched_ball_gives_the_straight_chord() {
    let bake = ball(1.0);
    let Some((mut r, _)) = studio_renderer(&bake) else {
        return;
    };
    let s = seeing(&bake);
    let aovs = Aovs::from_frame(&common::render(&mut r, &s));
    let pixels = sphere_pixels(&s, &r, 70.0);
    assert!(pixels.len() > 1200, "{} pixels", pixels.len());
    let mut worst = 0.0f64;
    for (_, miss, i) in &pixels {
        let chord = 2.0 * (RADIUS * RADIUS - miss * miss).sqrt();
        let p = &aovs.pixels[*i];
        assert_eq!(p.mask, 1.0, "pixel {i} sees the ball");
        for (sigma, tau) in SIGMA_T.iter().zip(p.view_tau) {
            let expected = *sigma as f64 * chord;
            worst = worst.max((tau as f64 - expected).abs() / expected);
        }
    }
    eprintln!(
        "ior 1: worst relative view_tau error {worst:.2e} on {} pixels",
        pixels.len()
    );
    // The icosphere's faces lie up to 2e-4 radii inside the sphere, which shortens a chord of
    // incidence theta (2r cos theta) by up to 2 * 2e-4 r / cos theta: 1.7e-3 of it at 70°.
    assert!(worst < 5e-3, "view_tau off the chord by {worst:.2e}");
}

#[test]
fn a_glass_ball_refracts_by_snell() {
    let bake = ball(1.5);
    let Some((mut r, _)) = studio_renderer(&bake) else {
        return;
    };
    let s = seeing(&bake);
    let frame = common::render(&mut r, &s);
    let aovs = Aovs::from_frame(&frame);
    let pixels = sphere_pixels(&s, &r, 75.0);
    let mut worst = 0.0f64;
    for (cos_i, _, i) in &pixels {
        let sin_t = (1.0 - cos_i * cos_i).sqrt() / 1.5;
        let length = 2.0 * RADIUS * (1.0 - sin_t * sin_t).sqrt();
        let p = &aovs.pixels[*i];
        for (sigma, tau) in SIGMA_T.iter().zip(p.view_tau) {
            let expected = *sigma as f64 * length;
            worst = worst.max((tau as f64 - expected).abs() / expected);
        }
        // Two refractions in a ball: in and out at the same angle, so the Fresnel weights
        // are Ft(1.5, cos_i) twice.
        let ft = vnm_render::model::optics::fresnel_transmittance(1.5, *cos_i as f32) as f64;
        let path = &r.view_paths().expect("traced").paths[*i];
        assert_eq!(path.events, 2, "pixel {i}");
        assert!(
            (path.throughput - ft * ft).abs() < 2e-3,
            "pixel {i}: throughput {} against Ft² {}",
            path.throughput,
            ft * ft
        );
    }
    eprintln!(
        "ior 1.5: worst relative view_tau error {worst:.2e} on {} pixels",
        pixels.len()
    );
    assert!(
        worst < 5e-3,
        "view_tau off sigma_t 2r cos(theta_t) by {worst:.2e}"
    );
}

#[test]
fn weights_stay_within_one_and_finite_at_grazing_views_and_total_reflection() {
    // A glass cube seen from above its edge: paths graze the faces, and those entering the top
    // reflect totally at the sides.
    let mut scene = vnm_bake::scenes::cube_cavity(false);
    scene.media[0].scatter = 0.0;
    scene.media[0].ior = 1.5;
    let bake = common::bake(scene, 10);
    let Some((mut r, env)) = studio_renderer(&bake) else {
        return;
    };
    let mut s = seeing(&bake);
    for (az, el) in [(45.0, 35.3), (0.0, 89.0), (0.0, 0.5), (30.0, 20.0)] {
        s.camera_dir = vnm_render::model::view::direction_from_az_el(az, el);
        let frame = common::render(&mut r, &s);
        let paths = r.view_paths().expect("traced");
        let mut reflected = 0;
        for (i, (p, path)) in frame.camera_position.iter().zip(&paths.paths).enumerate() {
            assert!(path.throughput.is_finite() && (0.0..=1.0).contains(&path.throughput));
            assert!(path.exit_dir.is_finite());
            // (A pixel the raster covers and the exact ray misses, at the silhouette, has no
            // entry.)
            if p[3] > 0.5 && path.events > 0 {
                // The entry's reflection and transmission weights sum to at most 1.
                let n = Vec3::from_slice(&frame.camera_normal[i][..3]);
                let v = Vec3::from(Aovs::from_frame(&frame).pixels[i].view_dir);
                let ft = vnm_render::model::optics::fresnel_transmittance(1.5, n.dot(v));
                assert!(
                    (1.0 - ft) as f64 + path.throughput <= 1.0 + 1e-4,
                    "pixel {i}: F {} + T {}",
                    1.0 - ft,
                    path.throughput
                );
                reflected += usize::from(path.events > 2);
            }
        }
        for t in [&frame.see_through, &frame.shaded()] {
            assert!(t.iter().flatten().all(|v| v.is_finite()), "{az},{el}: NaN");
        }
        let twin = cpu::see_through_twin(&frame, &env).expect("a see-through frame");
        let (mean, p99, n) = common::relative_error(&frame.see_through, &twin);
        eprintln!("{az},{el}: {reflected} paths reflect totally; twin {mean:.1e} mean, {p99:.1e} p99 over {n}");
        // The GPU holds the environment as 16-bit floats and filters it with the sampler's
        // weights: the environment pass's tolerance against its twin (gpu_environment.rs).
        assert!(
            mean < 2e-3 && p99 < 1e-2,
            "GPU against twin: {mean:.2e} / {p99:.2e}"
        );
        if (az, el) == (45.0, 35.3) {
            assert!(reflected > 100, "only {reflected} paths reflect totally");
        }
    }
}

#[test]
fn sigma_t_and_scatter_changes_need_no_new_trace() {
    let bake = ball(1.5);
    let Some((mut r, env)) = studio_renderer(&bake) else {
        return;
    };
    let mut s = seeing(&bake);
    let first = common::render(&mut r, &s);
    assert_eq!(r.view_path_traces(), 1);
    s.sigma_t[0] = [0.1, 4.0, 0.5];
    s.scatter[0] = 0.4;
    let second = common::render(&mut r, &s);
    assert_eq!(r.view_path_traces(), 1, "sigma_t and scatter retraced");
    assert_ne!(first.see_through, second.see_through);
    let twin = cpu::see_through_twin(&second, &env).expect("see-through frame");
    let (mean, p99, _) = common::relative_error(&second.see_through, &twin);
    let (mean0, p990, _) = common::relative_error(
        &first.see_through,
        &cpu::see_through_twin(&first, &env).expect("see-through frame"),
    );
    eprintln!("twin: before {mean0:.2e} / {p990:.2e}, after {mean:.2e} / {p99:.2e}");
    // As the environment pass against its twin (gpu_environment.rs): f16 maps on the GPU.
    assert!(
        mean < 2e-3 && p99 < 1e-2,
        "after the change the twin is {mean:.2e} off"
    );
    // The weight is 1 - scatter on the ball.
    let covered: Vec<_> = second
        .see_through
        .iter()
        .zip(&second.radiance)
        .filter(|(_, t)| t[3] > 0.5)
        .collect();
    assert!(covered.iter().all(|(st, _)| (st[3] - 0.6).abs() < 1e-6));
    s.camera_dir = vnm_render::model::view::direction_from_az_el(50.0, 10.0);
    common::render(&mut r, &s);
    assert_eq!(r.view_path_traces(), 2, "a camera move traces anew");
    s.ior[0] = 1.3;
    common::render(&mut r, &s);
    assert_eq!(r.view_path_traces(), 3, "an ior change traces anew");
}

#[test]
fn scatter_one_or_no_see_through_is_todays_image_bit_for_bit() {
    let bake = ball(1.5);
    let Some((mut r, _)) = studio_renderer(&bake) else {
        return;
    };
    let mut s = seeing(&bake);
    s.see_through = false;
    let off = common::render(&mut r, &s);
    assert!(off.see_through.is_empty());
    s.see_through = true;
    s.scatter[0] = 1.0;
    let scatter_one = common::render(&mut r, &s);
    assert_eq!(off.shaded(), scatter_one.shaded());
    s.scatter[0] = 0.0;
    let seen = common::render(&mut r, &s);
    assert_ne!(
        off.shaded(),
        seen.shaded(),
        "scatter 0 shows the see-through term"
    );
    // The gather's own term is the same either way.
    assert_eq!(off.radiance, seen.radiance);
}

#[test]
fn the_reference_traces_the_same_paths() {
    let bake = common::bake(vnm_bake::scenes::nested_spheres(), 12);
    let Some((mut r, env)) = studio_renderer(&bake) else {
        return;
    };
    let mut s = seeing(&bake);
    s.scatter = vec![0.0, 0.5];
    s.taps = 1;
    let frame = common::render(&mut r, &s);
    let gpu = Aovs::from_frame(&frame);
    let mut reference = cpu::reference_aovs(&bake, &s, 1).expect("reference");
    cpu::add_see_through(&mut reference, &bake, &s, &[], Some(&env)).expect("see-through");
    let (mut compared, mut worst) = (0, 0.0f32);
    for (g, c) in gpu.pixels.iter().zip(&reference.pixels) {
        if g.mask > 0.5 && c.mask > 0.5 && g.medium == c.medium {
            compared += 1;
            for k in 0..3 {
                worst = worst.max((g.view_tau[k] - c.view_tau[k]).abs());
                worst = worst
                    .max((g.see_through[k] - c.see_through[k]).abs() / c.see_through[k].max(1e-3));
            }
        }
    }
    eprintln!("reference against GPU: worst {worst:.2e} over {compared} pixels");
    assert!(compared > 2000);
    assert!(worst < 1e-3, "{worst:.2e}");
}

#[test]
fn the_bottles_glass_shows_the_ground_behind_it() {
    let bake = common::bake_bundled("bottle_wine.glb", &common::options(32));
    let Some((mut r, env)) = studio_renderer(&bake) else {
        return;
    };
    let mut s = seeing(&bake);
    s.width = 128;
    s.height = 128;
    s.camera_dir = vnm_render::direction_from_az_el(20.0, 40.0);
    s.zoom = 0.6;
    let without = common::render(&mut r, &s);
    s.ground = true;
    let with = common::render(&mut r, &s);
    let twin = cpu::see_through_twin(&with, &env).expect("see-through frame");
    let (mean, p99, n) = common::relative_error(&with.see_through, &twin);
    eprintln!("with the ground: twin {mean:.1e} mean, {p99:.1e} p99 over {n}");
    // As the environment pass against its twin (gpu_environment.rs): f16 maps on the GPU.
    assert!(mean < 2e-3 && p99 < 1e-2, "{mean:.2e} / {p99:.2e}");
    // Looking down through the glass, paths reach the plane: the bright floor replaces the
    // studio's dark lower half on those pixels.
    let brighter = with
        .see_through
        .iter()
        .zip(&without.see_through)
        .filter(|(a, b)| a[0] > 1.5 * b[0] + 1e-3)
        .count();
    assert!(brighter > 200, "{brighter} pixels see the floor");
    assert_eq!(
        with.radiance, without.radiance,
        "the VNM term does not see it"
    );
}

#[test]
fn a_glass_ball_shows_the_opaque_floor_under_it() {
    let bake = ball(1.5);
    let Some((mut r, env)) = studio_renderer(&bake) else {
        return;
    };
    let red = vnm_bake::OpaqueMaterial {
        base_color: [0.8, 0.1, 0.1],
        metallic: 0.0,
        roughness: 0.8,
    };
    let p = |x, z| DVec3::new(x, -0.6, z);
    let floor = vnm_bake::OpaqueSurface {
        name: "floor".into(),
        mesh: vnm_bake::Mesh {
            positions: vec![p(-4.0, -4.0), p(4.0, -4.0), p(4.0, 4.0), p(-4.0, 4.0)],
            normals: vec![Vec3::Y; 4],
            triangles: vec![[0, 2, 1], [0, 3, 2]],
        },
        material: red,
        texture: None,
    };
    let mut s = seeing(&bake);
    s.camera_dir = vnm_render::direction_from_az_el(0.0, 50.0);
    s.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(90.0, 60.0));
    let without = common::render(&mut r, &s);
    r.set_opaque(&[floor]).expect("the floor");
    let with = common::render(&mut r, &s);
    let twin = cpu::see_through_twin(&with, &env).expect("see-through frame");
    let (mean, p99, n) = common::relative_error(&with.see_through, &twin);
    eprintln!("over the floor: twin {mean:.1e} mean, {p99:.1e} p99 over {n}");
    // As the environment pass against its twin (gpu_environment.rs): f16 maps on the GPU.
    assert!(mean < 2e-3 && p99 < 1e-2, "{mean:.2e} / {p99:.2e}");
    let ground = cpu::ground_twin(&bake, &with, None, env.diffuse(Vec3::Y));
    let (mean, _, _) = common::relative_error(&with.ground, &ground);
    assert!(
        mean < 1e-3,
        "the ground pass behind the ball against its twin: {mean:.2e}"
    );
    // Looking down through the ball the paths meet the lit red floor: more red, and redder
    // against green, than the studio's dark lower half gave.
    let redder = with
        .see_through
        .iter()
        .zip(&without.see_through)
        .filter(|(a, b)| a[0] > 1.5 * b[0] + 1e-3 && a[0] * b[1] > 1.5 * b[0] * a[1])
        .count();
    eprintln!("{redder} pixels see the red floor through the ball");
    assert!(redder > 1000, "{redder}");
    assert_eq!(
        with.radiance, without.radiance,
        "the VNM term does not see the floor"
    );
}

#[test]
fn a_glass_ball_shows_the_floors_texture_where_its_paths_meet_it() {
    let bake = ball(1.5);
    let Some((mut r, env)) = studio_renderer(&bake) else {
        return;
    };
    // A 64 x 1 image: red on its left half, blue on its right, over a white-factored floor
    // (u = (x + 4) / 8): the paths through the ball that meet the floor left of x = 0 see red.
    let mut pixels = Vec::new();
    for x in 0..64 {
        pixels.extend(if x < 32 {
            [220, 30, 30, 255]
        } else {
            [30, 30, 220, 255]
        });
    }
    let image = vnm_bake::TextureImage::new(
        "halves".into(),
        64,
        1,
        pixels,
        [vnm_bake::TextureWrap::ClampToEdge; 2],
    )
    .unwrap();
    let p = |x, z| DVec3::new(x, -0.6, z);
    let positions = vec![p(-4.0, -4.0), p(4.0, -4.0), p(4.0, 4.0), p(-4.0, 4.0)];
    let uvs = positions
        .iter()
        .map(|q| [(q.x as f32 + 4.0) / 8.0, 0.5])
        .collect();
    let floor = vnm_bake::OpaqueSurface {
        name: "floor".into(),
        mesh: vnm_bake::Mesh {
            positions,
            normals: vec![Vec3::Y; 4],
            triangles: vec![[0, 2, 1], [0, 3, 2]],
        },
        material: vnm_bake::OpaqueMaterial {
            base_color: [1.0; 3],
            metallic: 0.0,
            roughness: 0.8,
        },
        texture: Some(vnm_bake::SurfaceTexture {
            image: std::sync::Arc::new(image),
            uvs,
        }),
    };
    let mut s = seeing(&bake);
    s.camera_dir = vnm_render::direction_from_az_el(0.0, 50.0);
    s.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(90.0, 60.0));
    r.set_opaque(std::slice::from_ref(&floor))
        .expect("the floor");
    let frame = common::render(&mut r, &s);
    // The reference's paths meet the floor too, shaded exactly (its shadow by rays, the ball's
    // coloured shadow traced, the texel sampled at the finest level).
    let mut reference = cpu::reference_aovs(&bake, &s, 1).expect("reference");
    cpu::add_see_through(&mut reference, &bake, &s, &[floor], Some(&env)).expect("see-through");
    let (mut sum, mut n) = (0.0f64, 0);
    for (g, c) in frame.see_through.iter().zip(&reference.pixels) {
        if c.mask > 0.5 && g[3] > 0.0 {
            let (g, c) = (Vec3::from_slice(&g[..3]), Vec3::from(c.see_through));
            sum += ((g - c).length() / c.length().max(1e-3)) as f64;
            n += 1;
        }
    }
    let mean = sum / n.max(1) as f64;
    eprintln!("see-through against the reference over the floor: {n} px, mean {mean:.4}");
    // Measured: 5.8e-3 (the shadow map's texels and f16 environment maps on the GPU).
    assert!(n > 300 && mean < 3e-2, "{n} px, mean {mean}");
    // The GPU decodes the texel each path carries as its twins do.
    let twin = cpu::see_through_twin(&frame, &env).expect("see-through frame");
    let (mean, p99, _) = common::relative_error(&frame.see_through, &twin);
    assert!(
        mean < 2e-3 && p99 < 1e-2,
        "see-through: {mean:.2e} / {p99:.2e}"
    );
    let ground = cpu::ground_twin(&bake, &frame, None, env.diffuse(Vec3::Y));
    let (mean, _, _) = common::relative_error(&frame.ground, &ground);
    assert!(mean < 1e-3, "ground along the paths: {mean:.2e}");
    // On the ball's pixels the ground pass shades what its path meets: red left of x = 0, blue
    // right of it (a texel, 0.125 units, of blend between).
    let (mut left, mut right) = (0, 0);
    for (i, path) in frame.view_paths.iter().enumerate() {
        if frame.camera_position[i][3] <= 0.5 || path.hit_surface != 0 {
            continue;
        }
        let g = frame.ground[i];
        if path.hit_point.x < -0.2 {
            assert!(g[0] > 3.0 * g[2], "pixel {i} at {}: {g:?}", path.hit_point);
            left += 1;
        } else if path.hit_point.x > 0.2 {
            assert!(g[2] > 3.0 * g[0], "pixel {i} at {}: {g:?}", path.hit_point);
            right += 1;
        }
    }
    eprintln!("{left} paths meet the red half, {right} the blue");
    // Measured: 87 and 87.
    assert!(left > 50 && right > 50, "{left} {right}");
}

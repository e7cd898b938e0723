//! Scenes of several translucent objects, each with its own bake (`vnm_render::objects`): the
//! image is per pixel the nearest object's (against each object rendered alone through the
//! same camera), an object's frame covers only its window, and the light between objects (a
//! slab over another over a floor: the floor takes both slabs' analytic shadows, the lower
//! slab the upper's on the light entering it); a moved object gives the pixels of baking it
//! in place.

use crate::common;

use glam::{DVec3, Vec3};
use std::sync::Arc;
use vnm_bake::{Mesh, OpaqueMaterial, OpaqueSurface};
use vnm_render::{AovPixel, ObjectsRenderer, RenderSettings};

const SIZE: u32 = 96;
const THICKNESS: f64 = 0.25;

/// A cuboid medium `lo..hi` of `sigma_t` (ior 1.5), baked at 16 voxels along its longest axis.
fn block(name: &str, (lo, hi): (DVec3, DVec3), sigma_t: [f32; 3]) -> Arc<vnm_bake::Bake> {
    let scene = vnm_bake::Scene {
        name: name.into(),
        media: vec![vnm_bake::Medium {
            name: name.into(),
            mesh: vnm_bake::shapes::cuboid(lo, hi, 1),
            sigma_t,
            ior: 1.5,
            roughness: 0.5,
            scatter: vnm_bake::DEFAULT_SCATTER,
            is_void: false,
        }],
        ..Default::default()
    };
    common::bake(scene, 16)
}

/// A horizontal clay floor at y = 0.
fn floor() -> OpaqueSurface {
    let p = |x, z| DVec3::new(x, 0.0, z);
    OpaqueSurface {
        name: "floor".into(),
        mesh: Mesh {
            positions: vec![p(-6.0, -6.0), p(6.0, -6.0), p(6.0, 6.0), p(-6.0, 6.0)],
            normals: vec![Vec3::Y; 4],
            triangles: vec![[0, 2, 1], [0, 3, 2]],
        },
        material: OpaqueMaterial {
            base_color: [0.7, 0.6, 0.5],
            metallic: 0.0,
            roughness: 0.8,
        },
        texture: None,
    }
}

fn objects_renderer(bakes: &[(&str, &Arc<vnm_bake::Bake>)]) -> Option<ObjectsRenderer> {
    let d = common::device()?;
    let objects = bakes
        .iter()
        .map(|(n, b)| (n.to_string(), Arc::clone(b)))
        .collect();
    Some(ObjectsRenderer::new(d.device, d.queue, objects).expect("objects renderer"))
}

/// The settings of `bake` with the shared `look`.
fn like(bake: &vnm_bake::Bake, look: &RenderSettings) -> RenderSettings {
    RenderSettings {
        sigma_t: bake.media.iter().map(|m| m.sigma_t).collect(),
        ior: bake.media.iter().map(|m| m.ior).collect(),
        roughness: bake.media.iter().map(|m| m.roughness).collect(),
        scatter: bake.media.iter().map(|m| m.scatter).collect(),
        radius: bake.grid.voxel_size as f32,
        ..look.clone()
    }
}

/// The composite image's AOVs of a frame of `bakes`.
fn render(
    r: &mut ObjectsRenderer,
    bakes: &[&vnm_bake::Bake],
    look: &RenderSettings,
) -> Vec<AovPixel> {
    let settings: Vec<_> = bakes.iter().map(|b| like(b, look)).collect();
    r.render(&settings).expect("render");
    r.read_image().expect("read back").aovs.pixels
}

/// Two blocks along the camera's axis of the look of these tests: the near one at z 1..2, the
/// far one at z -2..-1, off to the side.
fn near_and_far() -> (Arc<vnm_bake::Bake>, Arc<vnm_bake::Bake>) {
    let near = block(
        "near",
        (DVec3::new(-0.5, -0.5, 1.0), DVec3::new(0.5, 0.5, 2.0)),
        [1.0, 2.0, 3.0],
    );
    let far = block(
        "far",
        (DVec3::new(0.0, -0.4, -2.0), DVec3::new(1.0, 0.6, -1.0)),
        [3.0, 1.0, 0.5],
    );
    (near, far)
}

#[test]
fn each_pixel_shows_the_nearest_object_and_a_far_one_covers_only_its_window() {
    // Side by side along the camera's axis, lit from straight above: neither shadows the other.
    let (near, far) = near_and_far();
    let Some(mut r) = objects_renderer(&[("near", &near), ("far", &far)]) else {
        return;
    };
    let mut look = common::settings(&near, SIZE, 256);
    look.camera_dir = vnm_render::direction_from_az_el(0.0, 5.0);
    look.light = vnm_render::Light::Directional(Vec3::Y);
    let both = render(&mut r, &[&near, &far], &look);
    let pose = r
        .renderer(0)
        .and_then(|o| o.last_frame())
        .and_then(|(s, _)| s.camera_pose)
        .expect("a posed frame");
    let far_frame = r
        .renderer(1)
        .and_then(|o| o.last_frame())
        .expect("far rendered");
    let window = far_frame.0.width * far_frame.0.height;
    eprintln!(
        "far object's window: {}x{}",
        far_frame.0.width, far_frame.0.height
    );
    assert!(
        window < SIZE * SIZE / 2,
        "the far object's frame covers {window} px"
    );
    // Each alone, through the same camera over the whole image, with the light map its
    // window gave it.
    let light_maps: Vec<u32> = (0..2)
        .map(|k| {
            r.renderer(k)
                .and_then(|o| o.last_frame())
                .expect("rendered")
                .0
                .light_map
        })
        .collect();
    let alone = |bake: &Arc<vnm_bake::Bake>, light_map: u32| {
        let mut r = common::renderer(bake).expect("device");
        let s = RenderSettings {
            camera_pose: Some(pose),
            light_map,
            ..like(bake, &look)
        };
        vnm_render::Aovs::from_frame(&common::render(&mut r, &s)).pixels
    };
    let (near_alone, far_alone) = (alone(&near, light_maps[0]), alone(&far, light_maps[1]));
    let (mut near_px, mut far_px, mut hidden, mut worst) = (0, 0, 0, 0.0f32);
    for (i, p) in both.iter().enumerate() {
        let (n, f) = (&near_alone[i], &far_alone[i]);
        let want = if n.mask > 0.5 {
            hidden += (f.mask > 0.5) as usize;
            near_px += 1;
            Some((0.0, n))
        } else if f.mask > 0.5 {
            far_px += 1;
            Some((1.0, f))
        } else {
            None
        };
        match want {
            None => assert!(p.mask < 0.5, "pixel {i} shows an object neither frame sees"),
            Some((id, w)) => {
                assert!(p.mask > 0.5, "pixel {i} lost its object");
                assert_eq!(p.object_id, id, "pixel {i}");
                for c in 0..3 {
                    let err = (p.transmit[c] - w.transmit[c]).abs() / w.transmit[c].max(1e-3);
                    worst = worst.max(err);
                }
            }
        }
    }
    eprintln!(
        "near {near_px} px, far {far_px} px ({hidden} hidden behind near); worst {worst:.2e}"
    );
    assert!(
        near_px > 300 && far_px > 80 && hidden > 50,
        "{near_px} {far_px} {hidden}"
    );
    // The window's camera rays are the whole image's to rounding (its own projection matrix).
    assert!(worst < 2e-3, "worst relative difference {worst}");
}

#[test]
fn the_gpu_composition_is_the_cpu_composition_tone_mapped() {
    // The two blocks along the camera's axis, the far one partly hidden, over a floor: the
    // display pass draws each frame as a layer under one depth target.
    let (near, far) = near_and_far();
    let Some(mut r) = objects_renderer(&[("near", &near), ("far", &far)]) else {
        return;
    };
    r.set_opaque(&[floor()]).expect("the floor");
    let mut look = common::settings(&near, SIZE, 256);
    look.camera_dir = vnm_render::direction_from_az_el(10.0, 15.0);
    look.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(60.0, 50.0));
    let settings: Vec<_> = [&near, &far].iter().map(|b| like(b, &look)).collect();
    r.render(&settings).expect("render");
    let display = vnm_render::DisplaySettings::default();
    let image = r.read_image().expect("read back");
    let cpu = vnm_render::model::tonemap::to_srgb8_over(
        &image.aovs.radiance_rgba(),
        image.background.as_deref(),
        display.exposure,
        display.tone_map,
    );
    let device = r.renderer(0).expect("an object").device().clone();
    let queue = r.renderer(0).expect("an object").queue().clone();
    let gpu = common::read_display(&device, &queue, (SIZE, SIZE), |view| {
        r.display(&display, view, (SIZE, SIZE)).expect("display")
    });
    let (mut off, mut worst, mut far_px) = (0, 0u8, 0);
    for (i, (g, c)) in gpu.chunks(4).zip(cpu.chunks(4)).enumerate() {
        let d = (0..3).map(|k| g[k].abs_diff(c[k])).max().unwrap_or(0);
        worst = worst.max(d);
        off += (d > 1) as usize;
        far_px += (image.aovs.pixels[i].object_id == 1.0) as usize;
    }
    eprintln!("GPU against CPU composition: worst {worst} of 255, {off} px off by more than 1");
    // The same nearest surface per pixel and the same tone map: a code of rounding at most
    // (the display pass's f32 against the CPU's, to 8 bits), measured 0 pixels past it.
    assert!(far_px > 80, "the far block shows in {far_px} px");
    assert_eq!(off, 0, "worst difference {worst}");
}

/// The light: from -z, 45° up.
fn light() -> vnm_render::Light {
    vnm_render::Light::Directional(vnm_render::direction_from_az_el(180.0, 45.0))
}

/// `Ft(1.5, 45°)² exp(-sigma_t d / cos 45°)`: a slab's transmittance along the light.
fn slab_transmittance(sigma_t: [f32; 3]) -> Vec3 {
    let cos = light().towards(Vec3::ZERO).y;
    let ft = vnm_render::model::optics::fresnel_transmittance(1.5, cos);
    Vec3::from(sigma_t).map(|c| ft * ft * (-c * THICKNESS as f32 / cos).exp())
}

const LOW_SIGMA: [f32; 3] = [0.5, 1.0, 2.0];
const HIGH_SIGMA: [f32; 3] = [2.0, 1.0, 0.25];
const LOW: f64 = 1.5;
const HIGH: f64 = 3.0;

/// A 2 x 0.25 x 2 slab with its underside at `y`, centred on `(x, z)`.
fn slab(name: &str, y: f64, (x, z): (f64, f64), sigma_t: [f32; 3]) -> Arc<vnm_bake::Bake> {
    block(
        name,
        (
            DVec3::new(x - 1.0, y, z - 1.0),
            DVec3::new(x + 1.0, y + THICKNESS, z + 1.0),
        ),
        sigma_t,
    )
}

/// Where the upper slab is centred: 1.5 higher, 1.5 further towards the light (45°) and 1 to
/// the side of the lower one, so that its shadow falls on half of the lower one, and on the
/// floor both under the lower one's and beside it.
const HIGH_AT: (f64, f64) = (1.0, -(HIGH - LOW));

fn stacked_look(bake: &vnm_bake::Bake) -> RenderSettings {
    let mut look = common::settings(bake, SIZE, 256);
    look.light = light();
    look.camera_dir = vnm_render::direction_from_az_el(0.0, 50.0);
    look.zoom = 0.6;
    look.shadow_map = 512;
    look
}

#[test]
fn a_slab_over_a_slab_over_a_floor_casts_both_shadows() {
    let low = slab("low", LOW, (0.0, 0.0), LOW_SIGMA);
    stacked_shadows(&stacked_look(&low), false, 30);
}

#[test]
fn caster_maps_past_512_texels_take_every_other_texel_and_cast_the_same_shadows() {
    // A 1024² light map for every object, whose caster maps are 512² (MAX_CASTER_SIDE).
    let low = slab("low", LOW, (0.0, 0.0), LOW_SIGMA);
    let look = RenderSettings {
        light_map: 1024,
        ..stacked_look(&low)
    };
    let light_map = stacked_shadows(&look, true, 30);
    assert_eq!(light_map, 1024, "the upper slab's light map");
}

/// Renders the slab over the slab over the floor with `look` (with the light maps it asks for,
/// `fixed`, or sized to each slab's window) and checks the floor's shadows (at least `enough`
/// pixels of each kind) and the lower slab's; the upper's light map side.
fn stacked_shadows(look: &RenderSettings, fixed: bool, enough: usize) -> u32 {
    let low = slab("low", LOW, (0.0, 0.0), LOW_SIGMA);
    let high = slab("high", HIGH, HIGH_AT, HIGH_SIGMA);
    let Some(mut r) = objects_renderer(&[("low", &low), ("high", &high)]) else {
        return 0;
    };
    r.set_opaque(&[floor()]).expect("floor");
    r.fixed_light_maps(fixed);
    let look = look.clone();
    let both = render(&mut r, &[&low, &high], &look);
    let frame = r.renderer(0).expect("low").read_frame().expect("frame");
    let l = light().towards(Vec3::ZERO);
    let (t_low, t_high) = (
        slab_transmittance(LOW_SIGMA),
        slab_transmittance(HIGH_SIGMA),
    );
    // Inside a slab's footprint, two voxels (0.25) from its edges; outside, as far beyond.
    let off = |q: Vec3, (x, z): (f32, f32)| (q.x - x).abs().max((q.z - z).abs());
    let under = |q: Vec3, at| off(q, at) < 0.75;
    let clear = |q: Vec3, at| off(q, at) > 1.25;
    let at_height = |p: Vec3, h: f64| p + l * ((h as f32 + 0.5 * THICKNESS as f32 - p.y) / l.y);
    let high_at = (HIGH_AT.0 as f32, HIGH_AT.1 as f32);
    let low_at = (0.0, 0.0);
    let material = frame.opaque_materials[0];
    let (mut floor_both, mut floor_high, mut floor_open) = (0, 0, 0);
    for (i, pos) in frame.camera_position.iter().enumerate() {
        if pos[3] > -0.5 || both[i].mask > 0.5 {
            continue;
        }
        let p = Vec3::from_slice(&pos[..3]);
        let n = Vec3::from_slice(&frame.camera_normal[i][..3]);
        let v = frame.params.frame.camera_position - p;
        let lit = vnm_render::model::specular::opaque_reflectance(n, v, l, &material)
            * Vec3::from(look.irradiance);
        let g = Vec3::from_slice(&frame.ground[i][..3]);
        let (ql, qh) = (at_height(p, LOW), at_height(p, HIGH));
        let want = if under(ql, low_at) && under(qh, high_at) {
            floor_both += 1;
            lit * t_low * t_high
        } else if clear(ql, low_at) && under(qh, high_at) {
            floor_high += 1;
            lit * t_high
        } else if clear(ql, low_at) && clear(qh, high_at) {
            floor_open += 1;
            lit
        } else {
            continue;
        };
        let err = ((g - want).abs() / want).max_element();
        assert!(err < 0.01, "floor at {p}: {g} vs {want} ({err:.4})");
    }
    eprintln!("floor: {floor_both} px under both, {floor_high} under the upper, {floor_open} open");
    assert!(
        floor_both > enough && floor_high > enough && floor_open > 1000,
        "{floor_both} {floor_high} {floor_open}"
    );
    // The lower slab alone through the same camera: its light is the same but for the upper's
    // shadow, where its transmission is T_high times as bright.
    let pose = r
        .renderer(0)
        .and_then(|o| o.last_frame())
        .and_then(|(s, _)| s.camera_pose)
        .expect("posed");
    let mut alone = common::renderer(&low).expect("device");
    alone.set_opaque(&[floor()]).expect("floor");
    let s = RenderSettings {
        camera_pose: Some(pose),
        ..like(&low, &look)
    };
    let solo = vnm_render::Aovs::from_frame(&common::render(&mut alone, &s)).pixels;
    let (mut shaded, mut open) = (0, 0);
    for (i, p) in both.iter().enumerate() {
        if p.object_id != 0.0 || p.mask < 0.5 || solo[i].mask < 0.5 {
            continue;
        }
        // Where the light ray through the seen point meets the upper slab's mid-plane.
        let q = at_height(Vec3::from(p.position), HIGH);
        let ratio = Vec3::from(p.transmit) / Vec3::from(solo[i].transmit).max(Vec3::splat(1e-12));
        let want = if off(q, high_at) < 0.6 {
            shaded += 1;
            t_high
        } else if off(q, high_at) > 1.4 {
            open += 1;
            Vec3::ONE
        } else {
            continue;
        };
        let err = ((ratio - want).abs() / want).max_element();
        assert!(
            err < 0.02,
            "lower slab at {:?}: ratio {ratio} vs {want}",
            p.position
        );
    }
    eprintln!("lower slab: {shaded} px in the upper's shadow, {open} px in the open");
    assert!(shaded > enough && open > enough, "{shaded} {open}");
    r.renderer(1)
        .and_then(|o| o.last_frame())
        .map_or(0, |(s, _)| s.light_map)
}

#[test]
fn moving_an_object_gives_the_pixels_of_baking_it_in_place() {
    let low = slab("low", LOW, (0.0, 0.0), LOW_SIGMA);
    let high = slab("high", HIGH, HIGH_AT, HIGH_SIGMA);
    // The upper slab baked elsewhere, then moved where the other was baked.
    let home = slab("high", HIGH, (HIGH_AT.0, 0.0), HIGH_SIGMA);
    let (Some(mut baked), Some(mut moved)) = (
        objects_renderer(&[("low", &low), ("high", &high)]),
        objects_renderer(&[("low", &low), ("high", &home)]),
    ) else {
        return;
    };
    baked.set_opaque(&[floor()]).expect("floor");
    moved.set_opaque(&[floor()]).expect("floor");
    let look = stacked_look(&low);
    let a = render(&mut baked, &[&low, &high], &look);
    let mut settings = vec![like(&low, &look), like(&home, &look)];
    settings[1].object_offset = Vec3::new(0.0, 0.0, HIGH_AT.1 as f32);
    moved.render(&settings).expect("render");
    let b = moved.read_image().expect("read back").aovs.pixels;
    let (mut sum, mut count, mut worst) = (0.0f64, 0, 0.0f32);
    for (p, q) in a.iter().zip(&b) {
        assert_eq!(p.mask, q.mask);
        assert_eq!(p.object_id, q.object_id);
        if p.mask < 0.5 {
            continue;
        }
        for c in 0..3 {
            let err = (p.radiance[c] - q.radiance[c]).abs() / p.radiance[c].max(1e-3);
            sum += err as f64;
            worst = worst.max(err);
        }
        count += 3;
    }
    let mean = sum / count as f64;
    eprintln!("moved against baked in place: mean {mean:.2e}, worst {worst:.2e} over {count}");
    assert!(mean < 1e-4 && worst < 1e-2, "mean {mean}, worst {worst}");
}

#[test]
fn the_stacked_slabs_match_the_reference_of_several_objects() {
    let low = slab("low", LOW, (0.0, 0.0), LOW_SIGMA);
    // A 1024² light map asked for: each slab takes what its window needs (object_light_map).
    let look = RenderSettings {
        light_map: 1024,
        ..stacked_look(&low)
    };
    let Some(errors) = reference_errors(&look) else {
        return;
    };
    // Measured 0.52 % and 0.17 % (16 voxels across each slab, the smooth lookup; each slab's
    // light map 128², what its window of about 60 px asks for).
    assert!(errors.low < 0.02 && errors.high < 0.02, "{errors:?}");
    assert!(errors.unshadowed > 3.0 * errors.low, "{errors:?}");
}

#[test]
fn a_second_light_from_a_point_casts_through_the_other_slab_too() {
    // The directional light and a point light above and behind, towards the light: each light
    // its own caster maps (entry `light_index * MAX_CASTERS` on), the point light's cast in
    // perspective; the reference sums both lights.
    let low = slab("low", LOW, (0.0, 0.0), LOW_SIGMA);
    let mut look = stacked_look(&low);
    look.extra_lights = vec![(
        vnm_render::Light::Point {
            position: Vec3::new(0.5, 7.0, -6.0),
            range: None,
        },
        [40.0; 3],
    )];
    let Some(errors) = reference_errors(&look) else {
        return;
    };
    assert!(errors.low < 0.02 && errors.high < 0.02, "{errors:?}");
    assert!(errors.unshadowed > 3.0 * errors.low, "{errors:?}");
}

/// Mean relative errors of the stacked slabs' transmission terms against the reference of
/// several objects.
#[derive(Debug)]
#[allow(dead_code)]
struct ReferenceErrors {
    /// The lower slab's.
    low: f64,
    /// The upper slab's.
    high: f64,
    /// The lower slab's against its own reference without the upper (what the shadow changes).
    unshadowed: f64,
    /// Pixels of each.
    pixels: (usize, usize),
}

/// Renders the slab over the slab over the floor with `look` and measures it against
/// `cpu::reference_objects` (256 taps); `None` without a device.
fn reference_errors(look: &RenderSettings) -> Option<ReferenceErrors> {
    let low = slab("low", LOW, (0.0, 0.0), LOW_SIGMA);
    let high = slab("high", HIGH, HIGH_AT, HIGH_SIGMA);
    let mut r = objects_renderer(&[("low", &low), ("high", &high)])?;
    r.set_opaque(&[floor()]).expect("floor");
    let gpu = render(&mut r, &[&low, &high], look);
    let pose = r
        .renderer(0)
        .and_then(|o| o.last_frame())
        .and_then(|(s, _)| s.camera_pose)
        .expect("posed");
    let posed = |bake: &vnm_bake::Bake| RenderSettings {
        camera_pose: Some(pose),
        ..like(bake, look)
    };
    let (s_low, s_high) = (posed(&low), posed(&high));
    let reference =
        vnm_render::cpu::reference_objects(&[(&low, &s_low), (&high, &s_high)], &[floor()], 256)
            .expect("reference")
            .pixels;
    // The lower slab's own reference, without the upper's shadow.
    let alone = vnm_render::cpu::reference_with_opaque(&low, &[floor()], &s_low, 256)
        .expect("reference")
        .0
        .pixels;
    let error = |object: f32, against: &[AovPixel]| {
        let (mut sum, mut n) = (0.0f64, 0);
        for (g, r) in gpu.iter().zip(against) {
            if g.object_id != object || r.mask < 0.5 || g.mask < 0.5 {
                continue;
            }
            let (g, r) = (Vec3::from(g.transmit), Vec3::from(r.transmit));
            sum += ((g - r).length() / r.length().max(1e-6)) as f64;
            n += 1;
        }
        (sum / n.max(1) as f64, n)
    };
    for (p, q) in gpu.iter().zip(&reference) {
        assert_eq!(p.mask, q.mask, "coverage");
        if p.mask > 0.5 {
            assert_eq!(p.object_id, q.object_id, "which object");
        }
    }
    let ((low_err, low_n), (high_err, high_n)) = (error(0.0, &reference), error(1.0, &reference));
    let errors = ReferenceErrors {
        low: low_err,
        high: high_err,
        unshadowed: error(0.0, &alone).0,
        pixels: (low_n, high_n),
    };
    eprintln!("against the reference of several objects: {errors:?}");
    assert!(low_n > 100 && high_n > 100, "{errors:?}");
    Some(errors)
}

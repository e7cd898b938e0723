//! A scene of opaque surfaces and no translucent object (`ObjectsRenderer::opaque_only`, one
//! frame over `vnm_bake::Bake::empty`): the surfaces are shaded as beside an object (against the
//! same surfaces with a translucent block hidden inside the box, through the same camera), and
//! as the CPU reference shades them; `object_id` indexes the surfaces from 0.

use crate::common;

use glam::{DVec3, Vec3};
use std::sync::Arc;
use vnm_bake::{Mesh, OpaqueMaterial, OpaqueSurface};
use vnm_render::{cpu, EnvMap, ObjectsRenderer, PrefilteredEnv, RenderSettings};

const SIZE: u32 = 64;

/// `mesh` with its own three vertices per triangle, each with the face's normal (flat shading
/// on the GPU and in the reference alike).
fn flat_faced(mesh: &Mesh) -> Mesh {
    let mut out = Mesh::default();
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
        let n = (b - a).cross(c - a).normalize().as_vec3();
        let first = out.positions.len() as u32;
        out.positions.extend([a, b, c]);
        out.normals.extend([n; 3]);
        out.triangles.push([first, first + 1, first + 2]);
    }
    out
}

/// A clay floor at y = 0 and a metal box on it.
fn floor_and_box() -> [OpaqueSurface; 2] {
    let p = |x, z| DVec3::new(x, 0.0, z);
    let floor = OpaqueSurface {
        name: "floor".into(),
        mesh: Mesh {
            positions: vec![p(-3.0, -3.0), p(3.0, -3.0), p(3.0, 3.0), p(-3.0, 3.0)],
            normals: vec![Vec3::Y; 4],
            triangles: vec![[0, 2, 1], [0, 3, 2]],
        },
        material: OpaqueMaterial {
            base_color: [0.7, 0.6, 0.5],
            metallic: 0.0,
            roughness: 0.8,
        },
        texture: None,
    };
    let block = OpaqueSurface {
        name: "box".into(),
        mesh: flat_faced(&vnm_bake::shapes::cuboid(
            DVec3::new(-0.5, 0.0, -0.5),
            DVec3::new(0.5, 1.0, 0.5),
            1,
        )),
        material: OpaqueMaterial {
            base_color: [0.9, 0.7, 0.3],
            metallic: 1.0,
            roughness: 0.4,
        },
        texture: None,
    };
    [floor, block]
}

/// The frame: 64², light from behind and the side at 40°, camera in front and above (closer
/// than the orbit's framing of the bounds' sphere), the
/// studio environment reflected and behind.
fn look(bake: &vnm_bake::Bake) -> RenderSettings {
    let mut s = common::settings(bake, SIZE, 128);
    s.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(150.0, 40.0));
    s.camera_dir = vnm_render::direction_from_az_el(20.0, 35.0);
    s.zoom = 1.6;
    s.shadow_map = 512;
    s.environment = true;
    s.background = true;
    s
}

#[test]
fn opaque_surfaces_alone_are_shaded_as_beside_an_object_and_as_the_reference() {
    let Some(d) = common::device() else {
        return;
    };
    let surfaces = floor_and_box();
    let env = PrefilteredEnv::new(&EnvMap::studio());
    let nothing = Arc::new(vnm_bake::Bake::around(&surfaces).expect("bounds"));
    let mut r = ObjectsRenderer::opaque_only(d.device, d.queue, nothing).expect("renderer");
    r.set_opaque(&surfaces).expect("opaque");
    assert!(r.is_opaque_only() && r.names().count() == 0 && r.len() == 1);
    r.set_environment(&env);
    let empty = Arc::clone(r.renderer(0).expect("its frame").bake());
    assert!(empty.is_empty() && empty.surface_voxels.is_empty());
    let s = look(&empty);
    r.render(std::slice::from_ref(&s)).expect("render");
    let image = r.read_image().expect("read back");
    let background = image.background.expect("the surfaces and the environment");
    let pose = r
        .renderer(0)
        .and_then(|o| o.last_frame())
        .and_then(|(s, _)| s.camera_pose)
        .expect("a posed frame");

    // object_id: the floor 0, the box 1, the environment -1; no object pixel.
    let ids: Vec<i32> = image
        .aovs
        .pixels
        .iter()
        .map(|p| p.object_id as i32)
        .collect();
    let count = |id| ids.iter().filter(|i| **i == id).count();
    eprintln!(
        "floor {} px, box {} px, environment {} px",
        count(0),
        count(1),
        count(-1)
    );
    assert!(count(0) > 1000 && count(1) > 100 && count(-1) > 100);
    assert!(image.aovs.pixels.iter().all(|p| p.mask == 0.0));
    let shaded: Vec<usize> = (0..ids.len()).filter(|i| ids[*i] >= 0).collect();
    assert!(shaded.iter().all(|i| background[*i][3] == 1.0));
    let floor_mean: f32 = shaded
        .iter()
        .filter(|i| ids[**i] == 0)
        .map(|i| background[*i][1])
        .sum::<f32>()
        / count(0) as f32;
    assert!(
        floor_mean > 0.05,
        "the floor is lit: mean green {floor_mean}"
    );

    // The same surfaces beside a translucent block hidden inside the box, the same camera:
    // the block is never seen and its shadow falls inside the box's.
    let hidden = common::bake(
        vnm_bake::Scene {
            name: "hidden".into(),
            media: vec![vnm_bake::Medium {
                name: "hidden".into(),
                mesh: vnm_bake::shapes::cuboid(
                    DVec3::splat(-0.2) + DVec3::Y * 0.5,
                    DVec3::splat(0.2) + DVec3::Y * 0.5,
                    1,
                ),
                sigma_t: [1.0; 3],
                ior: 1.5,
                roughness: 0.5,
                scatter: 1.0,
                is_void: false,
            }],
            ..Default::default()
        },
        8,
    );
    let mut beside = common::renderer(&hidden).expect("device");
    beside.set_opaque(&surfaces).expect("opaque");
    beside.set_environment(&env);
    let s_beside = RenderSettings {
        camera_pose: Some(pose),
        ..look(&hidden)
    };
    let frame = common::render(&mut beside, &s_beside);
    let beside_bg = frame.background().expect("background");
    let mut worst = 0.0f32;
    for i in &shaded {
        for c in 0..3 {
            let (a, b) = (background[*i][c], beside_bg[*i][c]);
            worst = worst.max((a - b).abs() / b.abs().max(1e-3));
        }
    }
    eprintln!("against the surfaces beside a hidden block: worst relative difference {worst:.2e}");
    // Measured: 0 (the same passes on the same pixels).
    assert!(worst < 1e-6, "worst relative difference {worst}");

    // The CPU reference of the same frame (`vnm render --method reference`'s): exact shadows
    // by rays against the shadow map's texels, so edges differ; the mean over the shaded
    // pixels is what holds.
    let s_ref = RenderSettings {
        camera_pose: Some(pose),
        ..s.clone()
    };
    let reference =
        cpu::reference_scene(&[(&empty, &s_ref)], &surfaces, 1, Some(&env)).expect("reference");
    let ref_bg = reference.background.expect("background");
    let ref_ids: Vec<i32> = reference
        .aovs
        .pixels
        .iter()
        .map(|p| p.object_id as i32)
        .collect();
    let same_id = (0..ids.len()).filter(|i| ids[*i] == ref_ids[*i]).count();
    assert!(
        same_id >= ids.len() - ids.len() / 100,
        "{same_id} of {} ids agree",
        ids.len()
    );
    let (mut sum, mut n) = (0.0f64, 0usize);
    for i in shaded.iter().filter(|i| ref_ids[**i] == ids[**i]) {
        let (a, b) = (
            Vec3::from_slice(&background[*i][..3]),
            Vec3::from_slice(&ref_bg[*i][..3]),
        );
        let e = ((a - b).abs().max_element() / b.max_element().max(1e-3)) as f64;
        sum += e;
        n += 1;
    }
    let mean = sum / n as f64;
    eprintln!("against the reference: mean relative difference {mean:.2e} over {n} px");
    // Measured: 8.4e-4 over 2465 px.
    assert!(mean < 5e-3, "mean relative difference {mean}");
}

//! Cameras placed by hand (a scene file's): a pose where the orbit camera stands renders the
//! orbit camera's frame, with opaque surfaces too, and a bad pose is refused.

use crate::common;

use glam::Vec3;
use vnm_render::{CameraPose, RenderSettings};

/// The orbit camera of `s` as a pose: where it stands, looking at the object's centre, up +y,
/// the orbit camera's field of view.
fn orbit_pose(bake: &vnm_bake::Bake, s: &RenderSettings) -> CameraPose {
    let params = vnm_render::FrameParams::new(bake, s).expect("params");
    let (centre, _) = params.object_sphere;
    let position = params.camera.position;
    let forward = (centre - position).normalize();
    let up = (Vec3::Y - forward * forward.dot(Vec3::Y)).normalize();
    CameraPose {
        position,
        forward,
        up,
        yfov_deg: vnm_render::model::view::CAMERA_FOV_Y_DEG,
    }
}

#[test]
fn a_pose_where_the_orbit_camera_stands_renders_its_frame() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 16);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let s = common::settings(&bake, 64, 256);
    let orbit = common::render(&mut r, &s);
    let mut posed = s.clone();
    posed.camera_pose = Some(orbit_pose(&bake, &s));
    let frame = common::render(&mut r, &posed);
    let (mean, p99, n) = common::relative_error(&frame.radiance, &orbit.radiance);
    eprintln!("posed vs orbit camera: {n} px, mean {mean:.2e}, p99 {p99:.2e}");
    // The same view up to the depth range (the pose's near and far planes hold the object as
    // the orbit camera's do) and f32 rounding of the matrices.
    assert!(n > 1000 && mean < 1e-4 && p99 < 1e-3, "{mean} {p99} {n}");
    // From elsewhere, another picture.
    let mut aside = posed.clone();
    let pose = aside.camera_pose.as_mut().unwrap();
    pose.position += pose.up.cross(pose.forward) * 0.02;
    let moved = common::render(&mut r, &aside);
    let (differ, _, _) = common::relative_error(&moved.radiance, &orbit.radiance);
    assert!(differ > 1e-2, "a moved camera changes nothing: {differ}");
    // A pose that is no camera is refused, naming the problem.
    let mut bad = posed.clone();
    bad.camera_pose.as_mut().unwrap().yfov_deg = 190.0;
    let e = r.render(&bad).expect_err("a 190° camera").to_string();
    assert!(e.contains("field of view"), "{e}");
    bad.camera_pose.as_mut().unwrap().yfov_deg = 35.0;
    bad.camera_pose.as_mut().unwrap().up = bad.camera_pose.unwrap().forward;
    let e = r.render(&bad).expect_err("up along forward").to_string();
    assert!(e.contains("square unit vectors"), "{e}");
}

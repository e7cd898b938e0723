//! One image from the frames of a scene's objects: per pixel, the nearest surface any of them
//! sees. The first object's frame covers the whole image and holds the opaque surfaces and the
//! background; each other object's frame covers its window and gives the pixels where its own
//! surface is nearer than what the image holds there.

use glam::Vec3;

use crate::model::aov::{Aovs, SceneImage};
use crate::model::frame_data::FrameData;

/// The AOVs of `frame` with positions and normals turned back into the scene's frame and
/// translucent pixels named `object`; opaque surfaces' ids shifted past the `objects`
/// translucent ones (none for a scene of opaque surfaces only: their ids from 0).
fn scene_aovs(frame: &FrameData, object: usize, objects: usize) -> Aovs {
    let mut aovs = Aovs::from_frame(frame);
    let placement = frame.params.placement;
    for p in &mut aovs.pixels {
        if p.mask > 0.5 {
            p.position = placement.scene_point(Vec3::from(p.position)).to_array();
            p.normal = placement.scene_direction(Vec3::from(p.normal)).to_array();
            p.object_id = object as f32;
        } else if p.object_id > 0.0 {
            p.object_id += objects as f32 - 1.0;
        }
    }
    aovs
}

/// Distance from the camera to what each pixel of `frame` sees (infinite where nothing).
fn depths(frame: &FrameData) -> Vec<f32> {
    let camera = frame.params.camera.position;
    frame
        .camera_position
        .iter()
        .map(|p| {
            if p[3].abs() > 0.5 {
                camera.distance(Vec3::from_slice(&p[..3]))
            } else {
                f32::INFINITY
            }
        })
        .collect()
}

/// The scene's image of `objects` translucent objects from the whole-image frame of the first
/// and the windowed frames of the others rendered (`(index, frame)`; each frame's settings say
/// its window).
pub(crate) fn composite(
    base: &FrameData,
    others: &[(usize, FrameData)],
    objects: usize,
) -> SceneImage {
    let mut aovs = scene_aovs(base, 0, objects);
    let mut background = base.background();
    let mut depth = depths(base);
    let width = base.width as usize;
    for (k, frame) in others {
        let (x0, y0) = frame.settings.crop.map_or((0, 0), |c| (c.x, c.y));
        let own = scene_aovs(frame, *k, objects);
        let near = depths(frame);
        for (j, pixel) in own.pixels.iter().enumerate() {
            if pixel.mask <= 0.5 {
                continue;
            }
            let (x, y) = (
                x0 as usize + j % frame.width as usize,
                y0 as usize + j / frame.width as usize,
            );
            let i = y * width + x;
            if near[j] < depth[i] {
                depth[i] = near[j];
                aovs.pixels[i] = *pixel;
                if let Some(b) = &mut background {
                    b[i] = [0.0; 4];
                }
            }
        }
    }
    SceneImage { aovs, background }
}

//! Where an object lies on screen: the window of the image its bounds project into, so that
//! its frame's passes cover only the pixels it can cover.

use glam::{Mat4, Vec3};

use crate::model::view::Crop;

/// Pixels added around a window on every side.
const MARGIN_PIXELS: i64 = 1;

/// The window of a `full` image (width, height) that the box `(lo, hi)` of an object's bake
/// frame, placed in the scene by `scene_from_object`, projects into under `clip_from_scene`,
/// as `(crop, width, height)`: the whole image when a corner lies behind the camera, `None`
/// when the box is off screen.
pub(crate) fn object_window(
    (lo, hi): (Vec3, Vec3),
    scene_from_object: Mat4,
    clip_from_scene: Mat4,
    (width, height): (u32, u32),
) -> Option<(Crop, u32, u32)> {
    let whole = Crop {
        full_width: width,
        full_height: height,
        x: 0,
        y: 0,
    };
    let (mut x0, mut y0) = (f32::INFINITY, f32::INFINITY);
    let (mut x1, mut y1) = (f32::NEG_INFINITY, f32::NEG_INFINITY);
    for i in 0..8 {
        let corner = Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        let clip = clip_from_scene * scene_from_object.transform_point3(corner).extend(1.0);
        // Behind the camera (or NaN): the whole image.
        if clip.w.is_nan() || clip.w <= 0.0 {
            return Some((whole, width, height));
        }
        let (nx, ny) = (clip.x / clip.w, clip.y / clip.w);
        let (px, py) = (
            (nx * 0.5 + 0.5) * width as f32,
            (0.5 - ny * 0.5) * height as f32,
        );
        (x0, x1) = (x0.min(px), x1.max(px));
        (y0, y1) = (y0.min(py), y1.max(py));
    }
    let clamp = |v: f32, margin: i64, side: u32| (v as i64 + margin).clamp(0, side as i64) as u32;
    let (left, right) = (
        clamp(x0.floor(), -MARGIN_PIXELS, width),
        clamp(x1.ceil(), MARGIN_PIXELS, width),
    );
    let (top, bottom) = (
        clamp(y0.floor(), -MARGIN_PIXELS, height),
        clamp(y1.ceil(), MARGIN_PIXELS, height),
    );
    if right <= left || bottom <= top {
        return None;
    }
    Some((
        Crop {
            x: left,
            y: top,
            ..whole
        },
        right - left,
        bottom - top,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::view::CameraView;

    #[test]
    fn a_box_in_view_gets_the_pixels_around_its_projection() {
        let camera = CameraView::framing(Vec3::Z, Vec3::ZERO, 2.0, 100, 80);
        let bounds = (Vec3::splat(-0.25), Vec3::splat(0.25));
        let (crop, w, h) =
            object_window(bounds, Mat4::IDENTITY, camera.clip_from_world, (100, 80)).unwrap();
        // Centred, much smaller than the image, and holding the centre pixel.
        assert!(w < 40 && h < 40, "{w}x{h}");
        assert!(crop.x <= 50 && crop.x + w >= 50 && crop.y <= 40 && crop.y + h >= 40);
        let away = Mat4::from_translation(Vec3::new(100.0, 0.0, 0.0));
        assert_eq!(
            object_window(bounds, away, camera.clip_from_world, (100, 80)),
            None
        );
        let behind = Mat4::from_translation(Vec3::new(0.0, 0.0, 40.0));
        let (_, w, h) = object_window(bounds, behind, camera.clip_from_world, (100, 80)).unwrap();
        assert_eq!((w, h), (100, 80));
    }
}

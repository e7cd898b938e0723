//! A point light's shadow map among opaque surfaces all around it: a cube of six 90° faces
//! (+x, -x, +y, -y, +z, -z) laid out 3 x 2 in the one square shadow map, each face a
//! perspective view from the light. The shadow pass draws the opaque surfaces once per face
//! (`instance_index`) and keeps each face's fragments inside its cell of the atlas; lookups
//! take the face of the direction from the light. Mirrors `cube_face` and `cube_clip` in
//! shaders/common.wgsl.

use glam::{Vec3, Vec4};

/// Faces of the cube: the shadow pass's instances.
pub const FACES: u32 = 6;

/// The face whose axis is the largest component of `d` (a direction from the light):
/// 0..=5 for +x, -x, +y, -y, +z, -z.
pub fn face(d: Vec3) -> u32 {
    let a = d.abs();
    if a.x >= a.y && a.x >= a.z {
        if d.x >= 0.0 {
            0
        } else {
            1
        }
    } else if a.y >= a.z {
        if d.y >= 0.0 {
            2
        } else {
            3
        }
    } else if d.z >= 0.0 {
        4
    } else {
        5
    }
}

/// Face `f`'s coordinates of `d`: `(s, t, m)`, `m` the distance along the face's axis and
/// `s / m`, `t / m` in [-1, 1] on the face.
pub fn face_coords(f: u32, d: Vec3) -> Vec3 {
    match f {
        0 => Vec3::new(-d.z, d.y, d.x),
        1 => Vec3::new(d.z, d.y, -d.x),
        2 => Vec3::new(d.x, -d.z, d.y),
        3 => Vec3::new(d.x, d.z, -d.y),
        4 => Vec3::new(d.x, d.y, d.z),
        _ => Vec3::new(-d.x, d.y, -d.z),
    }
}

/// The clip position in the atlas of offset `d` from the light on face `f` (column `f % 3`,
/// row `f / 3`), with the face's perspective depth over `near..far`.
pub fn clip(f: u32, d: Vec3, near: f32, far: f32) -> Vec4 {
    let c = face_coords(f, d);
    let (col, row) = ((f % 3) as f32, (f / 3) as f32);
    Vec4::new(
        (c.x + c.z * (2.0 * col - 2.0)) / 3.0,
        (c.y + c.z * (2.0 * row - 1.0)) / 2.0,
        (c.z - near) * far / (far - near),
        c.z,
    )
}

/// The shadow bias per unit distance from the light of a `size`² atlas: a texel and a half of
/// a face's coarser axis (its 2 units across `size / 3` texels).
pub fn bias_per_distance(size: u32) -> f32 {
    1.5 * 2.0 * 3.0 / size as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_face_holds_its_directions_in_its_own_cell() {
        for d in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z] {
            let f = face(d);
            let c = clip(f, d, 0.01, 10.0);
            let ndc = c.truncate().truncate() / c.w;
            // The centre of cell (f % 3, f / 3).
            let want = glam::Vec2::new(
                (2.0 * (f % 3) as f32 - 2.0) / 3.0,
                (2.0 * (f / 3) as f32 - 1.0) / 2.0,
            );
            assert!(
                ndc.distance(want) < 1e-6,
                "{d} on face {f}: {ndc} not {want}"
            );
            assert!((0.0..=1.0).contains(&(c.z / c.w)));
        }
        // A direction by a face's edge stays in its face's cell (+x: x in [-1, -1/3], y in
        // [-1, 0]).
        let d = Vec3::new(1.0, 0.999, -0.999);
        let c = clip(face(d), d, 0.01, 10.0);
        let (x, y) = (c.x / c.w, c.y / c.w);
        assert!(face(d) == 0 && (-1.0..=-1.0 / 3.0).contains(&x) && (-1.0..=0.0).contains(&y));
    }
}

//! Placing a mesh in the scene: the scene TOML's `translate`, `rotate` and `scale`.

use glam::{DMat3, DMat4, DQuat, DVec3};

use crate::mesh::Mesh;

/// `translate * rotate * scale`, the rotation about x, then y, then z (degrees, right-handed):
/// a point is scaled first, then turned, then moved.
pub(super) fn world_from_local(translate: DVec3, rotate_deg: DVec3, scale: DVec3) -> DMat4 {
    let r = rotate_deg * (std::f64::consts::PI / 180.0);
    let rotation =
        DQuat::from_rotation_z(r.z) * DQuat::from_rotation_y(r.y) * DQuat::from_rotation_x(r.x);
    DMat4::from_scale_rotation_translation(scale, rotation, translate)
}

/// Moves `mesh` by `world_from_local`: positions, normals (by the inverse transpose, renormalised)
/// and, where the determinant is negative (a mirror), the winding, so faces still face out.
pub(super) fn place(mesh: &mut Mesh, world_from_local: DMat4) {
    if world_from_local == DMat4::IDENTITY {
        return;
    }
    for p in &mut mesh.positions {
        *p = world_from_local.transform_point3(*p);
    }
    let normal_from_local = DMat3::from_mat4(world_from_local).inverse().transpose();
    for n in &mut mesh.normals {
        let m = normal_from_local * n.as_dvec3();
        *n = if m.length_squared() > 0.0 && m.is_finite() {
            m.normalize().as_vec3()
        } else {
            glam::Vec3::Y
        };
    }
    if world_from_local.determinant() < 0.0 {
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotations_apply_about_x_then_y_then_z() {
        let m = world_from_local(
            DVec3::new(1.0, 2.0, 3.0),
            DVec3::new(90.0, 90.0, 0.0),
            DVec3::ONE,
        );
        // +y turns to +z about x, then to +x about y; then moved.
        let p = m.transform_point3(DVec3::Y);
        assert!((p - DVec3::new(2.0, 2.0, 3.0)).length() < 1e-12, "{p}");
        let s = world_from_local(DVec3::ZERO, DVec3::ZERO, DVec3::new(2.0, 1.0, 1.0));
        assert_eq!(s.transform_point3(DVec3::ONE), DVec3::new(2.0, 1.0, 1.0));
    }

    #[test]
    fn a_mirror_flips_the_winding_and_keeps_normals_outward() {
        let mut mesh = Mesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
            normals: vec![glam::Vec3::Z; 3],
            triangles: vec![[0, 1, 2]],
        };
        place(
            &mut mesh,
            world_from_local(DVec3::ZERO, DVec3::ZERO, DVec3::new(1.0, 1.0, -3.0)),
        );
        assert_eq!(mesh.triangles, [[0, 2, 1]]);
        assert_eq!(mesh.normals[0], -glam::Vec3::Z);
        let [a, b, c] = mesh.triangles[0].map(|i| mesh.positions[i as usize]);
        assert!(
            (b - a).cross(c - a).z < 0.0,
            "the face turns with its normal"
        );
    }
}

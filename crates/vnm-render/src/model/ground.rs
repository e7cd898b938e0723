//! The ground plane under a scene: where it lies and what it is made of (the ground pass and
//! its CPU twin both read it).

use glam::Vec3;

/// Diffuse albedo of the ground (a light grey).
pub const GROUND_ALBEDO: [f32; 3] = [0.6, 0.6, 0.6];
/// Radius of the ground in bounding-sphere radii.
pub const GROUND_RADIUS: f32 = 6.0;

/// Where the ground lies for a mesh: its height (the lowest vertex, a thousandth of the
/// bounding radius lower) and its centre and radius in x, z.
pub fn ground_plane(positions: &[[f32; 3]]) -> (f32, Vec3, f32) {
    let (centre, radius) = crate::model::view::bounding_sphere(positions);
    let low = positions.iter().map(|p| p[1]).fold(f32::INFINITY, f32::min);
    let low = if low.is_finite() {
        low
    } else {
        centre.y - radius
    };
    (low - 1e-3 * radius, centre, GROUND_RADIUS * radius)
}

/// The ground plane of a scene of several translucent objects ([`crate::objects`]) as an
/// opaque surface, the one kind every object's frame shades: a square of [`GROUND_ALBEDO`]
/// (rough, not metallic) under `points` (the objects' vertices, placed in the scene), as wide
/// and as low as [`ground_plane`] puts the plane.
pub fn ground_surface(points: &[[f32; 3]]) -> vnm_bake::OpaqueSurface {
    let (height, centre, radius) = ground_plane(points);
    let (y, r) = (f64::from(height), f64::from(radius));
    let at =
        |dx: f64, dz: f64| glam::DVec3::new(f64::from(centre.x) + dx, y, f64::from(centre.z) + dz);
    vnm_bake::OpaqueSurface {
        name: "ground".into(),
        mesh: vnm_bake::Mesh {
            positions: vec![at(-r, -r), at(r, -r), at(r, r), at(-r, r)],
            normals: vec![Vec3::Y; 4],
            triangles: vec![[0, 2, 1], [0, 3, 2]],
        },
        material: vnm_bake::OpaqueMaterial {
            base_color: GROUND_ALBEDO,
            metallic: 0.0,
            roughness: 1.0,
        },
        texture: None,
    }
}

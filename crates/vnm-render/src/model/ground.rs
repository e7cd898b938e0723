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

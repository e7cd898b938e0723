//! The ground plane under a scene: where it lies and what it is made of (the ground pass and
//! its CPU twin both read it).

use glam::Vec3;

/// Diffuse albedo of the ground (a light grey).
pub const GROUND_ALBEDO: [f32; 3] = [0.6, 0.6, 0.6];
/// Radius of the ground in bounding-sphere radii.
pub const GROUND_RADIUS: f32 = 6.0;

/// The ground plane as a frame sees it: `dot(x, up) = height` under the object, drawn out to
/// `radius` from `centre` (the object's bounding-sphere centre) along the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundPlane {
    /// The scene's up in the frame (+y, unless the object is turned off the vertical).
    pub up: Vec3,
    /// Height along `up`.
    pub height: f32,
    /// The object's bounding-sphere centre.
    pub centre: Vec3,
    /// How far it reaches (it fades out over its last fifth).
    pub radius: f32,
}

impl GroundPlane {
    /// The plane under a mesh of `positions` (in its bake frame) whose scene up is `up` there
    /// (unit): the lowest vertex along `up`, a thousandth of the bounding radius lower.
    pub fn under(positions: &[[f32; 3]], up: Vec3) -> Self {
        let (centre, radius) = crate::model::view::bounding_sphere(positions);
        let low = positions
            .iter()
            .map(|p| Vec3::from(*p).dot(up))
            .fold(f32::INFINITY, f32::min);
        let low = if low.is_finite() {
            low
        } else {
            centre.dot(up) - radius
        };
        Self {
            up,
            height: low - 1e-3 * radius,
            centre,
            radius: GROUND_RADIUS * radius,
        }
    }

    /// Where the ray from `origin` along `dir` meets the plane from above, with its weight
    /// (1 inside four fifths of the radius, smoothly 0 at the edge); `None` for a ray that
    /// starts under the plane, runs parallel or up, or meets it past the edge. NaN misses.
    pub fn hit(&self, origin: Vec3, dir: Vec3) -> Option<(Vec3, f32)> {
        let (o, d) = (origin.dot(self.up), dir.dot(self.up));
        if o.partial_cmp(&self.height) != Some(std::cmp::Ordering::Greater)
            || d.is_nan()
            || d >= 0.0
        {
            return None;
        }
        let p = origin + dir * ((self.height - o) / d);
        let q = p - self.centre;
        let r = (q - self.up * q.dot(self.up)).length();
        let t = ((r - 0.8 * self.radius) / (0.2 * self.radius)).clamp(0.0, 1.0);
        let weight = 1.0 - t * t * (3.0 - 2.0 * t);
        (weight > 0.0).then_some((p, weight))
    }
}

/// Where the ground lies for a mesh: its height (the lowest vertex, a thousandth of the
/// bounding radius lower) and its centre and radius in x, z.
pub fn ground_plane(positions: &[[f32; 3]]) -> (f32, Vec3, f32) {
    let plane = GroundPlane::under(positions, Vec3::Y);
    (plane.height, plane.centre, plane.radius)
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

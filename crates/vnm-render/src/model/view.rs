//! Camera and light placement: directions from azimuth/elevation, a perspective camera framing
//! the scene and a light camera fitted to it (orthographic, or perspective from a point light).

use glam::{Mat4, Vec2, Vec3};

/// Unit direction from the scene centre given azimuth (degrees, in the xz-plane from +z towards
/// +x) and elevation (degrees above that plane), DESIGN §4.
pub fn direction_from_az_el(azimuth_deg: f32, elevation_deg: f32) -> Vec3 {
    let (az, el) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
    Vec3::new(az.sin() * el.cos(), el.sin(), az.cos() * el.cos()).normalize_or(Vec3::Z)
}

/// An up vector that is not parallel to `dir`.
fn up_for(dir: Vec3) -> Vec3 {
    if dir.y.abs() > 0.999 {
        Vec3::Z
    } else {
        Vec3::Y
    }
}

/// Axis-aligned bounds `(min, max)` of the points; `None` for none (or a non-finite one).
pub fn bounds(points: &[[f32; 3]]) -> Option<(Vec3, Vec3)> {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for p in points {
        lo = lo.min(Vec3::from(*p));
        hi = hi.max(Vec3::from(*p));
    }
    (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
}

/// Bounding sphere `(centre, radius)` of the points (radius at least a tiny positive value).
pub fn bounding_sphere(points: &[[f32; 3]]) -> (Vec3, f32) {
    let Some((lo, hi)) = bounds(points) else {
        return (Vec3::ZERO, 1.0);
    };
    let centre = (lo + hi) * 0.5;
    (
        centre,
        ((hi - lo).length() * 0.5).max(f32::MIN_POSITIVE * 1e6),
    )
}

/// How far from the centre of a sphere of `radius` the orbit camera stands to frame it in a
/// `width x height` image, `zoom` times closer (non-finite or non-positive means 1).
fn orbit_distance(radius: f32, (width, height): (u32, u32), zoom: f32) -> f32 {
    let zoom = if zoom.is_finite() && zoom > 0.0 {
        zoom
    } else {
        1.0
    };
    let aspect = width.max(1) as f32 / height.max(1) as f32;
    let fov_y = CAMERA_FOV_Y_DEG.to_radians();
    let fov_x = 2.0 * ((fov_y * 0.5).tan() * aspect).atan();
    let half = 0.5 * fov_y.min(fov_x);
    radius / half.sin() * 1.05 / zoom
}

/// A perspective camera looking at the scene centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraView {
    /// Clip space from world space (wgpu depth 0..1).
    pub clip_from_world: Mat4,
    /// Camera position.
    pub position: Vec3,
}

/// Vertical field of view of the camera, degrees.
pub const CAMERA_FOV_Y_DEG: f32 = 35.0;

impl CameraView {
    /// A camera in direction `dir` (unit, from the centre towards the camera) framing the sphere
    /// `(centre, radius)` in a `width x height` image.
    pub fn framing(dir: Vec3, centre: Vec3, radius: f32, width: u32, height: u32) -> Self {
        Self::framing_zoomed(dir, centre, radius, width, height, 1.0)
    }

    /// [`Self::framing`] with the camera `zoom` times closer to the centre (1 frames the whole
    /// sphere; values below 1 move away, above 1 move in; non-finite or non-positive means 1).
    pub fn framing_zoomed(
        dir: Vec3,
        centre: Vec3,
        radius: f32,
        width: u32,
        height: u32,
        zoom: f32,
    ) -> Self {
        Self::framing_within(
            dir,
            (centre, radius),
            (width, height),
            zoom,
            (centre, radius),
        )
    }

    /// [`Self::framing_zoomed`] of the sphere `framed` whose depth range also holds the sphere
    /// `seen` (a scene around the framed object), so nothing in it is clipped.
    pub fn framing_within(
        dir: Vec3,
        (centre, radius): (Vec3, f32),
        (width, height): (u32, u32),
        zoom: f32,
        (seen_centre, seen_radius): (Vec3, f32),
    ) -> Self {
        let aspect = width.max(1) as f32 / height.max(1) as f32;
        let fov_y = CAMERA_FOV_Y_DEG.to_radians();
        let distance = orbit_distance(radius, (width, height), zoom);
        let position = centre + dir * distance;
        let mut near = (distance - radius * 1.1).max(distance * 1e-3);
        let mut far = distance + radius * 1.1;
        // Only a sphere beyond the framed one moves the planes (the framed one alone keeps its
        // matrix to the bit).
        if (seen_centre, seen_radius) != (centre, radius) {
            let seen = (seen_centre - position).dot(-dir);
            near = near.min(seen - seen_radius * 1.1).max(distance * 1e-3);
            far = far.max(seen + seen_radius * 1.1);
        }
        let clip_from_view = Mat4::perspective_rh(fov_y, aspect, near, far);
        let view_from_world = Mat4::look_at_rh(position, centre, up_for(dir));
        Self {
            clip_from_world: clip_from_view * view_from_world,
            position,
        }
    }
}

/// A camera placed by hand (a scene file's): where it stands, where it looks, its up and its
/// vertical field of view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraPose {
    /// Where it stands.
    pub position: Vec3,
    /// Unit direction it looks along.
    pub forward: Vec3,
    /// Unit up direction, square to `forward`.
    pub up: Vec3,
    /// Vertical field of view, degrees, in (0, 180).
    pub yfov_deg: f32,
}

impl CameraPose {
    /// Checks the pose; the message says what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        let unit = |v: Vec3| v.is_finite() && (v.length() - 1.0).abs() < 1e-3;
        if !self.position.is_finite() {
            return Err(format!("camera position {} is not finite", self.position));
        }
        if !unit(self.forward) || !unit(self.up) || self.forward.dot(self.up).abs() > 1e-2 {
            return Err(format!(
                "camera forward {} and up {} must be square unit vectors",
                self.forward, self.up
            ));
        }
        if !(self.yfov_deg.is_finite() && self.yfov_deg > 0.0 && self.yfov_deg < 180.0) {
            return Err(format!(
                "camera field of view {}° must be in (0, 180)",
                self.yfov_deg
            ));
        }
        Ok(())
    }
}

impl CameraPose {
    /// The pose of [`CameraView::framing_zoomed`]: in direction `dir` (unit, from the centre
    /// towards the camera) framing the sphere `(centre, radius)` in a `width x height` image,
    /// `zoom` times closer (what frames several objects at once, [`crate::objects`]).
    pub fn orbit(
        dir: Vec3,
        (centre, radius): (Vec3, f32),
        (width, height): (u32, u32),
        zoom: f32,
    ) -> Self {
        let distance = orbit_distance(radius, (width, height), zoom);
        let up = up_for(dir);
        Self {
            position: centre + dir * distance,
            forward: -dir,
            up: (up - dir * dir.dot(up)).normalize(),
            yfov_deg: CAMERA_FOV_Y_DEG,
        }
    }
}

impl CameraView {
    /// The camera of `pose` in a `width x height` image, its depth range holding the spheres
    /// `seen` in front of it (the near plane at least a thousandth of the far one).
    pub fn posed(pose: &CameraPose, (width, height): (u32, u32), seen: &[(Vec3, f32)]) -> Self {
        let aspect = width.max(1) as f32 / height.max(1) as f32;
        let (mut near, mut far) = (f32::INFINITY, 0.0f32);
        for (centre, radius) in seen {
            let depth = (*centre - pose.position).dot(pose.forward);
            near = near.min(depth - radius * 1.1);
            far = far.max(depth + radius * 1.1);
        }
        let far = far.max(1e-6);
        let near = near.max(far * 1e-3);
        let clip_from_view = Mat4::perspective_rh(pose.yfov_deg.to_radians(), aspect, near, far);
        let view_from_world = Mat4::look_to_rh(pose.position, pose.forward, pose.up);
        Self {
            clip_from_world: clip_from_view * view_from_world,
            position: pose.position,
        }
    }
}

/// A rectangle of a larger image that a frame renders alone: its pixels are exactly those of the
/// `full_width x full_height` frame at `(x, y)` onwards, `RenderSettings::width x height` of them
/// (an off-centre window of the same camera). What lets a frame's work follow the pixels an
/// object covers ([`crate::objects`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Crop {
    /// Width of the whole image.
    pub full_width: u32,
    /// Height of the whole image.
    pub full_height: u32,
    /// Left column of the window in the whole image.
    pub x: u32,
    /// Top row of the window in the whole image.
    pub y: u32,
}

impl Crop {
    /// Clip space of the `width x height` window from clip space of the whole image: NDC
    /// `[-1, 1]` of the window over the NDC range the window covers (y up, rows down).
    pub fn window_from_full(&self, width: u32, height: u32) -> Mat4 {
        let (fw, fh) = (self.full_width as f32, self.full_height as f32);
        let (w, h) = (width as f32, height as f32);
        // The window's NDC centre and half size in the whole image's NDC.
        let cx = (self.x as f32 + 0.5 * w) / fw * 2.0 - 1.0;
        let cy = 1.0 - (self.y as f32 + 0.5 * h) / fh * 2.0;
        let (sx, sy) = (fw / w, fh / h);
        Mat4::from_cols(
            glam::Vec4::new(sx, 0.0, 0.0, 0.0),
            glam::Vec4::new(0.0, sy, 0.0, 0.0),
            glam::Vec4::new(0.0, 0.0, 1.0, 0.0),
            glam::Vec4::new(-cx * sx, -cy * sy, 0.0, 1.0),
        )
    }
}

impl CameraView {
    /// This camera seen through `crop`'s `width x height` window (`None`: unchanged).
    pub fn cropped(self, crop: Option<Crop>, (width, height): (u32, u32)) -> Self {
        match crop {
            Some(c) => Self {
                clip_from_world: c.window_from_full(width, height) * self.clip_from_world,
                ..self
            },
            None => self,
        }
    }
}

/// Light-map coordinates, in texels with y down (texel `(i, j)` spans `[i, i + 1) x [j, j + 1)`),
/// of light NDC point `q` on a `size`² map, as the light pass rasterizes it: the one statement
/// of `light_texel` in shaders/common.wgsl on the CPU (the twins, the tau table's footprints,
/// the coverage map).
pub fn light_map_coords(q: Vec2, size: u32) -> Vec2 {
    Vec2::new(q.x * 0.5 + 0.5, 0.5 - q.y * 0.5) * size as f32
}

/// The light-map texel `(x, y)` under light NDC point `q`, `None` outside the map (mirrors
/// `light_texel` in shaders/common.wgsl).
pub fn light_map_texel(q: Vec2, size: u32) -> Option<(usize, usize)> {
    let t = light_map_coords(q, size).floor();
    let s = size as f32;
    if t.x < 0.0 || t.y < 0.0 || t.x >= s || t.y >= s {
        return None;
    }
    Some((t.x as usize, t.y as usize))
}

/// Light NDC of the centre of texel `(x, y)` of a `size`² light map (the inverse of
/// [`light_map_coords`] at texel centres).
pub fn light_texel_centre(x: usize, y: usize, size: u32) -> Vec2 {
    let n = size as f32;
    Vec2::new(
        (x as f32 + 0.5) / n * 2.0 - 1.0,
        1.0 - (y as f32 + 0.5) / n * 2.0,
    )
}

/// The light camera: orthographic for a directional light, perspective from a point or spot
/// light's position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightView {
    /// Light clip space from world space: NDC xy in [-1, 1] over what the light maps hold.
    pub light_from_world: Mat4,
    /// Unit direction towards the light (from the fitted sphere's centre for a point or spot).
    pub dir: Vec3,
    /// World units from the centre of the light map to its edge at clip `w` = 1: the
    /// orthographic camera's half extent, `tan(half field of view)` for a perspective one; a
    /// world length `r` across the view at clip `w` spans `r / (half_extent * w)` in NDC.
    pub half_extent: f32,
    /// A point or spot light's position (the eye of a perspective camera).
    pub position: Option<Vec3>,
}

/// How far outside a sphere a point or spot light must lie for one perspective light map to
/// hold it, in radii of the sphere.
pub const LIGHT_OUTSIDE_RADII: f32 = 1.05;

impl LightView {
    /// A light in direction `dir` fitted to the sphere `(centre, radius)`.
    pub fn fitted(dir: Vec3, centre: Vec3, radius: f32) -> Self {
        let half_extent = radius * 1.02;
        let eye = centre + dir * (2.0 * radius);
        let view_from_world = Mat4::look_at_rh(eye, centre, up_for(dir));
        let clip_from_view = Mat4::orthographic_rh(
            -half_extent,
            half_extent,
            -half_extent,
            half_extent,
            0.5 * radius,
            3.5 * radius,
        );
        Self {
            light_from_world: clip_from_view * view_from_world,
            dir,
            half_extent,
            position: None,
        }
    }

    /// A perspective light at `position` whose map holds the sphere `(centre, radius)` (the
    /// cone tangent to it, 2 % wider); `None` when the light lies less than
    /// [`LIGHT_OUTSIDE_RADII`] radii from the centre.
    pub fn from_point(position: Vec3, centre: Vec3, radius: f32) -> Option<Self> {
        let to_centre = centre - position;
        let d = to_centre.length();
        if d.is_nan() || d <= LIGHT_OUTSIDE_RADII * radius {
            return None;
        }
        let half = (radius * 1.02 / d).min(0.999).asin();
        let dir = -to_centre / d;
        Some(Self::perspective(
            position,
            dir,
            half,
            (d - 1.1 * radius, d + 1.1 * radius),
        ))
    }

    /// A perspective light at `position` looking along `-dir` with a square field of view
    /// `2 half` radians over the depths `near..far` (near at least a thousandth of far).
    pub fn perspective(position: Vec3, dir: Vec3, half: f32, (near, far): (f32, f32)) -> Self {
        let near = near.max(far * 1e-3);
        let view_from_world = Mat4::look_at_rh(position, position - dir, up_for(dir));
        let clip_from_view = Mat4::perspective_rh(2.0 * half, 1.0, near, far);
        Self {
            light_from_world: clip_from_view * view_from_world,
            dir,
            half_extent: half.tan(),
            position: Some(position),
        }
    }

    /// Light NDC xy of world point `x` and its clip `w` (1 for the orthographic camera).
    pub fn ndc(&self, x: Vec3) -> (Vec2, f32) {
        let c = self.light_from_world * x.extend(1.0);
        (Vec2::new(c.x, c.y) / c.w, c.w)
    }
}

/// The world direction of the camera ray through the centre of pixel `(x, y)` of a
/// `width x height` frame whose camera is `clip_from_world` (mirrors `camera_ray` in
/// shaders/environment.wgsl).
pub fn camera_ray(clip_from_world: glam::Mat4, width: u32, height: u32, x: u32, y: u32) -> Vec3 {
    let world_from_clip = clip_from_world.inverse();
    let u = (x as f32 + 0.5) / width as f32;
    let v = (y as f32 + 0.5) / height as f32;
    let (nx, ny) = (u * 2.0 - 1.0, 1.0 - v * 2.0);
    let near = world_from_clip * glam::Vec4::new(nx, ny, 0.0, 1.0);
    let far = world_from_clip * glam::Vec4::new(nx, ny, 1.0, 1.0);
    far.truncate() / far.w - near.truncate() / near.w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cropped_pixel_is_the_same_ray_as_in_the_whole_image() {
        let camera = CameraView::framing(
            Vec3::new(0.3, 0.4, 0.866).normalize(),
            Vec3::ZERO,
            1.0,
            64,
            48,
        );
        let crop = Crop {
            full_width: 64,
            full_height: 48,
            x: 10,
            y: 7,
        };
        let window = camera.cropped(Some(crop), (20, 30));
        for (x, y) in [(0, 0), (19, 29), (5, 12)] {
            let a = camera_ray(camera.clip_from_world, 64, 48, x + 10, y + 7).normalize();
            let b = camera_ray(window.clip_from_world, 20, 30, x, y).normalize();
            assert!(a.distance(b) < 1e-5, "({x}, {y}): {a} against {b}");
        }
    }

    #[test]
    fn azimuth_elevation_convention() {
        assert!(direction_from_az_el(0.0, 0.0).distance(Vec3::Z) < 1e-6);
        assert!(direction_from_az_el(90.0, 0.0).distance(Vec3::X) < 1e-6);
        assert!(direction_from_az_el(0.0, 90.0).distance(Vec3::Y) < 1e-6);
    }

    #[test]
    fn light_maps_the_sphere_inside_ndc() {
        let light = LightView::fitted(direction_from_az_el(0.0, 90.0), Vec3::ZERO, 1.0);
        for p in [Vec3::X, -Vec3::X, Vec3::Z, -Vec3::Y, Vec3::Y] {
            let c = light.light_from_world.project_point3(p);
            assert!(
                c.x.abs() <= 1.0 && c.y.abs() <= 1.0 && (0.0..=1.0).contains(&c.z),
                "{p} -> {c}"
            );
        }
    }
}

//! The orbit camera: azimuth and elevation around the scene centre (DESIGN §4 conventions) and a
//! zoom factor; drag to orbit, scroll to zoom, reset to the defaults of `vnm render`.

/// Default camera azimuth, degrees (as [`vnm_render::RenderSettings::new`]).
const AZIMUTH_DEG: f32 = 30.0;
/// Default camera elevation, degrees.
const ELEVATION_DEG: f32 = 20.0;
/// Elevation limit, degrees (keeps the view's up vector well defined).
const MAX_ELEVATION_DEG: f32 = 87.0;
/// Zoom limits.
const ZOOM_RANGE: (f32, f32) = (0.25, 20.0);
/// Degrees of orbit per point dragged.
const DEG_PER_POINT: f32 = 0.4;

/// A camera orbiting the scene centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct OrbitCamera {
    /// Degrees in the xz-plane from +z towards +x.
    pub(crate) azimuth_deg: f32,
    /// Degrees above the xz-plane.
    pub(crate) elevation_deg: f32,
    /// 1 frames the scene; 2 is twice as close.
    pub(crate) zoom: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            azimuth_deg: AZIMUTH_DEG,
            elevation_deg: ELEVATION_DEG,
            zoom: 1.0,
        }
    }
}

impl OrbitCamera {
    /// Orbits by a pointer drag of `(dx, dy)` points: right turns the object right, down looks
    /// from higher up.
    pub(crate) fn drag(&mut self, dx: f32, dy: f32) {
        self.azimuth_deg = (self.azimuth_deg - dx * DEG_PER_POINT).rem_euclid(360.0);
        self.elevation_deg += dy * DEG_PER_POINT;
        self.clamp();
    }

    /// Zooms by a scroll of `dy` points (positive: in) and a pinch factor.
    pub(crate) fn scroll(&mut self, dy: f32, pinch: f32) {
        self.zoom *= (dy * 0.002).exp() * pinch;
        self.clamp();
    }

    /// Keeps every field finite and in range.
    pub(crate) fn clamp(&mut self) {
        if !self.azimuth_deg.is_finite() {
            self.azimuth_deg = AZIMUTH_DEG;
        }
        if !self.elevation_deg.is_finite() {
            self.elevation_deg = ELEVATION_DEG;
        }
        if self.zoom.is_nan() || self.zoom <= 0.0 {
            self.zoom = 1.0;
        }
        self.elevation_deg = self
            .elevation_deg
            .clamp(-MAX_ELEVATION_DEG, MAX_ELEVATION_DEG);
        self.zoom = self.zoom.clamp(ZOOM_RANGE.0, ZOOM_RANGE.1);
    }

    /// Unit direction from the scene centre towards the camera.
    pub(crate) fn direction(&self) -> glam::Vec3 {
        vnm_render::direction_from_az_el(self.azimuth_deg, self.elevation_deg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drag_and_scroll_stay_in_range() {
        let mut c = OrbitCamera::default();
        c.drag(10.0, 1e6);
        assert_eq!(c.elevation_deg, MAX_ELEVATION_DEG);
        c.scroll(1e9, 1.0);
        assert_eq!(c.zoom, ZOOM_RANGE.1);
        c.scroll(f32::NAN, 1.0);
        assert_eq!(c.zoom, 1.0);
        assert!(c.direction().is_normalized());
        c.drag(-900.0, 0.0);
        assert!((0.0..360.0).contains(&c.azimuth_deg));
    }
}

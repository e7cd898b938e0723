//! The scene's cameras (glTF perspective cameras), placed in scene space: not baked, a renderer
//! may look through one instead of its own orbit camera.

/// A perspective camera of the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneCamera {
    /// Its name (the glTF camera's or node's name, else "camera N", N from 0).
    pub name: String,
    /// Where it stands.
    pub position: [f32; 3],
    /// Unit direction it looks along (glTF: the node's -Z).
    pub forward: [f32; 3],
    /// Unit up direction, square to `forward` (glTF: the node's +Y).
    pub up: [f32; 3],
    /// Vertical field of view, degrees, in (0, 180).
    pub yfov_deg: f32,
}

impl SceneCamera {
    /// Checks the camera; the message names it and the problem.
    pub fn validate(&self) -> Result<(), String> {
        let bad = |what: String| Err(format!("camera \"{}\": {what}", self.name));
        if !self.position.iter().all(|c| c.is_finite()) {
            return bad(format!("position {:?} is not finite", self.position));
        }
        let unit = |v: [f32; 3]| {
            let l = v.iter().map(|c| c * c).sum::<f32>().sqrt();
            l.is_finite() && (l - 1.0).abs() < 1e-3
        };
        if !unit(self.forward) || !unit(self.up) {
            return bad(
                "its forward and up directions must be unit vectors (a node scaled to zero?)"
                    .into(),
            );
        }
        let dot: f32 = self.forward.iter().zip(&self.up).map(|(a, b)| a * b).sum();
        if dot.abs() > 1e-2 {
            return bad("its forward and up directions are not square (a sheared node?)".into());
        }
        if !(self.yfov_deg.is_finite() && self.yfov_deg > 0.0 && self.yfov_deg < 180.0) {
            return bad(format!(
                "field of view {}° must be in (0, 180)",
                self.yfov_deg
            ));
        }
        Ok(())
    }
}

/// The name of an unnamed camera on an unnamed node, `ordinal` its index among the scene's.
pub(crate) fn default_camera_name(ordinal: usize) -> String {
    format!("camera {ordinal}")
}
